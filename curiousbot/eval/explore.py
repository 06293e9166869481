"""An exploration run in the simulator, judged from the physics and scored against ground truth.

`run_explore` builds the scene's world, the sim robot and the configured pipeline
(`sim_session`), runs the closed loop through `curiousbot.run.ExplorationRun` (which knows
only the `Robot` protocol), then judges it: success from the physics (every host revealed
at some frame, or for a goal the object at rest on the blanket: `curiousbot.eval.judge`),
Object Recovery and GED against the scene's ground-truth graph, the robot's furniture
contacts. It writes everything `ExplorationRun` writes plus `gt.json`, `metrics.json` with
the scores, and `report.html`; with `record`, a rerun recording (`recording.rrd`,
`curiousbot.viz.recording`).
"""

from __future__ import annotations

import json
import logging
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from curiousbot.checkpoint import CheckpointError
from curiousbot.components import BUILTIN
from curiousbot.config import (
    ExplorerConfig,
    config_fingerprint,
    config_to_dict,
    with_overrides,
)
from curiousbot.eval.judge import SkillWindow, TimedSkill, judge
from curiousbot.eval.session import sim_session
from curiousbot.exploration import LoopState, Phase
from curiousbot.graph.io import save_graph
from curiousbot.graph.metrics import compare_graphs
from curiousbot.outputs import check_output_dir, write_text
from curiousbot.run import RUN_FILES, ExplorationRun
from curiousbot.skills.library import skill_library

if TYPE_CHECKING:
    from curiousbot.robots.sim import SimRobotConfig

log = logging.getLogger(__name__)

EXPLORE_FILES = (*RUN_FILES, "gt.json", "report.html", "run.json")


def read_run_args(out_dir: Path) -> dict[str, Any]:
    """The arguments a run in `out_dir` was started with (`run.json`), for `--resume`."""
    path = Path(out_dir) / "run.json"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CheckpointError(f"{path}: no run to resume in {out_dir}") from None
    except (OSError, ValueError) as exc:
        raise CheckpointError(f"{path}: cannot read ({exc})") from None
    if not isinstance(data, dict) or "scene" not in data:
        raise CheckpointError(f"{path}: not a run file (no 'scene')")
    return data


def run_explore(
    scene_name: str | Path,
    out_dir: Path,
    *,
    seed: int = 0,
    planner: str | None = None,
    goal: str | None = None,
    max_steps: int | None = None,
    config: ExplorerConfig | None = None,
    resume: bool = False,
    on_phase: Callable[[Phase, str, LoopState], None] | None = None,
    report: bool = True,
    robot_config: SimRobotConfig | None = None,
    record: bool = False,
) -> dict[str, Any]:
    """Explore a simulated scene; write the run files in `out_dir`; return the metrics.

    Without `resume`, a previous run in `out_dir` is replaced; with it, the run continues
    from the folder's checkpoint (the same scene, seed, planner, goal and configuration).
    `robot_config` sets the sim robot (default: front camera only, 640 x 480). `record`
    writes `recording.rrd` (rerun) of the frames this call runs.
    """
    from curiousbot.robots.sim import SIM_COMPONENTS
    from curiousbot.sim.ground_truth import ground_truth
    from curiousbot.sim.scene import load_scene

    config = with_overrides(
        config or ExplorerConfig(),
        {"planning.planner": planner, "loop.max_steps": max_steps},
        BUILTIN | SIM_COMPONENTS,
    )
    scene = load_scene(scene_name, seed=seed)
    check_output_dir(
        out_dir, (*EXPLORE_FILES, "recording.rrd") if record else EXPLORE_FILES, option="--out"
    )
    if not resume:
        for stale in ("checkpoint", "images"):
            shutil.rmtree(out_dir / stale, ignore_errors=True)
        arguments = {
            "scene": str(scene_name),
            "seed": seed,
            "planner": config.planning.planner,
            "goal": goal,
            "max_steps": config.loop.max_steps,
            "config": config_to_dict(config),
        }
        write_text(out_dir / "run.json", json.dumps(arguments, indent=2) + "\n")
    identity = {
        "scene": scene.name,
        "seed": seed,
        "planner": config.planning.planner,
        "config": config_fingerprint(config),
    }
    from curiousbot.viz.recording import recording

    with (
        sim_session(scene, config, seed=seed, robot_config=robot_config) as session,
        recording(out_dir if record else None, session.explorer) as recorder,
    ):
        robot, world = session.robot, session.world
        windows: list[SkillWindow] = []
        skills = {
            skill: TimedSkill(program, lambda: world.time_s, windows, on_end=robot.reveals.update)
            for skill, program in skill_library(config.skills).items()
        }
        run = ExplorationRun(
            session.explorer,
            skills,
            out_dir,
            loop_config=config.loop,
            navigation=config.navigation,
            goal=goal,
            identity=identity,
            rng=np.random.default_rng([seed, 1]),
            clock=lambda: world.time_s,
            on_phase=on_phase,
            extra_state={"windows": windows},
            on_frame=None if recorder is None else recorder.on_frame,
        )
        if resume:
            restored = run.resume()
            windows[:] = restored.get("windows", [])
        outcome = run.run()
        verdict = judge(robot, goal, windows)
        gt = ground_truth(scene)
        comparison = compare_graphs(session.explorer.graph, gt)
        save_graph(gt, out_dir / "gt.json")
        metrics = run.finish(
            outcome,
            {
                "scene": scene.name,
                "task": scene.task,
                "seed": seed,
                "success": verdict.success,
                "failure": verdict.reason,
                "object_recovery": round(comparison.object_recovery, 4),
                "ged": comparison.ged,
                "ged_exact": comparison.exact,
                "gt_nodes": len(gt) - 1,
                "furniture_contacts": verdict.contacts.furniture_contacts,
                "judgement": verdict.to_dict(),
            },
        )
    if report:
        from curiousbot.viz.report import write_run_report

        write_run_report(out_dir)
    return metrics
