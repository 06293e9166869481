"""The paper's evaluation in one call: scenes x trials x planners, resumable, in one folder.

`run_bench(options, out_dir)` runs every scene x trial x planner (trial k of a scene is
seed k, so every planner meets the same initial conditions) through a `TrialRunner`
(worker processes, or Ray tasks), and writes in `out_dir`:

- `bench.json`: the options that define the benchmark (scenes with a hash of each scene
  file, trials, planners, example counts, step budget, camera, configuration, LLM
  endpoint). Running again with the same `out_dir` and other options is refused: the
  results would mix two experiments.
- `results/<trial id>.json`: one file per finished trial, written atomically when the
  trial ends. A benchmark that was killed, run again with the same `out_dir`, runs only the
  trials without one (a trial cut off half way starts over in a clean folder).
- `trials/<scene>/<planner>/seed_<k>/`: each trial's run files and its `report.html`.
- once every trial is done: `results.csv`, `results.json`, `table.md` (Table I with the
  paper's figures beside ours; Table II with `examples`), `failures.png` (the failure
  breakdown) and `report.html` (`curiousbot.eval.bench_table`, `curiousbot.viz`).

See docs/benchmark.md for the options, the files and the failure attribution rule.
"""

from __future__ import annotations

import hashlib
import json
import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from curiousbot.config import ExplorerConfig, config_fingerprint
from curiousbot.errors import CuriousbotError, MissingDependencyError, OutputError
from curiousbot.eval.bench_runner import BenchError, InlineRunner, LocalRunner, TrialRunner
from curiousbot.eval.bench_trial import TrialSettings, TrialSpec
from curiousbot.outputs import check_output_dir, write_text
from curiousbot.planning.factory import PLANNER_NAMES, planner_name

log = logging.getLogger(__name__)

TASK_FAMILIES: tuple[str, ...] = (
    "flip_boxes",
    "open_drawers",
    "check_underneath",
    "push_boxes",
    "lift_cloth",
)
"""The default scenes: the paper's five task families (Table I)."""

DEFAULT_PLANNERS: tuple[str, ...] = ("rule", "heuristic", "memoryless")
MANIFEST = "bench.json"
RESULTS_DIR = "results"
FORMAT_NAME = "curiousbot.bench"
FORMAT_VERSION = 1
BENCH_FILES = (
    MANIFEST,
    "results.csv",
    "results.json",
    "table.md",
    "failures.png",
    "report.html",
)
CHAT_PLANNERS = ("llm", "vlm")


class BenchOptions(BaseModel):
    """What a benchmark runs (the CLI's options; defaults: the paper's Table I)."""

    model_config = ConfigDict(extra="forbid")

    scenes: list[str] = Field(default_factory=lambda: list(TASK_FAMILIES), min_length=1)
    trials: int = Field(10, ge=1, le=1000, description="Trials per scene: seeds 0 .. n-1.")
    planners: list[str] = Field(default_factory=lambda: list(DEFAULT_PLANNERS), min_length=1)
    examples: list[int] | None = Field(
        None, description="LLM prompt examples per run of the llm planner (Table II)."
    )
    max_steps: int | None = Field(None, ge=0, le=10_000, description="Default: the config's.")
    camera: tuple[int, int] = Field((640, 480), description="Robot camera width, height.")

    @field_validator("planners")
    @classmethod
    def _known_planners(cls, value: list[str]) -> list[str]:
        try:
            chosen: list[str] = [planner_name(name) for name in value]
        except CuriousbotError as exc:
            raise ValueError(str(exc)) from None
        if len(set(chosen)) != len(chosen):
            raise ValueError(f"a planner is named twice in {value}")
        return chosen

    @field_validator("camera")
    @classmethod
    def _camera(cls, value: tuple[int, int]) -> tuple[int, int]:
        width, height = value
        if not (16 <= width <= 1920 and 16 <= height <= 1080):
            raise ValueError(f"camera {width}x{height}: width 16-1920, height 16-1080")
        return value


@dataclass(frozen=True)
class SceneRef:
    """A scene of the benchmark: what `load_scene` takes, its name, task and file hash."""

    ref: str
    name: str
    task: str
    sha256: str


@dataclass
class BenchSummary:
    """What a `run_bench` call did: every row (old and new), the time of this call."""

    rows: list[dict[str, Any]]
    ran: int
    skipped: int
    minutes: float
    out_dir: Path

    @property
    def trials_per_minute(self) -> float:
        return self.ran / self.minutes if self.minutes > 0 else 0.0

    def speed_line(self) -> str:
        """The benchmark's last line: `trials=… minutes=… trials_per_minute=…`."""
        return (
            f"trials={self.ran} minutes={self.minutes:.2f} "
            f"trials_per_minute={self.trials_per_minute:.2f}"
        )


ProgressFn = Callable[[int, int, int, dict[str, Any] | None], None]
"""progress(done, total, successes, row): called at the start (row None) and after every
finished trial."""


def _names(values: Sequence[str] | None) -> list[str] | None:
    """Repeated and comma-separated option values as one list (None when not given)."""
    if not values:
        return None
    return [name.strip() for value in values for name in value.split(",") if name.strip()]


def bench_options(
    *,
    scenes: Sequence[str] | None = None,
    trials: int = 10,
    planners: Sequence[str] | None = None,
    examples: Sequence[str] | None = None,
    max_steps: int | None = None,
    camera: str = "640x480",
) -> BenchOptions:
    """`BenchOptions` from command-line values (lists comma-separated or repeated, the
    camera as WIDTHxHEIGHT); errors name the option."""
    fields: dict[str, Any] = {"trials": trials, "max_steps": max_steps}
    width, sep, height = camera.lower().partition("x")
    try:
        if not sep:
            raise ValueError
        fields["camera"] = (int(width), int(height))
    except ValueError:
        raise BenchError(f"--camera {camera!r}: give WIDTHxHEIGHT, e.g. 640x480") from None
    for name, value in (("scenes", _names(scenes)), ("planners", _names(planners))):
        if value is not None:
            fields[name] = value
    counts = _names(examples)
    if counts is not None:
        try:
            fields["examples"] = [int(count) for count in counts]
        except ValueError:
            raise BenchError(
                f"--examples {','.join(counts)}: give whole numbers, e.g. 7,5,3,1"
            ) from None
    try:
        return BenchOptions.model_validate(fields)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = "--" + str(first["loc"][0]).replace("_", "-") if first["loc"] else "options"
        raise BenchError(f"{where}: {first['msg'].removeprefix('Value error, ')}") from None


def make_runner(workers: int = 2, ray_address: str | None = None) -> TrialRunner:
    """Worker processes (0: this process), or Ray tasks when `ray_address` is given (auto,
    local, an address; then `workers` is the CPU count of a local Ray)."""
    if ray_address is None:
        return InlineRunner() if workers == 0 else LocalRunner(workers)
    from curiousbot.eval.ray_runner import RayRunner

    return RayRunner(ray_address, num_cpus=workers or None)


# -- scenes ------------------------------------------------------------------------------


def resolve_scenes(scenes: Sequence[str]) -> list[SceneRef]:
    """Built-in names, scene files and folders of them (every *.yaml inside, sorted) as
    `SceneRef`s; each scene is loaded once, so a bad one fails before any trial runs."""
    from curiousbot.sim.scene import load_scene, scene_path

    refs: list[str] = []
    for item in scenes:
        path = Path(item)
        if path.is_dir():
            found = sorted([*path.glob("*.yaml"), *path.glob("*.yml")])
            if not found:
                raise BenchError(f"--scenes {item}: the folder holds no scene file (*.yaml)")
            refs.extend(str(p) for p in found)
        else:
            refs.append(item)
    resolved: list[SceneRef] = []
    seen: dict[str, str] = {}
    for given in refs:
        path = scene_path(given)
        # A file by its absolute path (workers may start elsewhere), a built-in by its name.
        ref = str(path.resolve()) if path.is_file() and given != path.stem else given
        scene = load_scene(ref, seed=0)
        digest = hashlib.sha256(path.read_bytes()).hexdigest()[:16]
        if scene.name in seen:
            raise BenchError(
                f"--scenes: {ref!r} and {seen[scene.name]!r} are both scene {scene.name!r}; "
                "each scene may appear once"
            )
        seen[scene.name] = ref
        resolved.append(SceneRef(ref, scene.name, scene.task, digest))
    return resolved


def trial_specs(options: BenchOptions, scenes: Sequence[SceneRef]) -> list[TrialSpec]:
    """Every trial, seed-major (the first seeds of every scene and planner come first, so
    a partial run already compares the planners on the same initial conditions)."""
    planners: list[tuple[str, int | None]] = []
    for planner in options.planners:
        if planner == "llm" and options.examples:
            planners.extend((planner, k) for k in options.examples)
        else:
            planners.append((planner, None))
    return [
        TrialSpec(scene.ref, scene.name, scene.task, seed, planner, examples)
        for seed in range(options.trials)
        for scene in scenes
        for planner, examples in planners
    ]


# -- the folder ----------------------------------------------------------------------------


def _endpoint_identity(config: ExplorerConfig, planners: Sequence[str]) -> dict[str, Any]:
    """The LLM / VLM endpoint a benchmark talks to (base URL without secrets, model), and
    a stop with a message naming the settings when none is configured."""
    from curiousbot.planning.client import ChatEndpoint, safe_url

    identity: dict[str, Any] = {}
    for name in CHAT_PLANNERS:
        if name not in planners:
            continue
        settings = getattr(config.planning, name).endpoint
        try:
            endpoint = ChatEndpoint(settings)
        except MissingDependencyError as exc:
            # No endpoint at all: name the settings once (the client's own hint names the
            # explore command's options, not the benchmark's).
            why = "no LLM endpoint configured" if exc.what == "an LLM endpoint" else str(exc)
            raise BenchError(
                f"--planners {name}: {why}; set planning.{name}.endpoint.base_url in "
                "--config, or CURIOUSBOT_LLM_BASE_URL (a local OpenAI-compatible server) or "
                "CURIOUSBOT_LLM_API_KEY / OPENAI_API_KEY (OpenAI) in the environment"
            ) from None
        except CuriousbotError as exc:
            raise BenchError(f"--planners {name}: the LLM endpoint: {exc}") from None
        identity[name] = {"base_url": safe_url(endpoint.base_url), "model": endpoint.model}
    return identity


def bench_identity(
    options: BenchOptions, scenes: Sequence[SceneRef], config: ExplorerConfig
) -> dict[str, Any]:
    """What makes two benchmark runs the same experiment (stored in `bench.json`)."""
    return {
        "scenes": [{"scene": s.ref, "name": s.name, "sha256": s.sha256} for s in scenes],
        "trials": options.trials,
        "planners": list(options.planners),
        "examples": options.examples,
        "max_steps": options.max_steps,
        "camera": list(options.camera),
        "config": config_fingerprint(config),
        "endpoint": _endpoint_identity(config, options.planners),
    }


def check_manifest(out_dir: Path, identity: dict[str, Any]) -> None:
    """Write `bench.json`, or check that the one there holds the same options."""
    path = out_dir / MANIFEST
    if not path.exists():
        # A benchmark writes its manifest before anything else: a folder holding files
        # but none is something else (an explore run, a project), whose report.html and
        # tables the benchmark would overwrite.
        present = sorted(p.name for p in out_dir.iterdir() if not p.name.startswith("."))
        if present:
            shown = ", ".join(present[:5]) + (", ..." if len(present) > 5 else "")
            raise OutputError(
                f"--out {out_dir}: holds {shown} but no {MANIFEST}, so it is not a "
                "benchmark's folder; give a new or empty folder"
            )
        manifest = {"format": FORMAT_NAME, "version": FORMAT_VERSION, "options": identity}
        write_text(path, json.dumps(manifest, indent=2) + "\n")
        return
    try:
        stored = json.loads(path.read_text(encoding="utf-8"))
        before = stored["options"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise OutputError(
            f"--out {out_dir}: {path} is not a benchmark manifest ({exc}); "
            "give another --out or remove the folder"
        ) from None
    changed = [
        key for key in sorted(set(before) | set(identity)) if before.get(key) != identity.get(key)
    ]
    if changed:
        what = "; ".join(_difference(key, before.get(key), identity.get(key)) for key in changed)
        raise BenchError(
            f"--out {out_dir} holds a benchmark run with other options ({what}); run it "
            "again with the same options to finish it, or give another --out"
        )


def _difference(key: str, before: Any, now: Any) -> str:
    """One option's difference, readable: scenes by name (and which scene file changed),
    the rest as their values."""
    if key == "scenes" and isinstance(before, list) and isinstance(now, list):
        try:
            names_before = [str(s["name"]) for s in before]
            names_now = [str(s["name"]) for s in now]
            if names_before == names_now:
                edited = [
                    f"{n['name']} ({n['scene']})"
                    for b, n in zip(before, now, strict=True)
                    if b != n
                ]
                return f"scenes: the scene file of {', '.join(edited)} changed since"
            return (
                f"scenes: {_shown(','.join(names_before))} there, {_shown(','.join(names_now))} now"
            )
        except (KeyError, TypeError):
            pass
    return f"{key}: {_shown(before)} there, {_shown(now)} now"


def _shown(value: Any) -> str:
    text = json.dumps(value, sort_keys=True)
    return text if len(text) <= 120 else text[:117] + "..."


def result_path(out_dir: Path, spec: TrialSpec) -> Path:
    return out_dir / RESULTS_DIR / f"{spec.trial_id}.json"


def read_result(out_dir: Path, spec: TrialSpec) -> dict[str, Any] | None:
    """A finished trial's row, or None when it has not finished (or its file is broken)."""
    path = result_path(out_dir, spec)
    try:
        row = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as exc:
        log.warning("%s: unreadable (%s); the trial runs again", path, exc)
        return None
    return row if isinstance(row, dict) and row.get("trial_id") == spec.trial_id else None


# -- the run -----------------------------------------------------------------------------


def run_bench(
    options: BenchOptions,
    out_dir: Path,
    *,
    config: ExplorerConfig | None = None,
    runner: TrialRunner | None = None,
    progress: ProgressFn | None = None,
) -> BenchSummary:
    """Run what is missing of the benchmark in `out_dir`; write its tables and report."""
    from curiousbot.eval.bench_table import write_bench_outputs

    started = time.perf_counter()
    config = config or ExplorerConfig()
    if options.examples and "llm" not in options.planners:
        raise BenchError(
            f"--examples {options.examples}: the example count is the llm planner's; "
            "add llm to --planners"
        )
    if options.examples and any(not 0 <= k <= 7 for k in options.examples):
        raise BenchError(f"--examples {options.examples}: each count must be 0 to 7")
    unknown = [p for p in options.planners if p not in PLANNER_NAMES]
    if unknown:  # the validator maps names; this guards options built without it
        raise BenchError(f"--planners: unknown {unknown}; valid: {', '.join(PLANNER_NAMES)}")
    scenes = resolve_scenes(options.scenes)
    identity = bench_identity(options, scenes, config)
    check_output_dir(out_dir, BENCH_FILES, option="--out")
    check_manifest(out_dir, identity)
    (out_dir / RESULTS_DIR).mkdir(exist_ok=True)
    specs = trial_specs(options, scenes)
    rows: dict[str, dict[str, Any]] = {}
    for spec in specs:
        row = read_result(out_dir, spec)
        if row is not None:
            rows[spec.trial_id] = row
    pending = [spec for spec in specs if spec.trial_id not in rows]
    skipped = len(rows)
    log.info("%d trial(s) to run, %d finished before", len(pending), skipped)

    def successes() -> int:
        return sum(1 for row in rows.values() if row.get("success"))

    if progress is not None:
        progress(len(rows), len(specs), successes(), None)

    def on_done(spec: TrialSpec, row: dict[str, Any]) -> None:
        write_text(result_path(out_dir, spec), json.dumps(row, indent=1) + "\n")
        rows[spec.trial_id] = row
        if progress is not None:
            progress(len(rows), len(specs), successes(), row)

    settings = TrialSettings(config=config, max_steps=options.max_steps, camera=options.camera)
    try:
        (runner or LocalRunner()).run(pending, settings, out_dir, on_done)
    except KeyboardInterrupt:
        raise BenchError(
            f"interrupted with {len(rows)} of {len(specs)} trials finished; run the same "
            "command again to finish the rest"
        ) from None
    ordered = [rows[spec.trial_id] for spec in specs]
    minutes = (time.perf_counter() - started) / 60.0
    summary = BenchSummary(ordered, len(pending), skipped, minutes, out_dir)
    write_bench_outputs(out_dir, ordered, identity, summary)
    return summary
