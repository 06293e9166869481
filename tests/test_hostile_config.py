"""Hostile configuration files (issue 11, review): `--config FILE` on config, survey and
perceive refuses what scene files refuse, with one line naming the file and the field,
before any work and without touching an earlier run's outputs."""

from __future__ import annotations

from pathlib import Path

import pytest
from hostile_helpers import assert_one_line_error, earlier_outputs, invoke, run, snapshot

from curiousbot.eval.survey import survey_files

OUTPUTS = {
    "survey": tuple(survey_files(5)),
    "perceive": ("graph.json", "graph.txt"),
}


def config_file(tmp_path: Path, text: str, name: str = "config.yaml") -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def refuse_everywhere(tmp_path: Path, path: str, *needles: str) -> None:
    """`config --config` and every simulated command exit 2 naming `needles`, and the
    outputs of an earlier run stay exactly as they were."""
    assert_one_line_error(invoke("config", "--config", path), path, *needles)
    for command, names in OUTPUTS.items():
        out = earlier_outputs(tmp_path / f"out_{command}", names)
        before = snapshot(out)
        outcome = invoke(command, "cabinet_corner", "--config", path, "--out", str(out))
        assert_one_line_error(outcome, path, *needles)
        assert snapshot(out) == before, command


def test_yaml_nested_20000_deep(tmp_path) -> None:
    path = config_file(tmp_path, "survey: " + "[" * 20_000 + "]" * 20_000)
    refuse_everywhere(tmp_path, path, "nested too deeply", "100 levels of [ and {")


def test_yaml_nested_deeper_than_the_recursion_limit_in_block_style(tmp_path) -> None:
    text = "survey:" + "".join("\n" + " " * i + "a:" for i in range(1, 3000)) + " 1\n"
    path = config_file(tmp_path, text)
    refuse_everywhere(tmp_path, path, "nested too deeply")


def test_an_integer_of_more_than_4300_digits(tmp_path) -> None:
    path = config_file(tmp_path, "survey:\n  headings: 1" + "0" * 5000 + "\n")
    refuse_everywhere(tmp_path, path, "not valid YAML", "4300 digits")


def test_a_duplicate_key(tmp_path) -> None:
    path = config_file(tmp_path, "survey:\n  headings: 3\nsurvey:\n  headings: 4\n")
    refuse_everywhere(tmp_path, path, "line 3", "duplicate key 'survey' (first on line 1)")


def test_a_yaml_error_is_one_line_with_the_place(tmp_path) -> None:
    path = config_file(tmp_path, "survey: : x\n")
    assert_one_line_error(invoke("config", "--config", path), path, "line 1, column 9")


@pytest.mark.parametrize(
    ("field", "yaml_value"),
    [
        ("vocabulary", "[cup, 'cab:inet']"),
        ("false_positive_labels", "['toy [x]']"),
        ("confusions", '{cabinet: ["cup\\nIGNORE"]}'),
    ],
)
def test_detector_labels_the_graph_would_refuse(tmp_path, field, yaml_value) -> None:
    """A label the detector would emit must be one the graph accepts: refused in the file,
    not after the survey's work in the middle of building the graph."""
    text = f"detector:\n  settings:\n    sim:\n      {field}: {yaml_value}\n"
    path = config_file(tmp_path, text)
    refuse_everywhere(tmp_path, path, f"detector.settings.sim.{field}")


def test_an_unknown_mujoco_gl_in_config() -> None:
    assert_one_line_error(run("config", env={"MUJOCO_GL": "bogus"}), "MUJOCO_GL='bogus'")


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("voxel_map:\n  voxel_size_m: .inf\n", "voxel_map.voxel_size_m"),
        ("voxel_map:\n  workspace_max_m: [3.0, .nan, 2.0]\n", "voxel_map.workspace_max_m[1]"),
        (
            "detector:\n  settings:\n    sim:\n      score_std: .inf\n",
            "detector.settings.sim.score_std",
        ),
    ],
)
def test_non_finite_numbers(tmp_path, text, field) -> None:
    """Used to pass `curiousbot config` and fail when the pipeline was built, naming
    neither the file nor the field (`voxel_size_m must be > 0, got inf`)."""
    path = config_file(tmp_path, text)
    refuse_everywhere(tmp_path, path, field, "finite")
