"""Graph-constructor speed on rendered frames: ms per stage, OctoMap side by side.

    MUJOCO_GL=egl .venv/bin/python benchmarks/perception.py [--octomap-frames 6] [--repeats 5]

Frames (640x480, simulated D455 depth noise) are rendered beforehand, so neither the
renderer nor the detector (`SimDetector`, run beforehand) is timed:

- scenes: the built-in scenes at three headings each, every scene through a fresh
  `GraphConstructor` with a voxel map at 2 cm over the scene's room (its floor plan,
  2 m high: 3.5 x 3 m to 6 x 5 m);
- tour: the household scene at 24 headings from each of 3 positions (72 frames), one
  constructor for all of them, so the graph and its memory grow as they would in use.

Each frame is timed once (single pass) and tables give the mean, median and 90th
percentile over frames. The voxel update alone is then timed on the scenes' frames in
three grids at 2 cm, taking turns on each frame so that they see the same machine load:
the scene's room, the 3 x 4 x 2 m room of the target (placed at the room's center) and a
10 x 10 x 3 m "house" holding the room. OctoMap (`pyoctomap`, a benchmark-only
dependency) integrates the first frame of each scene at 2 cm, and our room grid the same
frame right after it: the ratio is taken frame by frame.

The last line is machine-readable:

    graph_update_hz=<N> voxel_ms=<N> octomap_ratio=<N> house_vs_room=<N>

graph_update_hz: 1000 / mean per-frame update time over every timed frame (scenes and
tour); voxel_ms: mean voxel update in the 3 x 4 x 2 m room; octomap_ratio: median over
frames of OctoMap's time / ours (scene's room grid); house_vs_room: median over frames of
house grid / scene's room grid, each frame's time there the fastest of `--repeats`
interleaved passes (a ratio of the work, not of the machine's load at that moment; the
voxel table gives the first, single pass).
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
from numpy.typing import NDArray
from rich.console import Console
from rich.table import Table

from curiousbot.geometry import unproject
from curiousbot.mapping import VoxelMap, VoxelMapConfig
from curiousbot.perception import GraphConstructor
from curiousbot.perception.constructor import STAGES
from curiousbot.robots.base import SE2Pose
from curiousbot.robots.sim import SimDetector

SCENES = (
    "cabinet_corner",
    "check_underneath",
    "household",
    "open_drawers",
    "push_boxes",
    "flip_boxes",
)
HEADINGS_RAD = (0.0, 0.3, -0.3)
TOUR_SCENE = "household"
TOUR_POSITIONS_XY = ((1.6, 1.0), (2.6, 1.6), (1.2, 1.9))
TOUR_HEADINGS = 24
VOXEL_M = 0.02
TARGET_ROOM_M = (3.0, 4.0, 2.0)
HOUSE_M = (10.0, 10.0, 3.0)


def _robot(scene, width: int, height: int, rng: np.random.Generator):
    from curiousbot.robots.sim.robot import SimRobot, SimRobotConfig
    from curiousbot.sim.world import SimWorld

    world = SimWorld.from_scene(scene)
    robot = SimRobot(world, SimRobotConfig(width=width, height=height, hand_camera=False), rng)
    return world, robot


def render_scenes(width: int, height: int, seed: int):
    """(scene name, room size, [(frame, world_T_camera, detections)]) per scene."""
    from curiousbot.sim import load_scene

    rng = np.random.default_rng(seed)
    detector = SimDetector(rng=np.random.default_rng(seed))
    out = []
    for name in SCENES:
        scene = load_scene(name, seed=seed)
        world, robot = _robot(scene, width, height, rng)
        start = scene.robot_start
        frames = []
        for heading in HEADINGS_RAD:
            robot.move_base(SE2Pose(start.x, start.y, start.yaw + heading))
            frame = robot.observe()
            frames.append(
                (frame, frame.truth.world_T_camera_true, detector.detect(frame.rgb, frame))
            )
        out.append((name, (float(scene.room.size_m[0]), float(scene.room.size_m[1])), frames))
        world.close()
    return out


def render_tour(width: int, height: int, seed: int):
    """The household at TOUR_HEADINGS headings from each of TOUR_POSITIONS_XY."""
    from curiousbot.sim import load_scene

    rng = np.random.default_rng(seed + 1)
    detector = SimDetector(rng=np.random.default_rng(seed + 1))
    scene = load_scene(TOUR_SCENE, seed=seed)
    world, robot = _robot(scene, width, height, rng)
    frames = []
    for x, y in TOUR_POSITIONS_XY:
        for step in range(TOUR_HEADINGS):
            yaw = scene.robot_start.yaw + step * 2 * math.pi / TOUR_HEADINGS
            robot.move_base(SE2Pose(x, y, yaw))
            frame = robot.observe()
            frames.append(
                (frame, frame.truth.world_T_camera_true, detector.detect(frame.rgb, frame))
            )
    world.close()
    room = (float(scene.room.size_m[0]), float(scene.room.size_m[1]))
    return TOUR_SCENE, room, frames


def grid_config(
    room_xy: tuple[float, float], size_m: tuple[float, float, float] | None
) -> VoxelMapConfig:
    """The room's own grid, 2 m high (size None), or a grid of `size_m` centered on the room."""
    if size_m is None:
        return VoxelMapConfig(
            voxel_size_m=VOXEL_M,
            workspace_min_m=(0.0, 0.0, 0.0),
            workspace_max_m=(room_xy[0], room_xy[1], 2.0),
        )
    center = np.array(room_xy) / 2.0
    half = np.array(size_m[:2]) / 2.0
    return VoxelMapConfig(
        voxel_size_m=VOXEL_M,
        workspace_min_m=(*(center - half), 0.0),
        workspace_max_m=(*(center + half), size_m[2]),
    )


def time_constructor(sequences) -> tuple[dict[str, list[float]], list[GraphConstructor]]:
    """Per frame and stage, the time of one pass (ms); one constructor per sequence."""
    per_stage: dict[str, list[float]] = {stage: [] for stage in (*STAGES, "total")}
    constructors = []
    for _, room, frames in sequences:
        constructor = GraphConstructor(space_map=VoxelMap(grid_config(room, None)))
        for frame, pose, detections in frames:
            stats = constructor.update(frame, pose, detections)
            for stage in STAGES:
                per_stage[stage].append(stats.timings_ms[stage])
            per_stage["total"].append(stats.total_ms)
        constructors.append(constructor)
    return per_stage, constructors


def time_voxels(
    scenes, sizes_m: list[tuple[float, float, float] | None], repeats: int = 1
) -> list[NDArray[np.float64]]:
    """Per grid size: ms of each voxel update, shape (repeats, frames); grids take turns
    on each frame, and every repeat starts from empty grids."""
    runs = []
    for _ in range(repeats):
        out: list[list[float]] = [[] for _ in sizes_m]
        for _, room, frames in scenes:
            vmaps = [VoxelMap(grid_config(room, size)) for size in sizes_m]
            for frame, pose, _ in frames:
                depth = frame.sanitized().depth_m
                for index, vmap in enumerate(vmaps):
                    start = time.perf_counter()
                    vmap.integrate(depth, frame.intrinsics, pose)
                    out[index].append((time.perf_counter() - start) * 1e3)
        runs.append(out)
    return [np.array([run[index] for run in runs]) for index in range(len(sizes_m))]


def time_octomap_and_ours(
    scenes, count: int, max_range_m: float
) -> tuple[list[float], list[float]]:
    """OctoMap insertPointCloud and our room-grid update on the same frames (ms each).

    Both start empty for each frame: OctoMap a new tree, ours a new grid.
    """
    import pyoctomap

    octo, ours = [], []
    firsts = [(room, frames[0]) for _, room, frames in scenes]
    for room, (frame, pose, _) in firsts[:count]:
        depth = frame.sanitized().depth_m
        k = frame.intrinsics
        v, u = np.nonzero(depth > 0)
        z = depth[v, u].astype(np.float64)
        camera = np.stack([*unproject(k.pinhole, u, v, z), z], axis=1)
        world = camera @ pose[:3, :3].T + pose[:3, 3]
        tree = pyoctomap.OcTree(VOXEL_M)
        start = time.perf_counter()
        tree.insertPointCloud(world, pose[:3, 3].copy(), max_range=max_range_m)
        octo.append((time.perf_counter() - start) * 1e3)
        vmap = VoxelMap(grid_config(room, None))
        start = time.perf_counter()
        vmap.integrate(depth, k, pose)
        ours.append((time.perf_counter() - start) * 1e3)
    return octo, ours


def _row(table: Table, name: str, values: list[float], *extra: str) -> None:
    table.add_row(
        name,
        f"{statistics.mean(values):.2f}",
        f"{statistics.median(values):.2f}",
        f"{np.percentile(values, 90):.2f}",
        *extra,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--octomap-frames", type=int, default=6)
    parser.add_argument("--repeats", type=int, default=5, help="passes for house_vs_room")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    console = Console()

    start = time.perf_counter()
    scenes = render_scenes(640, 480, args.seed)
    tour = render_tour(640, 480, args.seed)
    count = sum(len(f) for _, _, f in scenes) + len(tour[2])
    console.print(f"rendered {count} frames in {time.perf_counter() - start:.1f} s (not timed)")
    rooms = ", ".join(f"{name} {r[0]:g} x {r[1]:g}" for name, r, _ in scenes)
    console.print(f"scene rooms (m, grids 2 m high): {rooms}")
    # Warm-up: compile the numba kernels and touch every code path once.
    time_constructor(scenes[:1])
    time_voxels(scenes[:1], [None])

    scene_stages, _ = time_constructor(scenes)
    tour_stages, (tour_constructor,) = time_constructor([tour])
    table = Table(
        title="graph update, 640x480, voxel map over the scene's room at 2 cm "
        "(detector excluded), one pass per frame"
    )
    for column in ("stage", "mean ms", "median ms", "p90 ms"):
        table.add_column(column, justify="right" if column != "stage" else "left")
    for stage, values in scene_stages.items():
        _row(
            table, f"{stage} (scenes, {len(values)} frames)" if stage == "total" else stage, values
        )
    nodes = len(tour_constructor.graph.non_root_nodes())
    for stage in ("associate", "voxel", "total"):
        _row(
            table,
            f"{stage}, household tour ({len(tour_stages[stage])} frames, {nodes} nodes at the end)",
            tour_stages[stage],
        )
    console.print(table)

    sizes = [None, TARGET_ROOM_M, HOUSE_M]
    room_runs, target_runs, house_runs = time_voxels(scenes, sizes, max(args.repeats, 1))
    room, target, house = (runs[0].tolist() for runs in (room_runs, target_runs, house_runs))
    octomap, ours_same = time_octomap_and_ours(scenes, args.octomap_frames, max_range_m=6.0)
    maps = Table(title=f"voxel update only, the {len(room)} scene frames, 2 cm")
    for column in ("map", "mean ms", "median ms", "p90 ms", "voxels"):
        maps.add_column(column, justify="right" if column != "map" else "left")
    room_voxels = statistics.mean(
        VoxelMap(grid_config(r, None)).grid.num_voxels for _, r, _ in scenes
    )
    target_voxels = VoxelMap(grid_config((3.0, 4.0), TARGET_ROOM_M)).grid.num_voxels
    house_voxels = VoxelMap(grid_config((3.0, 4.0), HOUSE_M)).grid.num_voxels
    _row(maps, "ours, the scene's room x 2 m", room, f"{room_voxels:,.0f} (mean)")
    _row(maps, "ours, 3 x 4 x 2 m room at the room's center", target, f"{target_voxels:,}")
    _row(maps, "ours, house 10 x 10 x 3 m", house, f"{house_voxels:,}")
    _row(maps, f"OctoMap insertPointCloud ({len(octomap)} frames)", octomap, "sparse")
    _row(maps, "ours on those frames (scene's room)", ours_same, f"{room_voxels:,.0f} (mean)")
    console.print(maps)

    every_total = scene_stages["total"] + tour_stages["total"]
    octomap_ratio = float(np.median(np.array(octomap) / np.array(ours_same)))
    # Frame by frame, each grid's fastest pass: the ratio of the work done.
    house_vs_room = float(np.median(house_runs.min(axis=0) / room_runs.min(axis=0)))
    print(
        f"graph_update_hz={1000.0 / statistics.mean(every_total):.1f} "
        f"voxel_ms={statistics.mean(target):.2f} octomap_ratio={octomap_ratio:.1f} "
        f"house_vs_room={house_vs_room:.2f}"
    )


if __name__ == "__main__":
    main()
