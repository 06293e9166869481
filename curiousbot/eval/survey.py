"""A survey run in the simulator: look around, build the graph, plan, score it.

This is the main job until the skill library closes the exploration loop: the robot
turns in place in a built-in scene, every frame goes through SLAM, the detector and the
graph constructor, the planner chooses the first step, and the graph is compared with the
scene's ground truth. Evaluation may read simulator ground truth; the `Explorer` does not.
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from curiousbot.agent import Explorer, PerceptionStep, SurveyConfig
from curiousbot.graph.io import save_graph
from curiousbot.graph.metrics import compare_graphs
from curiousbot.graph.serialize import serialize
from curiousbot.mapping import VoxelMap, VoxelMapConfig
from curiousbot.outputs import atomic_open, check_output_dir, write_text
from curiousbot.perception import GraphConstructor, SimDetector, SimDetectorConfig
from curiousbot.planning import make_planner
from curiousbot.slam import SlamConfig, absolute_trajectory_error, make_pose_estimator

log = logging.getLogger(__name__)


def survey_files(headings: int) -> list[str]:
    """The files `run_survey` writes for `headings` views."""
    views = [f"view_{index}.png" for index in range(headings)]
    return ["graph.json", "graph.txt", "gt.json", "plan.json", "metrics.json", *views]


@dataclass(frozen=True)
class SurveyResult:
    metrics: dict[str, Any]
    out_dir: Path


def run_survey(
    scene_name: str,
    out_dir: Path,
    seed: int = 0,
    planner: str = "rule",
    estimator: str | SlamConfig = "rgbd",
    survey: SurveyConfig | None = None,
    detector_noise: bool = True,
    on_view: Callable[[int, PerceptionStep], None] | None = None,
) -> SurveyResult:
    """Survey `scene_name` and write graph.json, graph.txt, gt.json, plan.json,
    metrics.json and the views (view_<i>.png) in `out_dir`."""
    from curiousbot.sim.gl import configure_gl

    configure_gl()  # before anything imports mujoco
    from curiousbot.robots.sim.robot import SimRobot, SimRobotConfig
    from curiousbot.sim.ground_truth import ground_truth
    from curiousbot.sim.scene import load_scene
    from curiousbot.sim.world import SimWorld

    chosen_planner = make_planner(planner)  # bad names fail before the world is built
    pose_estimator = make_pose_estimator(estimator)
    scene = load_scene(scene_name, seed=seed)
    check_output_dir(out_dir, survey_files((survey or SurveyConfig()).headings))
    room = scene.room
    voxel_map = VoxelMap(VoxelMapConfig(workspace_max_m=(*room.size_m, room.wall_height_m)))
    rng = np.random.default_rng(seed)
    estimated: list[np.ndarray] = []
    truth: list[np.ndarray] = []

    def record(index: int, step: PerceptionStep) -> None:
        with atomic_open(out_dir / f"view_{index}.png", "wb") as handle:
            Image.fromarray(step.frame.rgb).save(handle, format="PNG")
        if step.frame.world_T_camera_true is not None:
            truth.append(step.frame.world_T_camera_true)
        if on_view is not None:
            on_view(index, step)

    started = time.perf_counter()
    with SimWorld.from_scene(scene) as world:
        robot = SimRobot(world, SimRobotConfig(hand_camera=False), rng)
        explorer = Explorer(
            robot=robot,
            detector=SimDetector(SimDetectorConfig(noise=detector_noise), rng),
            pose_estimator=_Recording(pose_estimator, estimated),
            constructor=GraphConstructor(space_map=voxel_map),
            planner=chosen_planner,
        )
        steps = explorer.survey(survey, on_view=record)
        step = explorer.plan()
    wall_s = time.perf_counter() - started

    graph, gt = explorer.graph, ground_truth(scene)
    comparison = compare_graphs(graph, gt)
    ate = absolute_trajectory_error(estimated, truth) if len(truth) == len(estimated) else None
    # Median over frames: the first frame also pays numba's one-off compilation.
    stages = {stage for s in steps for stage in s.stats.timings_ms}
    stage_ms = {
        stage: float(np.median([s.stats.timings_ms.get(stage, 0.0) for s in steps]))
        for stage in sorted(stages)
    }
    metrics = {
        "scene": scene_name,
        "seed": seed,
        "planner": planner,
        "pose_estimator": pose_estimator.name,
        "frames": len(steps),
        "nodes": len(graph) - 1,
        "gt_nodes": len(gt) - 1,
        "object_recovery": round(comparison.object_recovery, 4),
        "ged": comparison.ged,
        "ged_exact": comparison.exact,
        "obstructions": sorted(str(n.id) for n in graph.non_root_nodes() if n.obstruction),
        "next_step": step.to_dict(),
        "slam_ate_cm": None if ate is None else round(ate.rmse_m * 100, 2),
        "graph_update_ms": {k: round(v, 2) for k, v in stage_ms.items()},
        "wall_s": round(wall_s, 2),
    }
    save_graph(graph, out_dir / "graph.json")
    save_graph(gt, out_dir / "gt.json")
    write_text(out_dir / "graph.txt", serialize(graph))
    plan_file: dict[str, Any] = step.to_dict()
    plan_record = getattr(chosen_planner, "last_record", None)  # LLM turns: attempts, fallback
    if plan_record is not None:
        plan_file["record"] = plan_record.to_dict()
    write_text(out_dir / "plan.json", json.dumps(plan_file, indent=2) + "\n")
    write_text(out_dir / "metrics.json", json.dumps(metrics, indent=2) + "\n")
    return SurveyResult(metrics, out_dir)


class _Recording:
    """Wraps a pose estimator and keeps every pose it returns (for the ATE)."""

    def __init__(self, inner: Any, poses: list[np.ndarray]) -> None:
        self.inner, self.poses = inner, poses
        self.name = inner.name

    def estimate(self, frame: Any) -> np.ndarray:
        pose = self.inner.estimate(frame)
        self.poses.append(pose)
        return pose

    def reset(self) -> None:
        self.inner.reset()
        self.poses.clear()
