"""`curiousbot explore --robot spot`: the exploration loop on a Spot, over the Spot SDK.

The loop, the skills and the files are the simulator's (`curiousbot.run.ExplorationRun`);
only the robot differs: a `SpotRobot` from `curiousbot.robots.spot.connect`. The scene
file gives the room's size (the voxel map's workspace). With the `sim` detector (the
default) the robot must be the emulator (`curiousbot spot-emulator`): its frames carry the
simulator's segmentation through extra image sources. A real Spot needs a real detector
(`detector.name: ultralytics` in `--config`). There is no ground truth here: the run
reports what it did, and the emulator, when started with `--judge-out`, what the physics
says of it.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from curiousbot.components import BUILTIN
from curiousbot.config import ExplorerConfig, config_fingerprint
from curiousbot.errors import RobotError
from curiousbot.eval.session import room_config
from curiousbot.factory import build_explorer
from curiousbot.outputs import check_output_dir
from curiousbot.robots.base import Frame
from curiousbot.run import RUN_FILES, ExplorationRun
from curiousbot.skills.library import skill_library


class _TimedObserve:
    """Counts the robot's `observe` calls and their wall time (ms per image over gRPC)."""

    def __init__(self, robot: Any) -> None:
        self.robot = robot
        self.calls = 0
        self.seconds = 0.0
        self._observe = robot.observe

        def observe(camera: str = "front") -> Frame:
            started = time.perf_counter()
            try:
                frame: Frame = self._observe(camera)
                return frame
            finally:
                self.calls += 1
                self.seconds += time.perf_counter() - started

        robot.observe = observe

    @property
    def ms_per_image(self) -> float | None:
        return None if self.calls == 0 else 1000.0 * self.seconds / self.calls


def run_spot_explore(
    scene_name: str,
    out_dir: Path,
    config: ExplorerConfig,
    *,
    hostname: str,
    port: int | None = None,
    ca_file: Path | None = None,
    seed: int = 0,
    goal: str | None = None,
    username: str | None = None,
    password: str | None = None,
) -> dict[str, Any]:
    """Explore with a Spot at `hostname`; write the run files in `out_dir`; return metrics."""
    from curiousbot.sim.scene import load_scene

    scene = load_scene(scene_name, seed=seed)
    check_output_dir(out_dir, (*RUN_FILES, "report.html"), option="--out")
    config = room_config(config, scene)
    emulated = config.detector.name == "sim"
    if emulated:
        from curiousbot.robots.sim import SIM_COMPONENTS
        from curiousbot.robots.spot_emulator.truth import connect_to_emulator

        if port is None or ca_file is None:
            raise RobotError(
                "the sim detector runs only against the emulator (curiousbot spot-emulator): "
                "give its --port and --ca-file, or set detector.name: ultralytics in --config "
                "for a real Spot"
            )
        robot = connect_to_emulator(port, ca_file, username, password)
        components = BUILTIN | SIM_COMPONENTS
    else:
        from curiousbot.robots.spot import connect

        robot = connect(hostname, port, ca_file, username, password)
        components = BUILTIN
    started = time.monotonic()
    with robot:
        timing = _TimedObserve(robot)
        explorer = build_explorer(
            robot, config, components=components, rng=np.random.default_rng(seed)
        )
        run = ExplorationRun(
            explorer,
            skill_library(config.skills),
            out_dir,
            loop_config=config.loop,
            navigation=config.navigation,
            goal=goal,
            identity={"robot": "spot", "scene": scene.name, "config": config_fingerprint(config)},
            rng=np.random.default_rng([seed, 1]),
            clock=lambda: time.monotonic() - started,
        )
        outcome = run.run()
        metrics = run.finish(
            outcome,
            {
                "robot": "spot",
                "hostname": hostname,
                "scene": scene.name,
                "images": timing.calls,
                "ms_per_image": None
                if timing.ms_per_image is None
                else round(timing.ms_per_image, 1),
            },
        )
    from curiousbot.viz.report import write_run_report

    write_run_report(out_dir)
    return metrics
