"""`curiousbot bench` for real, kept tiny: one small scene, two seeds, one skill step.

A module fixture runs the benchmark in a subprocess, kills it with SIGKILL once the first
trial has finished, checks that no worker outlives it, and runs it again to the end. The
tests read what that left: nothing finished was run twice, the outputs are complete, the
reports load in a browser, changed options are refused; Ray runs the same trials to the
same result files; the LLM ablation talks to a scripted OpenAI-compatible server;
`explore --record` writes a recording.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
from exploration.llm_responder import GraphReadingServer
from typer.testing import CliRunner
from viz.browser import has_content, open_page

from curiousbot.cli import app
from curiousbot.components import BUILTIN
from curiousbot.config import load_config
from curiousbot.eval.bench import bench_options, run_bench
from curiousbot.robots.sim import SIM_COMPONENTS

pytestmark = pytest.mark.sim

SCENE = str(Path(__file__).resolve().parents[1] / "robots" / "scenes" / "box.yaml")
TINY_CONFIG = """\
loop: {max_viewpoints: 1, viewpoints_per_round: 1, viewpoint_headings: 1, look_headings: 1}
survey: {headings: 2}
"""
TINY = ["--scenes", SCENE, "--max-steps", "1", "--camera", "320x240"]
HALF_WRITTEN = "half_written.txt"
DETERMINISTIC = ("success", "steps", "skills_text", "object_recovery", "ged", "failure_category")


def bench_args(out: Path, config: Path, *extra: str) -> list[str]:
    return ["bench", *TINY, "--config", str(config), "--out", str(out), *extra]


def command(args: list[str]) -> list[str]:
    return [sys.executable, "-c", "from curiousbot.cli import app; app()", *args]


def session_processes(session: int) -> list[int]:
    """Live processes of a session (the killed benchmark's, its workers)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[3]) == session and fields[0] != "Z":  # session id, not a zombie
            found.append(int(stat.parent.name))
    return found


@dataclass
class KilledBench:
    out: Path
    config: Path
    finished_at_kill: dict[str, bytes]  # result file name -> content
    metrics_mtime_ns: dict[str, int]  # trial folder -> its metrics.json mtime then
    survivors: list[int]
    rerun: subprocess.CompletedProcess[str]
    cut_off: list[str]  # the folders of the trials the kill cut off, relative to `out`


@pytest.fixture(scope="module")
def tiny_config(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Loop budgets for a trial of a few seconds: one frontier stop, short looks."""
    config = tmp_path_factory.mktemp("config") / "tiny.yaml"
    config.write_text(TINY_CONFIG)
    return config


@pytest.fixture(scope="module")
def killed(tmp_path_factory: pytest.TempPathFactory, tiny_config: Path) -> KilledBench:
    config = tiny_config
    out = tmp_path_factory.mktemp("bench") / "out"
    args = bench_args(out, config, "--trials", "2", "--planners", "rule", "--workers", "1")
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    process = subprocess.Popen(
        command(args),
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    results = out / "results"
    deadline = time.monotonic() + 300
    try:
        while time.monotonic() < deadline and process.poll() is None:
            if results.is_dir() and list(results.glob("*.json")):
                break
            time.sleep(0.1)
        assert process.poll() is None, "the benchmark ended before it could be killed"
        process.send_signal(signal.SIGKILL)
        process.wait()
        finished = {p.name: p.read_bytes() for p in results.glob("*.json")}
        mtimes = {
            str(p.parent): p.stat().st_mtime_ns for p in (out / "trials").glob("*/*/*/metrics.json")
        }
        survivors = session_processes(process.pid)
        for _ in range(50):  # the kernel may take a moment to deliver the workers' SIGKILL
            if not survivors:
                break
            time.sleep(0.1)
            survivors = session_processes(process.pid)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
    # What a trial cut off half way leaves (the kill may come before its worker made its
    # folder): a file the run again must not keep.
    done = {json.loads(c)["report"].rsplit("/", 1)[0] for c in finished.values()}
    planner_dirs = list((out / "trials").glob("*/rule"))
    assert len(planner_dirs) == 1, planner_dirs
    relative = planner_dirs[0].relative_to(out).as_posix()
    cut = [f"{relative}/seed_{k}" for k in (0, 1) if f"{relative}/seed_{k}" not in done]
    for folder in cut:
        (out / folder).mkdir(parents=True, exist_ok=True)
        (out / folder / HALF_WRITTEN).write_text("left by the killed run\n")
    rerun = subprocess.run(command(args), env=env, capture_output=True, text=True, timeout=600)
    return KilledBench(out, config, finished, mtimes, survivors, rerun, cut)


def test_the_killed_bench_left_no_worker_running(killed: KilledBench) -> None:
    assert killed.survivors == []


def test_running_again_finishes_without_rerunning_a_finished_trial(killed: KilledBench) -> None:
    assert killed.rerun.returncode == 0, killed.rerun.stderr[-3000:]
    assert len(killed.finished_at_kill) == 1  # killed during the second trial
    assert killed.rerun.stdout.strip().splitlines()[-1].startswith("trials=1 minutes=")
    for name, content in killed.finished_at_kill.items():
        assert (killed.out / "results" / name).read_bytes() == content
    for folder, mtime in killed.metrics_mtime_ns.items():
        finished_trial = any(
            json.loads(c)["report"].startswith(Path(folder).relative_to(killed.out).as_posix())
            for c in killed.finished_at_kill.values()
        )
        if finished_trial:
            assert (Path(folder) / "metrics.json").stat().st_mtime_ns == mtime
    rows = json.loads((killed.out / "results.json").read_text())
    assert sorted(r["seed"] for r in rows) == [0, 1]
    assert len(killed.cut_off) == 1
    for folder in killed.cut_off:  # the cut-off trial ran again in a clean folder
        assert not (killed.out / folder / HALF_WRITTEN).exists()
        assert (killed.out / folder / "metrics.json").is_file()
    leftovers = [p for p in killed.out.rglob("*.tmp") if p.is_file()]
    assert leftovers == []  # no half-written file of either run remains
    assert all(r["failure_category"] in (None, "perception", "decision", "action") for r in rows)
    for name in ("results.csv", "table.md", "failures.png", "report.html", "bench.json"):
        assert (killed.out / name).is_file(), name
    for row in rows:
        trial = killed.out / Path(row["report"]).parent
        for name in ("report.html", "metrics.json", "attribution.json", "gt.json", "log.txt"):
            assert (trial / name).is_file(), f"{trial}/{name}"


def test_changed_options_against_the_folder_are_refused(killed: KilledBench) -> None:
    args = bench_args(killed.out, killed.config, "--trials", "3", "--planners", "rule")
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2
    message = " ".join(result.output.split())
    assert "other options" in message and "trials: 2 there, 3 now" in message


@pytest.mark.browser
def test_the_bench_and_trial_reports_load_in_a_browser(killed: KilledBench) -> None:
    page = open_page(killed.out / "report.html")
    assert page.console == []
    assert "Table I: success, Object Recovery, GED" in page.dom and "paper: Ours" in page.dom
    assert has_content(page.screenshot)
    row = json.loads((killed.out / "results.json").read_text())[0]
    trial = open_page(killed.out / row["report"])
    assert trial.console == []
    assert 'class="graph-tree"' in trial.dom and "Voxel map from above" in trial.dom
    assert has_content(trial.screenshot)


def test_ray_runs_the_same_trials_to_the_same_result_files(
    killed: KilledBench, tmp_path: Path
) -> None:
    ray = pytest.importorskip("ray")
    from curiousbot.eval.ray_runner import RayRunner

    options = bench_options(
        scenes=[SCENE], trials=2, planners=["rule"], max_steps=1, camera="320x240"
    )
    config = load_config(killed.config, BUILTIN | SIM_COMPONENTS)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        run_bench(options, tmp_path, config=config, runner=RayRunner())
    finally:
        ray.shutdown()
    ours = sorted(p.name for p in (tmp_path / "results").glob("*.json"))
    theirs = sorted(p.name for p in (killed.out / "results").glob("*.json"))
    assert ours == theirs and len(ours) == 2
    for name in ours:
        a = json.loads((tmp_path / "results" / name).read_text())
        b = json.loads((killed.out / "results" / name).read_text())
        assert a.keys() == b.keys()
        assert {k: a[k] for k in DETERMINISTIC} == {k: b[k] for k in DETERMINISTIC}
        trial = Path(a["report"]).parent
        files = {
            p.relative_to(tmp_path / trial) for p in (tmp_path / trial).rglob("*") if p.is_file()
        }
        expected = {
            p.relative_to(killed.out / trial)
            for p in (killed.out / trial).rglob("*")
            if p.is_file()
        }
        assert files == expected and not any("checkpoint" in f.parts for f in files)
    for name in ("results.csv", "table.md", "failures.png", "report.html"):
        assert (tmp_path / name).is_file()


def test_the_prompt_ablation_talks_to_an_openai_compatible_server(tmp_path: Path) -> None:
    server = GraphReadingServer()
    config = tmp_path / "llm.yaml"
    config.write_text(
        TINY_CONFIG
        + f"planning: {{llm: {{endpoint: {{base_url: '{server.base_url}', model: scripted}}}}}}\n"
    )
    try:
        args = bench_args(
            tmp_path / "out", config, "--trials", "1", "--planners", "llm", "--examples", "7,1"
        )
        result = CliRunner().invoke(app, [*args, "--workers", "0"])  # trials in this process
    finally:
        server.close()
    assert result.exit_code == 0, result.output
    sizes = {len(request["messages"]) for request in server.requests}
    assert sizes == {2 + 2 * 7, 2 + 2 * 1}  # system, the examples as turns, the query
    table = (tmp_path / "out" / "table.md").read_text()
    assert "Table II: worked examples in the LLM prompt" in table
    assert "| Metric | 7 examples | 1 examples | paper: 7 examples |" in table
    rows = json.loads((tmp_path / "out" / "results.json").read_text())
    assert sorted(r["planner_label"] for r in rows) == ["llm-1ex", "llm-7ex"]
    assert result.output.strip().splitlines()[-1].startswith("trials=2 minutes=")


def test_explore_record_writes_a_recording_that_reads_back(
    tiny_config: Path, tmp_path: Path
) -> None:
    chunk = pytest.importorskip("rerun.chunk")
    out = tmp_path / "run"
    args = ["explore", SCENE, "--max-steps", "1", "--config", str(tiny_config)]
    result = CliRunner().invoke(app, [*args, "--record", "--out", str(out)])
    assert result.exit_code == 0, result.output
    entities = set(chunk.RrdReader(str(out / "recording.rrd")).store().schema().entity_paths())
    assert {"/world/camera/rgb", "/world/camera/depth", "/world/robot", "/graph"} <= entities
    assert any(e.startswith("/world/objects/") for e in entities)
    assert (out / "report.html").is_file()
