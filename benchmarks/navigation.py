"""Navigation benchmark: planning time per query, and frontier exploration of every scene.

1. Planning. Synthetic rooms of 5 x 4 m and 10 x 10 m (a voxel map at 2 cm, 1 m high,
   every voxel seen; a partition wall with a 1.2 m doorway; 8 or 30 random boxes that are
   half voxel surfaces, half graph nodes), seeded. For each room, random start and goal
   poses on free floor: the time to build the floor grid from the voxel map and graph, to
   plan a path (`plan_path`), to pick the next frontier viewpoint (half the room left
   unexplored) and to find a facing pose.
2. Exploration. Each built-in scene (`--seeds`, default 0): the sim robot with default
   perception (noisy sim detector, `rgbd` SLAM, the graph constructor and its voxel map)
   looks around (5 views), then repeatedly asks `PathNavigator.next_viewpoint`, drives
   there with `go_to` and looks around (3 views), until no viewpoint is left or
   `--max-stops`. Reported: the covered fraction of the reachable floor, stops, frames,
   wall and sim time, failed drives, and furniture contacts (control ticks in which a
   robot geom touched anything but the floor, and what).

    MUJOCO_GL=egl .venv/bin/python benchmarks/navigation.py             # all, 640 x 480
    MUJOCO_GL=egl .venv/bin/python benchmarks/navigation.py --quick     # 320 x 240, 3 scenes
    MUJOCO_GL=egl .venv/bin/python benchmarks/navigation.py --seeds 0 1 2 --scenes household

The last line reads `plan_ms_5x4=<N> plan_ms_10x10=<N> viewpoint_ms_10x10=<N>
coverage_mean=<N> coverage_min=<N> explore_s_mean=<N> furniture_contacts=<N>`: the median
plan time per query in each room, the median viewpoint choice in the large room, the mean
and lowest final coverage over the runs (scenes x seeds), the mean exploration wall time,
and the contacts summed over the runs.
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
from rich.console import Console
from rich.table import Table

from curiousbot.agent import Explorer, SurveyConfig
from curiousbot.graph.node import ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.mapping.floor_grid import FloorGrid
from curiousbot.mapping.frontiers import next_viewpoint
from curiousbot.mapping.labels import VoxelLabel
from curiousbot.mapping.path_search import PathConfig, PlannedPath, cost_to_go, plan_path
from curiousbot.mapping.viewpoints import facing_poses
from curiousbot.mapping.voxel_map import VoxelMap, VoxelMapConfig
from curiousbot.robots.base import SE2Pose
from curiousbot.skills.navigation import PathNavigator

QUICK_SCENES = ("household", "push_boxes", "open_drawers")


# -- planning -----------------------------------------------------------------------------
def synthetic_room(
    size: tuple[float, float], boxes: int, seed: int
) -> tuple[VoxelMap, ObjectGraph]:
    rng = np.random.default_rng(seed)
    vmap = VoxelMap(VoxelMapConfig(voxel_size_m=0.02, workspace_max_m=(*size, 1.0)))
    vmap.labels[:] = VoxelLabel.FREE
    vmap.labels[:, :, 0] = VoxelLabel.UNKNOWN
    graph = ObjectGraph()

    def fill(low: np.ndarray, high: np.ndarray) -> None:
        box = vmap.grid.index_box((*low, 0.0), (*high, 0.8))
        if box is not None:
            (a, b, c), (d, e, f) = box
            vmap.labels[a:d, b:e, c:f] = VoxelLabel.UNKNOWN

    wall_x = size[0] / 2
    door = rng.uniform(0.5, size[1] - 1.7)
    fill(np.array([wall_x, 0.0]), np.array([wall_x + 0.1, door]))
    fill(np.array([wall_x, door + 1.2]), np.array([wall_x + 0.1, size[1]]))
    for index in range(boxes):
        low = rng.uniform([0.3, 0.3], [size[0] - 1.0, size[1] - 1.0])
        high = low + rng.uniform(0.2, 0.7, size=2)
        if index % 2:
            fill(low, high)
        else:
            graph.add_node(
                ObjectNode(
                    id=index + 1,
                    label="box",
                    bounds_min=np.array([*low, 0.0]),
                    bounds_max=np.array([*high, 0.5]),
                )
            )
    return vmap, graph


@dataclass
class PlanStats:
    room: str
    build_ms: list[float] = field(default_factory=list)
    plan_ms: list[float] = field(default_factory=list)
    found: int = 0
    viewpoint_ms: list[float] = field(default_factory=list)
    facing_ms: list[float] = field(default_factory=list)


def free_pose(grid: FloorGrid, rng: np.random.Generator, clearance_m: float = 0.8) -> SE2Pose:
    """A random pose on the floor with at least `clearance_m` around it."""
    cells = np.argwhere(grid.clearance_m >= clearance_m)
    x, y = grid.center_of(cells[rng.integers(len(cells))])[0]
    return SE2Pose(float(x), float(y), float(rng.uniform(-math.pi, math.pi)))


def bench_planning(
    name: str, size: tuple[float, float], boxes: int, queries: int, seed: int
) -> PlanStats:
    stats = PlanStats(name)
    rng = np.random.default_rng(seed)
    vmap, graph = synthetic_room(size, boxes, seed)
    FloorGrid.build(vmap, graph)  # warm up
    for _ in range(queries):
        t0 = time.perf_counter()
        grid = FloorGrid.build(vmap, graph)
        stats.build_ms.append(1e3 * (time.perf_counter() - t0))
        start, goal = free_pose(grid, rng), free_pose(grid, rng)
        grid = FloorGrid.build(vmap, graph, robot_pose=start)
        t0 = time.perf_counter()
        path = plan_path(grid, start, goal)
        stats.plan_ms.append(1e3 * (time.perf_counter() - t0))
        stats.found += isinstance(path, PlannedPath)
        t0 = time.perf_counter()
        costs = cost_to_go(grid, (start.x, start.y), PathConfig())
        facing_poses(grid, (goal.x, goal.y), (1.3, 1.6), costs)
        stats.facing_ms.append(1e3 * (time.perf_counter() - t0))
    # Viewpoints: the far half of the room unexplored.
    half = vmap.labels.copy()
    vmap.labels[int(vmap.grid.shape[0] * 0.6) :, :, :] = VoxelLabel.UNEXPLORED
    for _ in range(max(3, queries // 5)):
        grid = FloorGrid.build(vmap, graph)
        start = free_pose(grid, rng, grid.footprint.radius_m)
        grid = FloorGrid.build(vmap, graph, robot_pose=start)
        t0 = time.perf_counter()
        next_viewpoint(grid, start)
        stats.viewpoint_ms.append(1e3 * (time.perf_counter() - t0))
    vmap.labels[:] = half
    return stats


# -- exploration --------------------------------------------------------------------------
class _Tracking:
    """A pose estimator that keeps the latest world <- odometry correction."""

    def __init__(self, inner: Any) -> None:
        self.inner, self.name = inner, inner.name
        self.world_T_odom = np.eye(4)

    def estimate(self, frame: Any) -> np.ndarray:
        world_T_camera = self.inner.estimate(frame)
        self.world_T_odom = world_T_camera @ np.linalg.inv(frame.world_T_camera_odom)
        return world_T_camera

    def reset(self) -> None:
        self.inner.reset()


@dataclass
class Exploration:
    scene: str
    seed: int
    coverage_start: float
    coverage: float
    stops: int
    failed: int
    frames: int
    wall_s: float
    sim_s: float
    driven_m: float
    contacts: dict[str, int]


def explore(scene: str, seed: int, width: int, height: int, max_stops: int) -> Exploration:
    from curiousbot.mapping.voxel_map import VoxelMap as Map
    from curiousbot.perception import GraphConstructor
    from curiousbot.planning import make_planner
    from curiousbot.robots.sim.detector import SimDetector, SimDetectorConfig
    from curiousbot.robots.sim.robot import SimRobot, SimRobotConfig
    from curiousbot.sim.scene import load_scene
    from curiousbot.sim.world import SimWorld
    from curiousbot.slam import make_pose_estimator

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "skills"))
    from harness import RobotContacts  # the tests' contact counter (sim ground truth)

    t0 = time.perf_counter()
    loaded = load_scene(scene, seed=seed)
    room = loaded.room
    rng = np.random.default_rng(seed)
    tracking = _Tracking(make_pose_estimator("rgbd"))
    with SimWorld.from_scene(loaded) as world:
        contacts = RobotContacts(world)
        robot = SimRobot(world, SimRobotConfig(width=width, height=height, hand_camera=False), rng)
        voxel_map = Map(VoxelMapConfig(workspace_max_m=(*room.size_m, room.wall_height_m)))
        explorer = Explorer(
            robot=robot,
            detector=SimDetector(SimDetectorConfig(), rng),
            pose_estimator=tracking,
            constructor=GraphConstructor(space_map=voxel_map),
            planner=make_planner("rule"),
        )
        sim_start = world.time_s
        explorer.survey(SurveyConfig(headings=5))
        nav = PathNavigator.from_constructor(
            robot,
            explorer.constructor,
            lambda: tracking.world_T_odom,
            perceive=lambda: explorer.perceive(),
        )
        start = nav.coverage().fraction
        stops = failed = 0
        driven = 0.0
        while stops < max_stops:
            viewpoint = nav.next_viewpoint()
            if viewpoint is None:
                break
            result = nav.go_to(viewpoint)
            stops += 1
            failed += not result.success
            driven += result.path_length_m
            explorer.survey(SurveyConfig(headings=3))
        final = nav.coverage().fraction
        return Exploration(
            scene,
            seed,
            start,
            final,
            stops,
            failed,
            explorer.frames_seen,
            time.perf_counter() - t0,
            world.time_s - sim_start,
            driven,
            dict(contacts.touched),
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="320 x 240, 3 scenes, fewer queries")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--queries", type=int, default=40)
    parser.add_argument("--max-stops", type=int, default=10)
    parser.add_argument("--scenes", nargs="*", default=None)
    args = parser.parse_args()
    logging.basicConfig(level=logging.ERROR)
    console = Console(width=120)
    from curiousbot.sim.scene import list_scenes

    queries = 10 if args.quick else args.queries
    width, height = (320, 240) if args.quick else (640, 480)
    scenes = args.scenes or (list(QUICK_SCENES) if args.quick else list_scenes())

    plans = [
        bench_planning("5 x 4 m", (5.0, 4.0), 8, queries, args.seeds[0]),
        bench_planning("10 x 10 m", (10.0, 10.0), 30, queries, args.seeds[0]),
    ]
    table = Table(title="Planning per query (ms; median / p90)")
    for column in ("room", "floor grid", "plan_path", "found", "facing pose", "next viewpoint"):
        table.add_column(column, justify="right")

    def cell(values: list[float]) -> str:
        return f"{np.median(values):.1f} / {np.percentile(values, 90):.1f}"

    for stats in plans:
        table.add_row(
            stats.room,
            cell(stats.build_ms),
            cell(stats.plan_ms),
            f"{stats.found}/{len(stats.plan_ms)}",
            cell(stats.facing_ms),
            cell(stats.viewpoint_ms),
        )
    console.print(table)

    runs = []
    for scene in scenes:
        for seed in args.seeds:
            runs.append(explore(scene, seed, width, height, args.max_stops))
            run = runs[-1]
            console.print(
                f"{scene} seed {seed}: coverage {run.coverage_start:.2f} -> {run.coverage:.2f}, "
                f"{run.stops} stops, {run.wall_s:.1f} s"
            )
    table = Table(title=f"Frontier exploration ({width} x {height})")
    for column in (
        "scene",
        "seed",
        "coverage",
        "stops",
        "failed",
        "frames",
        "driven m",
        "wall s",
        "sim s",
        "furniture contacts",
    ):
        table.add_column(column, justify="right")
    for run in runs:
        touched = ", ".join(f"{k} {v}" for k, v in sorted(run.contacts.items())) or "0"
        table.add_row(
            run.scene,
            str(run.seed),
            f"{run.coverage_start:.2f} -> {run.coverage:.3f}",
            str(run.stops),
            str(run.failed),
            str(run.frames),
            f"{run.driven_m:.1f}",
            f"{run.wall_s:.1f}",
            f"{run.sim_s:.1f}",
            touched,
        )
    console.print(table)
    coverages = [r.coverage for r in runs]
    print(
        f"plan_ms_5x4={np.median(plans[0].plan_ms):.1f} "
        f"plan_ms_10x10={np.median(plans[1].plan_ms):.1f} "
        f"viewpoint_ms_10x10={np.median(plans[1].viewpoint_ms):.1f} "
        f"coverage_mean={np.mean(coverages):.3f} coverage_min={np.min(coverages):.3f} "
        f"explore_s_mean={np.mean([r.wall_s for r in runs]):.1f} "
        f"furniture_contacts={sum(sum(r.contacts.values()) for r in runs)}"
    )


if __name__ == "__main__":
    main()
