"""SLAM benchmark: ATE and speed of each pose estimator on exploration-like drives.

The sim robot (default D455 depth noise and odometry drift) explores each built-in scene
for a fixed simulated time: it picks free spots, turns towards them, drives there in short
steps, looks around and sometimes sits down to look low, taking a front-camera frame after
every step. Every estimator sees the same frames online. ATE RMSE is computed without any
alignment (the start pose is known), against the simulator's true camera pose.

    .venv/bin/python benchmarks/slam.py                # all built-in scenes, 2 min, seeds 0 1
    .venv/bin/python benchmarks/slam.py --quick        # 3 scenes, 40 s each, seeds 0 1
    .venv/bin/python benchmarks/slam.py --seeds 0 1 2  # more seeds (about 4 min each)

The last line reads `ate_rgbd_cm=<N> ate_odometry_cm=<N> rgbd_ms_per_frame=<N> min_ratio=<N>
    rgbd_max_ms=<N>` (one line):
the worst rgbd ATE over scenes x seeds with the odometry ATE of that same run, the slowest
run's ms per frame, the smallest odometry/rgbd ATE ratio of any run, and the slowest
single rgbd frame of all runs (a keyframe with loop closures or relocalization).
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import time
from dataclasses import dataclass

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
from rich.console import Console
from rich.table import Table

from curiousbot.components import BUILTIN
from curiousbot.robots.base import SE2Pose
from curiousbot.robots.sim import SIM_COMPONENTS, SimRobot, sim_truth
from curiousbot.sim import list_scenes, load_scene
from curiousbot.sim.scene import Scene
from curiousbot.sim.world import SimWorld
from curiousbot.slam import SlamConfig, SlamError, absolute_trajectory_error

ESTIMATORS = ("odometry", "rgbd", "ground_truth")
ROBOT_RADIUS_M = 0.6  # clearance kept from walls and object footprints
STEP_M = 0.1  # a frame every STEP_M of driving ...
TURN_STEP_RAD = math.radians(8.0)  # ... and every TURN_STEP_RAD of turning
QUICK_SCENES = ("household", "push_boxes", "open_drawers")


@dataclass
class Run:
    scene: str
    seed: int
    estimator: str
    frames: int
    ate_cm: float
    ate_deg: float
    max_cm: float
    ms_per_frame: float
    max_ms: float  # the slowest frame (keyframes with loop closure or relocalization)
    cpu_ms_per_frame: float
    detail: str = ""


class FreeSpace:
    """Where the robot center may be: inside the room, clear of object footprints."""

    def __init__(self, scene: Scene) -> None:
        self.size = scene.room.size_m
        self.discs = [
            (o.pose.x, o.pose.y, 0.5 * math.hypot(o.size_m[0], o.size_m[1]))
            for o in scene.objects
            if not o.hidden and o.z_m < 0.05  # objects on the floor
        ]
        self.walls = [(w.start, w.end, w.thickness_m) for w in scene.room.partitions]

    def free(self, x: float, y: float) -> bool:
        w, h = self.size
        r = ROBOT_RADIUS_M
        if not (r <= x <= w - r and r <= y <= h - r):
            return False
        if any(math.hypot(x - cx, y - cy) < r + cr for cx, cy, cr in self.discs):
            return False
        for (x0, y0), (x1, y1), thickness in self.walls:
            d = np.array([x1 - x0, y1 - y0])
            s = np.clip(np.dot([x - x0, y - y0], d) / max(d @ d, 1e-9), 0.0, 1.0)
            if math.hypot(x - x0 - s * d[0], y - y0 - s * d[1]) < r + thickness / 2:
                return False
        return True

    def segment_free(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        n = max(2, int(math.hypot(b[0] - a[0], b[1] - a[1]) / 0.05))
        return all(
            self.free(a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s)
            for s in np.linspace(0.0, 1.0, n)
        )


class Explorer:
    """Drives the robot exploration-like and feeds every frame to every estimator."""

    def __init__(
        self, scene: Scene, robot: SimRobot, rng: np.random.Generator, config: SlamConfig
    ) -> None:
        self.scene, self.robot, self.rng = scene, robot, rng
        self.space = FreeSpace(scene)
        self.estimators = {
            name: (BUILTIN | SIM_COMPONENTS).build_pose_estimator(
                config.model_copy(update={"estimator": name})
            )
            for name in ESTIMATORS
        }
        self.poses: dict[str, list[np.ndarray]] = {name: [] for name in ESTIMATORS}
        self.seconds: dict[str, float] = dict.fromkeys(ESTIMATORS, 0.0)
        self.max_seconds: dict[str, float] = dict.fromkeys(ESTIMATORS, 0.0)
        self.cpu_seconds: dict[str, float] = dict.fromkeys(ESTIMATORS, 0.0)
        self.truth: list[np.ndarray] = []

    def observe(self) -> None:
        frame = self.robot.observe("front")
        true_pose = sim_truth(frame, "the SLAM benchmark", SlamError).world_T_camera_true
        assert true_pose is not None  # the sim robot always knows it
        self.truth.append(true_pose)
        for name, estimator in self.estimators.items():
            t0, c0 = time.perf_counter(), time.process_time()
            self.poses[name].append(estimator.estimate(frame))
            elapsed = time.perf_counter() - t0
            self.seconds[name] += elapsed
            self.max_seconds[name] = max(self.max_seconds[name], elapsed)
            self.cpu_seconds[name] += time.process_time() - c0  # all threads

    def _go(self, goal: SE2Pose) -> None:
        self.robot.move_base(goal, timeout_s=5.0)
        self.observe()

    def turn_to(self, yaw: float) -> None:
        here = self.robot.odometry()
        delta = math.remainder(yaw - here.yaw, math.tau)
        steps = max(1, math.ceil(abs(delta) / TURN_STEP_RAD))
        for i in range(1, steps + 1):
            self._go(SE2Pose(here.x, here.y, here.yaw + delta * i / steps))

    def drive_to(self, x: float, y: float) -> None:
        here = self.robot.odometry()
        heading = math.atan2(y - here.y, x - here.x)
        self.turn_to(heading)
        here = self.robot.odometry()
        distance = math.hypot(x - here.x, y - here.y)
        steps = max(1, math.ceil(distance / STEP_M))
        for i in range(1, steps + 1):
            s = i / steps
            self._go(SE2Pose(here.x + (x - here.x) * s, here.y + (y - here.y) * s, heading))

    def pick_goal(self) -> tuple[float, float] | None:
        here = self.robot.odometry()
        w, h = self.space.size
        for _ in range(300):
            x, y = self.rng.uniform(0, w), self.rng.uniform(0, h)
            if 0.6 <= math.hypot(x - here.x, y - here.y) <= 2.5 and self.space.segment_free(
                (here.x, here.y), (x, y)
            ):
                return x, y
        return None

    def look_around(self) -> None:
        """Face the nearest visible object (what an explorer would inspect), glance aside."""
        here = self.robot.odometry()
        targets = [o for o in self.scene.objects if not o.hidden]
        if targets:
            obj = min(targets, key=lambda o: math.hypot(o.pose.x - here.x, o.pose.y - here.y))
            self.turn_to(math.atan2(obj.pose.y - here.y, obj.pose.x - here.x))
        glance = float(self.rng.uniform(0.4, 0.9)) * float(self.rng.choice([-1.0, 1.0]))
        self.turn_to(self.robot.odometry().yaw + glance)
        if self.rng.random() < 0.25:
            self.robot.sit()
            self.observe()
            self.robot.stand()
            self.observe()

    def explore(self, duration_s: float) -> None:
        world = self.robot.world
        start = world.time_s
        self.observe()
        while world.time_s - start < duration_s:
            goal = self.pick_goal()
            if goal is None:
                self.turn_to(self.robot.odometry().yaw + math.pi / 2)
                continue
            self.drive_to(*goal)
            self.look_around()


def run_scene(
    name: str, duration_s: float, seed: int, config: SlamConfig | None = None
) -> list[Run]:
    scene = load_scene(name, seed=seed)
    world = SimWorld.from_scene(scene)
    try:
        robot = SimRobot(world, rng=np.random.default_rng(seed))
        explorer = Explorer(scene, robot, np.random.default_rng(seed + 1), config or SlamConfig())
        explorer.explore(duration_s)
    finally:
        world.close()
    runs = []
    for estimator_name, poses in explorer.poses.items():
        error = absolute_trajectory_error(poses, explorer.truth)
        stats = getattr(explorer.estimators[estimator_name], "stats", None)
        detail = (
            f"kf={stats.keyframes} lc={stats.loop_closures} rl={stats.relocalizations} "
            f"fb={stats.fallbacks}"
            if stats is not None
            else ""
        )
        runs.append(
            Run(
                scene=name,
                seed=seed,
                estimator=estimator_name,
                frames=error.frames,
                ate_cm=100 * error.rmse_m,
                ate_deg=math.degrees(error.rmse_rad),
                max_cm=100 * error.max_m,
                ms_per_frame=1000 * explorer.seconds[estimator_name] / error.frames,
                max_ms=1000 * explorer.max_seconds[estimator_name],
                cpu_ms_per_frame=1000 * explorer.cpu_seconds[estimator_name] / error.frames,
                detail=detail,
            )
        )
    return runs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="3 scenes, 40 s each")
    parser.add_argument("--scenes", nargs="*", help="scene names (default: all built-in)")
    parser.add_argument("--duration", type=float, help="simulated seconds per scene")
    parser.add_argument(
        "--seeds", type=int, nargs="+", default=[0, 1], help="scene and drive seeds (default 0 1)"
    )
    parser.add_argument(
        "--registration",
        default="{}",
        help="JSON overrides of RegistrationConfig, e.g. '{\"downsample\": 3}'",
    )
    args = parser.parse_args()
    defaults = SlamConfig()
    config = defaults.model_copy(
        update={
            "registration": defaults.registration.model_validate(
                {**defaults.registration.model_dump(), **json.loads(args.registration)}
            )
        }
    )
    logging.basicConfig(level=logging.ERROR)
    scenes = args.scenes or (list(QUICK_SCENES) if args.quick else list_scenes())
    duration = args.duration or (40.0 if args.quick else 120.0)

    console = Console(width=120)
    runs: list[Run] = []
    for seed in args.seeds:
        for name in scenes:
            t0 = time.perf_counter()
            runs += run_scene(name, duration, seed, config)
            console.log(f"{name} seed {seed}: {time.perf_counter() - t0:.0f} s wall")

    def odometry_of(run: Run) -> Run:
        return next(
            r
            for r in runs
            if r.estimator == "odometry" and r.scene == run.scene and r.seed == run.seed
        )

    def ratio(run: Run) -> float:
        """How many times lower than odometry this run's ATE is."""
        return odometry_of(run).ate_cm / max(run.ate_cm, 1e-9)

    table = Table(title=f"SLAM: ATE RMSE without alignment, {duration:.0f} s drives")
    columns = (
        "scene",
        "seed",
        "estimator",
        "frames",
        "ATE cm",
        "ATE deg",
        "max cm",
        "ratio",
        "ms/frame",
        "max ms",
        "cpu ms",
    )
    for column in (*columns, ""):
        table.add_column(column, justify="left" if column in ("scene", "estimator") else "right")
    for r in runs:
        table.add_row(
            r.scene,
            str(r.seed),
            r.estimator,
            str(r.frames),
            f"{r.ate_cm:.2f}",
            f"{r.ate_deg:.2f}",
            f"{r.max_cm:.2f}",
            f"{ratio(r):.1f}x" if r.estimator == "rgbd" else "",
            f"{r.ms_per_frame:.1f}",
            f"{r.max_ms:.0f}",
            f"{r.cpu_ms_per_frame:.1f}",
            r.detail,
        )
    console.print(table)

    rgbd = [r for r in runs if r.estimator == "rgbd"]
    worst = max(rgbd, key=lambda r: r.ate_cm)
    print(
        f"ate_rgbd_cm={worst.ate_cm:.2f} ate_odometry_cm={odometry_of(worst).ate_cm:.2f} "
        f"rgbd_ms_per_frame={max(r.ms_per_frame for r in rgbd):.1f} "
        f"min_ratio={min(ratio(r) for r in rgbd):.1f} "
        f"rgbd_max_ms={max(r.max_ms for r in rgbd):.0f}"
    )


if __name__ == "__main__":
    main()
