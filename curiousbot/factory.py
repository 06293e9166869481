"""Build the exploration pipeline from its configuration: the one place it is wired.

`build_explorer(robot, config)` turns an `ExplorerConfig` into an `Explorer` on `robot`:
the detector and pose estimator by name from `components` (the built-in ones, plus what
the robot's backend supplies: the simulator passes `BUILTIN | SIM_COMPONENTS`), the voxel
map, the graph constructor over it, the planner, and the loop settings. The CLI, the
evaluation and the tests' benches all call it, so a run is configured the same everywhere.
"""

from __future__ import annotations

import numpy as np

from curiousbot.agent import Explorer
from curiousbot.components import BUILTIN, Components
from curiousbot.config import ExplorerConfig
from curiousbot.mapping import VoxelMap
from curiousbot.perception import GraphConstructor
from curiousbot.planning import make_planner
from curiousbot.robots.base import Robot


def build_explorer(
    robot: Robot,
    config: ExplorerConfig | None = None,
    *,
    components: Components = BUILTIN,
    rng: np.random.Generator | None = None,
) -> Explorer:
    """An `Explorer` on `robot`, every stage built from `config` (default: the defaults).

    `rng` feeds what is random in the pipeline (the simulated detector's noise); give the
    robot's own generator to reproduce a run from one seed.
    """
    config = config or ExplorerConfig()
    rng = rng if rng is not None else np.random.default_rng(0)
    # Cheap stages first, so that a bad name fails before Open3D is loaded for the rgbd SLAM.
    planner = make_planner(config=config.planning)
    detector = components.build_detector(config.detector.name, config.detector_settings(), rng)
    pose_estimator = components.build_pose_estimator(config.slam)
    constructor = GraphConstructor(config.constructor, space_map=VoxelMap(config.voxel_map))
    return Explorer(
        robot=robot,
        detector=detector,
        pose_estimator=pose_estimator,
        constructor=constructor,
        planner=planner,
        survey_config=config.survey,
    )
