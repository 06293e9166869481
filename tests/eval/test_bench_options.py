"""The benchmark's options, its trials, its folder and its tables, without simulating.

(The trials themselves run in tests/eval/test_bench_sim.py.)
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from curiousbot.cli import app
from curiousbot.config import ExplorerConfig
from curiousbot.eval.bench import (
    TASK_FAMILIES,
    BenchOptions,
    BenchSummary,
    bench_identity,
    bench_options,
    check_manifest,
    read_result,
    resolve_scenes,
    result_path,
    trial_specs,
)
from curiousbot.eval.bench_runner import BenchError
from curiousbot.eval.bench_table import (
    CSV_COLUMNS,
    failure_counts,
    results_csv,
    table_i,
    table_ii,
)

SCENE_FILE = Path(__file__).resolve().parents[1] / "robots" / "scenes" / "box.yaml"
CONFIG = ExplorerConfig()
LLM_ENV = ("CURIOUSBOT_LLM_BASE_URL", "OPENAI_BASE_URL", "CURIOUSBOT_LLM_API_KEY", "OPENAI_API_KEY")


def test_defaults_are_the_papers_table_i() -> None:
    options = BenchOptions()
    assert options.scenes == list(TASK_FAMILIES) and len(TASK_FAMILIES) == 5
    assert options.trials == 10 and options.planners == ["rule", "heuristic", "memoryless"]


def test_command_line_values_become_options() -> None:
    options = bench_options(
        scenes=["flip_boxes,open_drawers", "lift_cloth"],
        trials=3,
        planners=["rule, llm"],
        examples=["7,5", "1"],
        camera="320x240",
    )
    assert options.scenes == ["flip_boxes", "open_drawers", "lift_cloth"]
    assert options.planners == ["rule", "llm"] and options.examples == [7, 5, 1]
    assert options.camera == (320, 240)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"planners": ["rule,dreamer"]}, "--planners: unknown planner 'dreamer'; valid: rule"),
        ({"planners": ["rule,rule"]}, "named twice"),
        ({"camera": "big"}, "--camera 'big': give WIDTHxHEIGHT"),
        ({"camera": "4000x10"}, "width 16-1920"),
        ({"examples": ["seven"]}, "--examples seven: give whole numbers"),
    ],
)
def test_bad_options_name_the_option(fields: dict, message: str) -> None:
    with pytest.raises(BenchError, match=message.replace("(", r"\(").replace(")", r"\)")):
        bench_options(**fields)


def test_scenes_come_from_names_files_and_folders(tmp_path: Path) -> None:
    folder = tmp_path / "scenes"
    folder.mkdir()
    (folder / "b.yaml").write_text(SCENE_FILE.read_text().replace("robot_test_box", "b_box"))
    (folder / "a.yaml").write_text(SCENE_FILE.read_text().replace("robot_test_box", "a_box"))
    scenes = resolve_scenes(["flip_boxes", str(SCENE_FILE), str(folder)])
    assert [s.name for s in scenes] == ["flip_boxes", "robot_test_box", "a_box", "b_box"]
    assert scenes[0].task == "flip_boxes" and len(scenes[1].sha256) == 16
    with pytest.raises(BenchError, match="both scene 'robot_test_box'"):
        resolve_scenes([str(SCENE_FILE), str(SCENE_FILE)])
    (folder / "a.yaml").unlink()
    (folder / "b.yaml").unlink()
    with pytest.raises(BenchError, match="holds no scene file"):
        resolve_scenes([str(folder)])


def test_every_planner_meets_the_same_seeds_and_examples_split_the_llm() -> None:
    scenes = resolve_scenes(["flip_boxes", "push_boxes"])
    options = BenchOptions(
        scenes=["flip_boxes", "push_boxes"], trials=2, planners=["rule", "llm"], examples=[7, 1]
    )
    specs = trial_specs(options, scenes)
    assert len(specs) == 2 * 2 * 3
    assert len({s.trial_id for s in specs}) == len(specs)
    assert [s.seed for s in specs[:6]] == [0] * 6  # seed-major: first seeds first
    labels = {s.planner_label for s in specs}
    assert labels == {"rule", "llm-7ex", "llm-1ex"}
    for label in labels:
        assert sorted((s.scene_name, s.seed) for s in specs if s.planner_label == label) == [
            ("flip_boxes", 0),
            ("flip_boxes", 1),
            ("push_boxes", 0),
            ("push_boxes", 1),
        ]


def test_a_folder_with_other_options_is_refused(tmp_path: Path) -> None:
    identity = {"trials": 2, "planners": ["rule"], "camera": [640, 480]}
    check_manifest(tmp_path, identity)  # writes bench.json
    check_manifest(tmp_path, dict(identity))  # the same options: fine
    with pytest.raises(BenchError) as refused:
        check_manifest(tmp_path, {**identity, "trials": 3, "planners": ["rule", "llm"]})
    message = str(refused.value)
    assert "trials: 2 there, 3 now" in message
    assert 'planners: ["rule"] there, ["rule", "llm"] now' in message
    assert "give another --out" in message


def test_an_edited_scene_file_is_named_when_refused(tmp_path: Path) -> None:
    scene = tmp_path / "mine.yaml"
    scene.write_text(SCENE_FILE.read_text())
    out = tmp_path / "out"
    out.mkdir()
    options = BenchOptions(scenes=[str(scene)], trials=1)

    def check(options: BenchOptions) -> None:
        check_manifest(out, bench_identity(options, resolve_scenes(options.scenes), CONFIG))

    check(options)  # writes bench.json
    scene.write_text(SCENE_FILE.read_text() + "\n# edited\n")
    with pytest.raises(BenchError) as refused:
        check(options)
    message = str(refused.value)
    assert f"scenes: the scene file of robot_test_box ({scene}) changed since" in message
    with pytest.raises(BenchError, match=r'scenes: "robot_test_box" there, "flip_boxes" now'):
        check(BenchOptions(scenes=["flip_boxes"], trials=1))


def test_a_folder_that_is_not_a_benchmarks_is_refused(tmp_path: Path) -> None:
    run = tmp_path / "explore_run"
    run.mkdir()
    (run / "report.html").write_text("an explore run's report")
    result = CliRunner().invoke(
        app, ["bench", "--scenes", "flip_boxes", "--planners", "rule", "--out", str(run)]
    )
    assert result.exit_code == 2
    message = " ".join(result.output.split())
    assert "holds report.html but no bench.json" in message and "new or empty folder" in message
    assert sorted(p.name for p in run.iterdir()) == ["report.html"]  # nothing written
    assert (run / "report.html").read_text() == "an explore run's report"


def test_a_broken_or_foreign_result_file_means_the_trial_runs_again(tmp_path: Path) -> None:
    spec = trial_specs(
        BenchOptions(scenes=["flip_boxes"], trials=1), resolve_scenes(["flip_boxes"])
    )[0]
    path = result_path(tmp_path, spec)
    path.parent.mkdir(parents=True)
    assert read_result(tmp_path, spec) is None
    path.write_text("{not json")
    assert read_result(tmp_path, spec) is None
    path.write_text(json.dumps({"trial_id": "other"}))
    assert read_result(tmp_path, spec) is None
    path.write_text(json.dumps({"trial_id": spec.trial_id, "success": True}))
    assert read_result(tmp_path, spec) == {"trial_id": spec.trial_id, "success": True}


def test_the_llm_bench_without_an_endpoint_stops_at_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    for name in LLM_ENV:
        monkeypatch.delenv(name, raising=False)
    out = tmp_path / "bench"
    result = CliRunner().invoke(
        app,
        [
            "bench",
            "--scenes",
            "flip_boxes",
            "--planners",
            "llm",
            "--examples",
            "7,1",
            "--out",
            str(out),
        ],
    )
    assert result.exit_code == 2
    message = " ".join(result.output.split())
    for setting in ("planning.llm.endpoint.base_url", "CURIOUSBOT_LLM_BASE_URL", "OPENAI_API_KEY"):
        assert message.count(setting) == 1, message  # named once, in one line
    assert len(result.output.strip().splitlines()) == 1
    assert not (out / "trials").exists()


def test_examples_without_the_llm_planner_are_refused(tmp_path: Path) -> None:
    result = CliRunner().invoke(
        app, ["bench", "--planners", "rule", "--examples", "7", "--out", str(tmp_path)]
    )
    assert result.exit_code == 2 and "add llm to --planners" in " ".join(result.output.split())


def row(task, planner, seed, ok, recovery, ged, category=None, examples=None) -> dict:
    label = planner if examples is None else f"{planner}-{examples}ex"
    return {
        "trial_id": f"{task}.{label}.seed{seed}",
        "scene": task,
        "scene_name": task,
        "task": task,
        "seed": seed,
        "planner": planner,
        "planner_label": label,
        "examples": examples,
        "success": ok,
        "object_recovery": recovery,
        "ged": ged,
        "failure_category": category,
        "skills_text": "open:ok",
    }


ROWS = [
    row("open_drawers", "rule", 0, True, 1.0, 0.0),
    row("open_drawers", "rule", 1, False, 0.5, 3.0, "action"),
    row("open_drawers", "heuristic", 0, False, 0.5, 2.0, "decision"),
    row("open_drawers", "heuristic", 1, False, None, None, "other"),  # crashed: no scores
    row("household", "rule", 0, True, 1.0, 1.0),
    row("household", "heuristic", 0, False, 0.0, 4.0, "perception"),
]


def test_table_i_has_our_figures_and_the_papers_beside_them() -> None:
    table = table_i(ROWS)
    assert table.header[:4] == ("Task", "Metric", "rule", "heuristic")
    assert "paper: Ours" in table.header and "paper: Heuristics" in table.header
    rows = list(table.rows)
    drawers = rows[0:3]
    assert drawers[0][:4] == ("Opening Drawers", "Success ↑", "50%", "0%")
    assert drawers[1][2:4] == ("75.0%", "50.0%")  # OR over the trials that scored a graph
    assert drawers[2][2:4] == ("1.50", "2.00")
    ours = table.header.index("paper: Ours")
    assert drawers[0][ours] == "80%" and drawers[1][ours] == "88%" and drawers[2][ours] == "2.4"
    household = rows[3:6]
    assert household[0][0] == "household" and household[0][ours] == "–"  # not in the paper
    average = rows[6:9]  # beside the paper's Average: over the paper's tasks only
    assert average[0][:4] == ("Average", "Success ↑", "50%", "0%")
    assert average[0][ours] == "82%" and average[1][ours] == "81.6%"
    assert average[2][ours] == "1.28"
    every = rows[9:12]
    assert every[0][:4] == ("Average, all scenes", "Success ↑", "67%", "0%")
    assert every[0][ours] == "–"
    assert len(rows) == 12
    assert "paper" in table.note and "reference" in table.note


# The paper's Table I (reference/000_d2267dfd3a40e398.txt), row by row as it prints them:
# LLaVa, Gemini, GPT-4o, Heuristics, Ours.
PAPER_TABLE_I = {
    "Flipping Boxes": (
        ("0%", "0%", "0%", "0%", "80%"),
        ("0%", "0%", "0%", "0%", "70%"),
        ("2.3", "2.3", "2.1", "2", "1"),
    ),
    "Opening Drawers": (
        ("40%", "80%", "60%", "60%", "80%"),
        ("60%", "90%", "80%", "72%", "88%"),
        ("7.5", "5.9", "6.1", "3", "2.4"),
    ),
    "Checking Underneath": (
        ("60%", "40%", "0%", "0%", "90%"),
        ("60%", "40%", "0%", "0%", "90%"),
        ("2.2", "2.7", "3.2", "3.1", "1.5"),
    ),
    "Pushing Boxes": (
        ("0%", "0%", "0%", "0%", "70%"),
        ("0%", "0%", "0%", "0%", "70%"),
        ("4.1", "4.3", "4", "4", "1.2"),
    ),
    "Lifting Cloth": (
        ("10%", "40%", "100%", "0%", "90%"),
        ("10%", "40%", "100%", "0%", "90%"),
        ("2", "1.9", "1.2", "2.2", "0.3"),
    ),
    "Average": (
        ("22%", "32%", "32%", "12%", "82%"),
        ("26%", "34%", "36%", "14.4%", "81.6%"),
        ("3.62", "3.42", "3.32", "2.86", "1.28"),
    ),
}


def test_the_paper_columns_are_the_papers_table_i_as_printed() -> None:
    rows = [row(task, "rule", 0, True, 1.0, 0.0) for task in TASK_FAMILIES]
    table = table_i(rows)
    assert table.header[-5:] == tuple(
        f"paper: {m}" for m in ("LLaVa", "Gemini", "GPT-4o", "Heuristics", "Ours")
    )
    blocks = {
        table.rows[i][0]: tuple(r[-5:] for r in table.rows[i : i + 3])
        for i in range(0, len(table.rows), 3)
    }
    assert blocks == PAPER_TABLE_I


def test_table_ii_only_with_the_ablation_and_labelled() -> None:
    assert table_ii(ROWS) is None
    ablation = [
        row("flip_boxes", "llm", 0, True, 1.0, 0.0, examples=7),
        row("flip_boxes", "llm", 0, False, 0.0, 3.0, "decision", examples=1),
    ]
    table = table_ii(ablation)
    assert table is not None
    assert table.header == (
        "Metric",
        "7 examples",
        "1 examples",
        "paper: 7 examples",
        "paper: 5 examples",
        "paper: 3 examples",
        "paper: 1 examples",
    )
    assert table.rows[0] == ("Success ↑", "100%", "0%", "89%", "67%", "56%", "11%")
    assert table.rows[1][3:] == ("89%", "67%", "56%", "11%")  # the paper's Table II
    assert table.rows[2][1:3] == ("0.00", "3.00")
    assert table.rows[2][3:] == ("0.33", "0.89", "1.00", "2.67")


def test_failures_are_counted_per_planner_and_cause() -> None:
    counts = failure_counts(ROWS)
    assert counts["rule"] == {"success": 2, "action": 1}
    assert counts["heuristic"] == {"decision": 1, "other": 1, "perception": 1}


def test_results_csv_has_one_row_per_trial() -> None:
    text = results_csv(ROWS)
    parsed = list(csv.DictReader(io.StringIO(text)))
    assert len(parsed) == len(ROWS) and tuple(parsed[0]) == CSV_COLUMNS
    assert parsed[3]["object_recovery"] == "" and parsed[3]["failure_category"] == "other"


def test_the_speed_line_is_the_issues() -> None:
    summary = BenchSummary([], ran=30, skipped=0, minutes=12.5, out_dir=Path("."))
    assert summary.speed_line() == "trials=30 minutes=12.50 trials_per_minute=2.40"


def _closed_port() -> int:
    import socket

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


@pytest.mark.parametrize(
    ("address", "message"),
    [
        ("127.0.0.1:{port}", "nothing answers at 127.0.0.1:{port}"),
        ("ray://127.0.0.1:{port}", "nothing answers at 127.0.0.1:{port}"),
        ("somewhere", "give auto (a running cluster)"),
    ],
)
def test_a_ray_address_that_does_not_answer_stops_at_once(
    tmp_path: Path, address: str, message: str
) -> None:
    pytest.importorskip("ray")
    port = _closed_port()
    out = tmp_path / "bench"
    args = ["bench", "--scenes", "flip_boxes", "--ray", address.format(port=port)]
    result = CliRunner().invoke(app, [*args, "--out", str(out)])
    assert result.exit_code == 2
    assert message.format(port=port) in " ".join(result.output.split())
    assert len(result.output.strip().splitlines()) == 1
    assert not out.exists()  # refused before the benchmark touched its folder


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--scenes", "no_such_scene"], "unknown scene 'no_such_scene'; built-in scenes:"),
        (["--scenes", "{tmp}/missing.yaml"], "missing.yaml: file not found"),
        (["--scenes", "flip_boxes", "--planners", "rule,dreamer"], "unknown planner 'dreamer'"),
        (["--scenes", "flip_boxes", "--examples", "7,5"], "add llm to --planners"),
        (["--scenes", "flip_boxes", "--camera", "wide"], "--camera 'wide': give WIDTHxHEIGHT"),
        (["--scenes", "flip_boxes", "--out", "{tmp}/a_file/out"], "part of the path is a file"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path: Path, args: list[str], message: str) -> None:
    (tmp_path / "a_file").write_text("not a folder")
    out = ["--out", str(tmp_path / "out")] if "--out" not in args else []
    given = [a.format(tmp=tmp_path) for a in args]
    result = CliRunner().invoke(app, ["bench", "--workers", "0", *given, *out])
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.output
    assert message in lines[0]
    assert not (tmp_path / "out").exists()


def test_a_full_disk_stops_the_trial_without_a_row_but_a_crash_is_a_row(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import curiousbot.eval.explore as explore
    from curiousbot.errors import OutputError
    from curiousbot.eval.bench_trial import TrialSettings, run_trial

    spec = trial_specs(
        BenchOptions(scenes=["flip_boxes"], trials=1, planners=["rule"]),
        resolve_scenes(["flip_boxes"]),
    )[0]
    settings = TrialSettings(config=CONFIG)

    def full_disk(*args: object, **kwargs: object) -> dict:
        raise OutputError("x.pkl: cannot write (No space left on device)")

    monkeypatch.setattr(explore, "run_explore", full_disk)
    with pytest.raises(OutputError, match="No space left"):
        run_trial(spec, settings, str(tmp_path))  # no row: a run again retries it

    def broken(*args: object, **kwargs: object) -> dict:
        raise ValueError("a bug in the trial")

    monkeypatch.setattr(explore, "run_explore", broken)
    row = run_trial(spec, settings, str(tmp_path))
    assert row["crashed"] == "ValueError: a bug in the trial"
    assert row["failure_category"] == "other" and row["success"] is False
