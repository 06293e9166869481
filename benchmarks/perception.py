"""Graph-constructor speed on rendered frames: ms per stage, OctoMap side by side.

    MUJOCO_GL=egl .venv/bin/python benchmarks/perception.py [--repeats 3] [--octomap-frames 3]

Frames (640x480, simulated D455 depth noise) are rendered from the built-in scenes at three
headings each; detections come from `SimDetector` beforehand, so the detector is not
timed. Each scene's frames run through a fresh `GraphConstructor` with a voxel map at 2 cm
over the scene's room (its walls, 2 m high: 3.5 x 3 m to 7 x 5 m, so at least as many
voxels in view as the 3 x 4 x 2 m target room). The same frames are then integrated into
a 10 x 10 x 3 m "house" grid holding the room, and into OctoMap (`pyoctomap`, a
benchmark-only dependency) at the same resolution. Each frame counts with the fastest of
`--repeats` runs (the machine is shared with other work); tables give the median, 90th
percentile and mean over frames. The last line is machine-readable:

    graph_update_hz=<N> voxel_ms=<N> octomap_ratio=<N> house_vs_room=<N>
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
from rich.console import Console
from rich.table import Table

from curiousbot.mapping import VoxelMap, VoxelMapConfig
from curiousbot.perception import GraphConstructor, SimDetector
from curiousbot.perception.constructor import STAGES
from curiousbot.robots.base import SE2Pose

SCENES = ("cabinet_corner", "check_underneath", "household", "open_drawers", "push_boxes",
          "flip_boxes")
HEADINGS_RAD = (0.0, 0.3, -0.3)
VOXEL_M = 0.02


def render_frames(width: int, height: int, seed: int):
    """(scene name, room size, [(frame, world_T_camera, detections)]) per scene."""
    from curiousbot.robots.sim.robot import SimRobot, SimRobotConfig
    from curiousbot.sim import load_scene
    from curiousbot.sim.world import SimWorld

    rng = np.random.default_rng(seed)
    detector = SimDetector(rng=np.random.default_rng(seed))
    out = []
    for name in SCENES:
        scene = load_scene(name, seed=seed)
        world = SimWorld.from_scene(scene)
        robot = SimRobot(world, SimRobotConfig(width=width, height=height, hand_camera=False),
                         rng)
        start = scene.robot_start
        frames = []
        for heading in HEADINGS_RAD:
            robot.move_base(SE2Pose(start.x, start.y, start.yaw + heading))
            frame = robot.observe()
            frames.append((frame, frame.world_T_camera_true, detector.detect(frame.rgb, frame)))
        out.append((name, (float(scene.room.size_m[0]), float(scene.room.size_m[1])), frames))
        world.close()
    return out


def grid_config(room_xy: tuple[float, float], size_m: tuple[float, float, float] | None
                ) -> VoxelMapConfig:
    """The room's own grid (size None), or a grid of `size_m` centred on the room."""
    if size_m is None:
        return VoxelMapConfig(voxel_size_m=VOXEL_M, workspace_min_m=(0.0, 0.0, 0.0),
                              workspace_max_m=(room_xy[0], room_xy[1], 2.0))
    centre = np.array(room_xy) / 2.0
    half = np.array(size_m[:2]) / 2.0
    return VoxelMapConfig(voxel_size_m=VOXEL_M, workspace_min_m=(*(centre - half), 0.0),
                          workspace_max_m=(*(centre + half), size_m[2]))


def time_constructor(scenes, repeats: int) -> dict[str, list[float]]:
    """Per frame and stage, the fastest of `repeats` runs (the machine is shared)."""
    runs: list[dict[str, list[float]]] = []
    for _ in range(repeats):
        per_stage: dict[str, list[float]] = {stage: [] for stage in (*STAGES, "total")}
        for _, room, frames in scenes:
            constructor = GraphConstructor(space_map=VoxelMap(grid_config(room, None)))
            for frame, pose, detections in frames:
                stats = constructor.update(frame, pose, detections)
                for stage in STAGES:
                    per_stage[stage].append(stats.timings_ms[stage])
                per_stage["total"].append(stats.total_ms)
        runs.append(per_stage)
    return {stage: np.min([run[stage] for run in runs], axis=0).tolist() for stage in runs[0]}


def time_voxels(scenes, sizes_m: list[tuple[float, float, float] | None], repeats: int
                ) -> list[list[float]]:
    """Per grid size and frame, the fastest of `repeats` voxel updates (ms).

    The grids take turns on each frame, so they see the same load on the machine.
    """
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
    return np.min(runs, axis=0).tolist()


def time_octomap(scenes, count: int, max_range_m: float) -> list[float]:
    import pyoctomap

    out = []
    flat = [f for _, _, frames in scenes for f in frames][:count]
    for frame, pose, _ in flat:
        depth = frame.sanitized().depth_m
        k = frame.intrinsics
        v, u = np.nonzero(depth > 0)
        z = depth[v, u].astype(np.float64)
        camera = np.stack([(u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z], axis=1)
        world = camera @ pose[:3, :3].T + pose[:3, 3]
        tree = pyoctomap.OcTree(VOXEL_M)
        start = time.perf_counter()
        tree.insertPointCloud(world, pose[:3, 3].copy(), max_range=max_range_m)
        out.append((time.perf_counter() - start) * 1e3)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--octomap-frames", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    console = Console()

    start = time.perf_counter()
    scenes = render_frames(640, 480, args.seed)
    frames = sum(len(f) for _, _, f in scenes)
    console.print(f"rendered {frames} frames from {len(scenes)} scenes in "
                  f"{time.perf_counter() - start:.1f} s (not timed below)")
    # Warm-up: compile the numba kernel and touch every code path once.
    time_constructor(scenes[:1], 1)

    stages = time_constructor(scenes, args.repeats)
    table = Table(title="graph update, 640x480, room grids at 2 cm (detector excluded); "
                        "per frame the fastest of the repeats")
    for column in ("stage", "median ms", "p90 ms", "mean ms"):
        table.add_column(column, justify="right" if column != "stage" else "left")
    for stage, values in stages.items():
        table.add_row(stage, f"{statistics.median(values):.2f}",
                      f"{np.percentile(values, 90):.2f}", f"{statistics.mean(values):.2f}")
    console.print(table)

    room, house = time_voxels(scenes, [None, (10.0, 10.0, 3.0)], args.repeats)
    octomap = time_octomap(scenes, args.octomap_frames, max_range_m=6.0)
    room_ms = statistics.median(room)
    house_ms = statistics.median(house)
    octo_ms = statistics.median(octomap)
    maps = Table(title="voxel update only, same frames, 2 cm")
    for column in ("map", "voxels", "median ms"):
        maps.add_column(column, justify="right" if column != "map" else "left")
    room_voxels = statistics.mean(VoxelMap(grid_config(r, None)).grid.num_voxels
                                  for _, r, _ in scenes)
    maps.add_row("ours, the scene's room x 2 m", f"{room_voxels:,.0f} (mean)", f"{room_ms:.2f}")
    maps.add_row("ours, house 10 x 10 x 3 m", f"{500 * 500 * 150:,}", f"{house_ms:.2f}")
    maps.add_row(f"OctoMap insertPointCloud ({len(octomap)} frames)", "sparse", f"{octo_ms:.1f}")
    console.print(maps)

    total_ms = statistics.median(stages["total"])
    voxel_ms = statistics.median(stages["voxel"])
    house_vs_room = float(np.median(np.array(house) / np.array(room)))  # frame by frame
    print(f"graph_update_hz={1000.0 / total_ms:.1f} voxel_ms={voxel_ms:.2f} "
          f"octomap_ratio={octo_ms / room_ms:.1f} house_vs_room={house_vs_room:.2f}")


if __name__ == "__main__":
    main()
