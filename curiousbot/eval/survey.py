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

from curiousbot.agent import PerceptionStep, SurveyConfig
from curiousbot.components import BUILTIN
from curiousbot.config import ExplorerConfig, with_overrides
from curiousbot.eval.session import sim_session
from curiousbot.graph.io import save_graph
from curiousbot.graph.metrics import compare_graphs
from curiousbot.graph.serialize import serialize
from curiousbot.outputs import atomic_open, check_output_dir, write_text
from curiousbot.slam import SlamConfig, SlamError, absolute_trajectory_error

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
    planner: str | None = None,
    estimator: str | SlamConfig | None = None,
    survey: SurveyConfig | None = None,
    detector_noise: bool | None = None,
    on_view: Callable[[int, PerceptionStep], None] | None = None,
    config: ExplorerConfig | None = None,
) -> SurveyResult:
    """Survey `scene_name` and write graph.json, graph.txt, gt.json, plan.json,
    metrics.json and the views (view_<i>.png) in `out_dir`.

    The pipeline is `config` (default: the defaults); `planner`, `estimator`, `survey` and
    `detector_noise` override its fields when given. Bad settings fail before the world is
    built.
    """
    from curiousbot.robots.sim import SIM_COMPONENTS
    from curiousbot.sim.ground_truth import ground_truth
    from curiousbot.sim.scene import load_scene

    slam = estimator if isinstance(estimator, SlamConfig) else None
    config = with_overrides(
        config or ExplorerConfig(),
        {
            "planning.planner": planner,
            "slam": slam,
            "slam.estimator": None if slam is not None else estimator,
            "survey": survey,
            "detector.settings.sim.noise": detector_noise,
        },
        BUILTIN | SIM_COMPONENTS,
    )
    scene = load_scene(scene_name, seed=seed)
    check_output_dir(out_dir, survey_files(config.survey.headings))
    truth: list[np.ndarray] = []
    views: list[np.ndarray] = []  # written with the other outputs, once all work is done

    def record(index: int, step: PerceptionStep) -> None:
        views.append(step.frame.rgb.copy())
        truth.append(_true_pose(step))
        if on_view is not None:
            on_view(index, step)

    started = time.perf_counter()
    with sim_session(scene, config, seed=seed) as session:
        out_dir.mkdir(parents=True, exist_ok=True)  # once the pipeline could be built
        explorer = session.explorer
        steps = explorer.survey(on_view=record)
        step = explorer.plan()
    wall_s = time.perf_counter() - started

    graph, gt = explorer.graph, ground_truth(scene)
    comparison = compare_graphs(graph, gt)
    estimated = [s.world_T_camera for s in steps if s.world_T_camera is not None]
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
        "planner": config.planning.planner,
        "pose_estimator": explorer.pose_estimator.name,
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
    for index, rgb in enumerate(views):
        with atomic_open(out_dir / f"view_{index}.png", "wb") as handle:
            Image.fromarray(rgb).save(handle, format="PNG")
    save_graph(graph, out_dir / "graph.json")
    save_graph(gt, out_dir / "gt.json")
    write_text(out_dir / "graph.txt", serialize(graph))
    plan_file: dict[str, Any] = step.to_dict()
    plan_record = explorer.planner.last_record  # LLM turns: attempts, fallback
    if plan_record is not None:
        plan_file["record"] = plan_record.to_dict()
    write_text(out_dir / "plan.json", json.dumps(plan_file, indent=2) + "\n")
    write_text(out_dir / "metrics.json", json.dumps(metrics, indent=2) + "\n")
    return SurveyResult(metrics, out_dir)


def _true_pose(step: PerceptionStep) -> np.ndarray:
    """The simulator's true camera pose of a step's frame (evaluation reads ground truth)."""
    from curiousbot.robots.sim import sim_truth

    pose = sim_truth(step.frame, "the SLAM error", SlamError).world_T_camera_true
    assert pose is not None  # the sim robot always fills it
    return pose
