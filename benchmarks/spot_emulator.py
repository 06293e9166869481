"""The Spot path over gRPC: ms per image, a check_robot run, and a survey through the SDK.

Starts `curiousbot spot-emulator` in its own process (as a user would; 640x480, depth
noise and odometry drift on), connects with `curiousbot.robots.spot` over TLS, and
measures:
- connect: authenticate, time sync, lease, power on, stand (s);
- ms per `observe()` over gRPC (colour + depth, and the emulator's segmentation for the
  simulated detector), JPEG and raw colour, median over the frames;
- a `check_robot` run (s);
- a survey of the scene through the SDK (the `Explorer` on a `SpotRobot`: SLAM, simulated
  detector, graph, rule planner), against the same survey on the in-process sim robot.

    .venv/bin/python benchmarks/spot_emulator.py [--scene flip_boxes] [--frames 20]
"""

from __future__ import annotations

import argparse
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from curiousbot.agent import Explorer, SurveyConfig
from curiousbot.graph.metrics import compare_graphs
from curiousbot.mapping import VoxelMap, VoxelMapConfig
from curiousbot.perception import GraphConstructor
from curiousbot.planning import make_planner
from curiousbot.robots.check import check_robot
from curiousbot.robots.spot import SpotConfig
from curiousbot.robots.spot_emulator.truth import connect_to_emulator
from curiousbot.sim.ground_truth import ground_truth
from curiousbot.sim.scene import load_scene
from curiousbot.slam import make_pose_estimator

try:  # where the simulated detector lives moved with the Frame.truth rewiring
    from curiousbot.robots.sim.detector import SimDetector, SimDetectorConfig
except ImportError:
    from curiousbot.perception import SimDetector, SimDetectorConfig  # type: ignore[no-redef]

USERNAME, PASSWORD = "bench", "bench-password"


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def start_emulator(scene: str, seed: int, port: int, ca_file: Path) -> subprocess.Popen[bytes]:
    command = [
        str(Path(sys.executable).parent / "curiousbot"),
        "spot-emulator",
        "--scene", scene, "--seed", str(seed), "--port", str(port), "--ca-file", str(ca_file),
        "--username", USERNAME, "--password", PASSWORD,
    ]  # fmt: skip
    process = subprocess.Popen(command, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 180
    while not ca_file.exists():
        if process.poll() is not None or time.monotonic() > deadline:
            raise SystemExit("the emulator did not start")
        time.sleep(0.1)
    return process


def ms_per_image(robot, camera: str, frames: int) -> float:
    robot.observe(camera)  # warm-up (renderer, JPEG tables)
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        robot.observe(camera)
        times.append((time.perf_counter() - t0) * 1000.0)
    return statistics.median(times)


def survey(robot, scene_name: str, seed: int) -> dict[str, float]:
    scene = load_scene(scene_name, seed=seed)
    room = scene.room
    rng = np.random.default_rng(seed)
    explorer = Explorer(
        robot=robot,
        detector=SimDetector(SimDetectorConfig(noise=True), rng),
        pose_estimator=make_pose_estimator("rgbd"),
        constructor=GraphConstructor(
            space_map=VoxelMap(VoxelMapConfig(workspace_max_m=(*room.size_m, room.wall_height_m)))
        ),
        planner=make_planner("rule"),
    )
    t0 = time.perf_counter()
    explorer.survey(SurveyConfig(headings=5))
    step = explorer.plan()
    wall_s = time.perf_counter() - t0
    comparison = compare_graphs(explorer.graph, ground_truth(scene))
    return {
        "wall_s": wall_s,
        "object_recovery": comparison.object_recovery,
        "ged": float(comparison.ged),
        "nodes": float(len(explorer.graph) - 1),
        "next": f"{step.skill} {step.node_id}",
    }


def direct(scene_name: str, seed: int, frames: int) -> tuple[dict[str, float], float]:
    """The same survey on the in-process sim robot, and its ms per observe() (render)."""
    from curiousbot.robots.sim import SimRobot, SimRobotConfig
    from curiousbot.sim.world import SimWorld

    with SimWorld.from_scene(load_scene(scene_name, seed=seed)) as world:
        robot = SimRobot(world, SimRobotConfig(), np.random.default_rng(seed))
        render_ms = ms_per_image(robot, "front", frames)
        return survey(robot, scene_name, seed), render_ms


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--scene", default="flip_boxes")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--frames", type=int, default=20)
    args = parser.parse_args()
    direct(args.scene, args.seed, 1)  # warm-up: imports, numba compilation
    local, render_ms = direct(args.scene, args.seed, args.frames)
    port, ca_file = _free_port(), Path(tempfile.mkdtemp()) / "ca.pem"
    process = start_emulator(args.scene, args.seed, port, ca_file)
    rows: list[tuple[str, str]] = [("SimRobot.observe('front') in process, ms", f"{render_ms:.1f}")]
    try:
        t0 = time.perf_counter()
        robot = connect_to_emulator(port, ca_file, USERNAME, PASSWORD)
        rows.append(
            (
                "connect (auth, time sync, lease, power on, stand)",
                f"{time.perf_counter() - t0:.2f} s",
            )
        )
        with robot:
            for camera in ("front", "hand"):
                rows.append(
                    (
                        f"observe('{camera}') JPEG 640x480, ms",
                        f"{ms_per_image(robot, camera, args.frames):.1f}",
                    )
                )
            t0 = time.perf_counter()
            check_robot(robot)
            rows.append(("check_robot", f"{time.perf_counter() - t0:.2f} s"))
            grpc_survey = survey(robot, args.scene, args.seed)
        raw = connect_to_emulator(
            port, ca_file, USERNAME, PASSWORD, config=SpotConfig(color_format="raw")
        )
        with raw:
            rows.append(
                (
                    "observe('front') raw RGB 640x480, ms",
                    f"{ms_per_image(raw, 'front', args.frames):.1f}",
                )
            )
    finally:
        process.terminate()
        process.wait(timeout=60)
    for name, result in (("survey over gRPC", grpc_survey), ("survey on SimRobot", local)):
        rows.append(
            (
                f"{name} ({args.scene}, 5 views)",
                f"{result['wall_s']:.1f} s, OR {result['object_recovery']:.3f}, "
                f"GED {result['ged']:.0f}, {result['nodes']:.0f} nodes, next {result['next']}",
            )
        )
    width = max(len(r[0]) for r in rows)
    print(f"| {'measure'.ljust(width)} | value |")
    print(f"|{'-' * (width + 2)}|-------|")
    for name, value in rows:
        print(f"| {name.ljust(width)} | {value} |")


if __name__ == "__main__":
    main()
