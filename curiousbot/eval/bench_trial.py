"""One benchmark trial: a scene, a seed and a planner, run, judged, attributed, as one row.

`run_trial` is what a worker process (or a Ray task) runs: `run_explore` in the trial's
own folder, then the failure attribution (`curiousbot.eval.attribution`) written beside it
(`attribution.json`) and into the trial's `report.html`, and the row of `results.csv`.
The run's checkpoint is removed at the end: a finished trial is never resumed.
An ordinary error inside the trial becomes a row with `crashed` set (category `other`)
and `error.txt` in its folder: a benchmark reports every trial, broken ones too.
"""

from __future__ import annotations

import io
import json
import logging
import shutil
import time
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from curiousbot.errors import OutputError
from curiousbot.outputs import write_text

if TYPE_CHECKING:
    from curiousbot.config import ExplorerConfig

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TrialSpec:
    """Which trial: trial k of a scene is seed k, the same for every planner.

    `scene` is what `load_scene` takes (a built-in name or a file path); `scene_name` and
    `task` are the scene's own. `examples` is the LLM prompt's example count (ablation),
    None for the other planners and for the configured default.
    """

    scene: str
    scene_name: str
    task: str
    seed: int
    planner: str
    examples: int | None = None

    @property
    def planner_label(self) -> str:
        """The planner as tables name it: `rule`, `llm-5ex` (5 worked examples)."""
        return self.planner if self.examples is None else f"{self.planner}-{self.examples}ex"

    @property
    def trial_id(self) -> str:
        return f"{self.scene_name}.{self.planner_label}.seed{self.seed}"

    @property
    def run_dir(self) -> str:
        """The trial's folder, relative to the benchmark's `--out`."""
        return f"trials/{self.scene_name}/{self.planner_label}/seed_{self.seed}"

    def to_dict(self) -> dict[str, Any]:
        return {
            "scene": self.scene,
            "scene_name": self.scene_name,
            "task": self.task,
            "seed": self.seed,
            "planner": self.planner,
            "examples": self.examples,
        }


@dataclass(frozen=True)
class TrialSettings:
    """What every trial of one benchmark shares (picklable: it travels to workers)."""

    config: ExplorerConfig
    max_steps: int | None = None
    camera: tuple[int, int] = (640, 480)


def skills_text(skills: list[dict[str, Any]]) -> str:
    """The skills of a run with their outcomes, one word each: `open:ok flip:unreachable`."""
    return " ".join(
        f"{s['skill']}:{'ok' if s.get('success') else s.get('reason') or 'failed'}" for s in skills
    )


def trial_row(
    spec: TrialSpec, metrics: dict[str, Any], attribution: dict[str, Any], wall_s: float
) -> dict[str, Any]:
    """The trial's row of `results.csv` / `results.json`."""
    skills = [
        {k: s.get(k) for k in ("skill", "node_id", "success", "reason")}
        for s in metrics.get("skills", [])
    ]
    return {
        "trial_id": spec.trial_id,
        **spec.to_dict(),
        "planner_label": spec.planner_label,
        "success": bool(metrics.get("success")),
        "object_recovery": metrics.get("object_recovery"),
        "ged": metrics.get("ged"),
        "steps": metrics.get("steps"),
        "skills": skills,
        "skills_text": skills_text(skills),
        "failure_category": attribution.get("category"),
        "failure_reason": attribution.get("reason", ""),
        "failure": metrics.get("failure", ""),
        "furniture_contacts": metrics.get("furniture_contacts"),
        "coverage": metrics.get("coverage"),
        "wall_s": round(wall_s, 2),
        "report": f"{spec.run_dir}/report.html",
        "crashed": metrics.get("crashed", ""),
    }


def trial_config(spec: TrialSpec, settings: TrialSettings) -> ExplorerConfig:
    """The benchmark's configuration with this trial's planner (and example count)."""
    from curiousbot.components import BUILTIN
    from curiousbot.config import with_overrides
    from curiousbot.robots.sim import SIM_COMPONENTS

    overrides: dict[str, Any] = {
        "planning.planner": spec.planner,
        "loop.max_steps": settings.max_steps,
    }
    if spec.examples is not None:
        overrides["planning.llm.examples"] = spec.examples
    return with_overrides(settings.config, overrides, BUILTIN | SIM_COMPONENTS)


@contextmanager
def trial_log(run_dir: Path, level: int = logging.WARNING) -> Iterator[None]:
    """Collect the log records of the block and write them to `run_dir/log.txt`."""
    buffer = io.StringIO()
    handler = logging.StreamHandler(buffer)
    handler.setLevel(level)
    handler.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s"))
    root = logging.getLogger()
    root.addHandler(handler)
    try:
        yield
    finally:
        root.removeHandler(handler)
        write_text(run_dir / "log.txt", buffer.getvalue())


def run_trial(spec: TrialSpec, settings: TrialSettings, out_root: str) -> dict[str, Any]:
    """Run one trial into `out_root/spec.run_dir` (replacing what a killed run left there)
    and return its row."""
    from curiousbot.viz.report import write_run_report

    run_dir = Path(out_root) / spec.run_dir
    shutil.rmtree(run_dir, ignore_errors=True)
    run_dir.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    width, height = settings.camera
    with trial_log(run_dir):
        metrics, attribution = _explore(spec, settings, run_dir, width, height)
    # A finished trial is never resumed (a cut-off one starts over): its checkpoint, tens
    # of MB, would only fill the disk.
    shutil.rmtree(run_dir / "checkpoint", ignore_errors=True)
    try:
        write_run_report(run_dir)
    except Exception as exc:  # a report is no reason to lose the trial's row
        log.warning("trial %s: no report (%s)", spec.trial_id, exc)
    return trial_row(spec, metrics, attribution, time.perf_counter() - started)


def _explore(
    spec: TrialSpec, settings: TrialSettings, run_dir: Path, width: int, height: int
) -> tuple[dict[str, Any], dict[str, Any]]:
    from curiousbot.eval.attribution import TrialRecord, attribute
    from curiousbot.eval.explore import run_explore
    from curiousbot.robots.sim import SimRobotConfig

    try:
        metrics = run_explore(
            spec.scene,
            run_dir,
            seed=spec.seed,
            config=trial_config(spec, settings),
            robot_config=SimRobotConfig(width=width, height=height, hand_camera=False),
            report=False,
        )
    except OutputError:
        # The machine, not the trial (a full disk): no row, so that the benchmark stops
        # with the error and a run again, once it is fixed, runs this trial again.
        raise
    except Exception as exc:  # every trial gets a row, broken ones too
        log.warning("trial %s crashed: %s", spec.trial_id, exc)
        write_text(run_dir / "error.txt", traceback.format_exc())
        crash = f"{type(exc).__name__}: {exc}"
        metrics = {"success": False, "failure": f"crashed: {crash}", "crashed": crash}
        attribution: dict[str, Any] = {"category": "other", "reason": f"crashed: {crash}"}
    else:
        try:
            attribution = attribute(TrialRecord.from_run_dir(run_dir)).to_dict()
        except Exception as exc:  # the run's scores stand; only its cause is unknown
            log.warning("trial %s: no attribution: %s", spec.trial_id, exc)
            write_text(run_dir / "error.txt", traceback.format_exc())
            category = None if metrics.get("success") else "other"
            attribution = {"category": category, "reason": f"not attributed: {exc}"}
    write_text(run_dir / "attribution.json", json.dumps(attribution, indent=1) + "\n")
    return metrics, attribution
