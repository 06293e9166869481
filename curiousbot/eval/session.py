"""A simulated scene with the robot in it and the configured pipeline on the robot.

What every simulator run builds (`curiousbot survey`, `curiousbot perceive`, the skill
benches of the tests): the world from the scene, the `SimRobot`, and the `Explorer` from
`build_explorer` with the simulator's components (its detector and ground-truth poses).
The voxel map's workspace is the scene's room. One generator, seeded once, feeds the robot
and the detector, so a seed reproduces the run.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from curiousbot.agent import Explorer
from curiousbot.components import BUILTIN
from curiousbot.config import ExplorerConfig
from curiousbot.factory import build_explorer

if TYPE_CHECKING:
    from curiousbot.robots.sim import SimRobot, SimRobotConfig
    from curiousbot.sim.scene import Scene
    from curiousbot.sim.world import SimWorld


@dataclass
class SimSession:
    """The scene, its world, the robot and the explorer driving it (while the session is open)."""

    scene: Scene
    world: SimWorld
    robot: SimRobot
    explorer: Explorer


def room_config(config: ExplorerConfig, scene: Scene) -> ExplorerConfig:
    """`config` with the voxel map spanning the scene's room (floor to wall top)."""
    room = scene.room
    workspace = {"workspace_max_m": (*room.size_m, room.wall_height_m)}
    return config.model_copy(update={"voxel_map": config.voxel_map.model_copy(update=workspace)})


@contextmanager
def sim_session(
    scene: Scene,
    config: ExplorerConfig | None = None,
    *,
    seed: int = 0,
    robot_config: SimRobotConfig | None = None,
) -> Iterator[SimSession]:
    """Build the world of `scene`, the robot (front camera only by default) and the explorer;
    close the world on exit."""
    from curiousbot.robots.sim import SIM_COMPONENTS, SimRobot, SimRobotConfig
    from curiousbot.sim.world import SimWorld

    rng = np.random.default_rng(seed)
    with SimWorld.from_scene(scene) as world:
        robot = SimRobot(world, robot_config or SimRobotConfig(hand_camera=False), rng)
        explorer = build_explorer(
            robot,
            room_config(config or ExplorerConfig(), scene),
            components=BUILTIN | SIM_COMPONENTS,
            rng=rng,
        )
        yield SimSession(scene, world, robot, explorer)
