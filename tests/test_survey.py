"""The survey run: simulator -> SLAM -> detector -> graph -> planner, scored on ground truth."""

import json

import pytest

from curiousbot.agent import SurveyConfig
from curiousbot.errors import CuriousbotError
from curiousbot.eval.survey import run_survey
from curiousbot.graph.io import load_graph

pytestmark = pytest.mark.sim


def test_household_survey_builds_a_graph_and_plans_a_revealing_step(tmp_path) -> None:
    result = run_survey("household", tmp_path, seed=0, survey=SurveyConfig(headings=3))
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics == result.metrics
    graph = load_graph(tmp_path / "graph.json")
    labels = {node.label for node in graph.non_root_nodes()}
    assert {"cabinet", "table"} <= labels
    assert metrics["object_recovery"] > 0.5  # hidden objects are not found by looking
    assert metrics["slam_ate_cm"] < 2.0
    step = metrics["next_step"]
    assert not step["done"] and step["skill"] in {"open", "sit", "push"}
    target = graph.node(step["node_id"])
    assert target.obstruction or any(graph.node(p).obstruction for p, _ in graph.parents(target.id))
    assert (tmp_path / "graph.txt").read_text().startswith("[0] room (id=root)")
    assert len(list(tmp_path.glob("view_*.png"))) == 3


def test_bad_names_fail_before_the_world_is_built(tmp_path) -> None:
    with pytest.raises(CuriousbotError, match="unknown planner 'foo'"):
        run_survey("household", tmp_path / "a", planner="foo")
    with pytest.raises(CuriousbotError, match="unknown scene 'nope'"):
        run_survey("nope", tmp_path / "b")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_memoryless_planner_gets_this_frames_detections_in_3d(tmp_path) -> None:
    seen = []
    result = run_survey(
        "check_underneath",
        tmp_path,
        planner="memoryless",
        survey=SurveyConfig(headings=1),
        on_view=lambda index, step: seen.append(step),
    )
    detections = seen[0].detections
    assert detections, "the frame's detections reach the planner"
    labels = {d.label for d in detections}
    assert "table" in labels
    for d in detections:
        box = zip(d.bounds_min_m, d.centroid_m, d.bounds_max_m, strict=True)
        assert all(lo <= c <= hi for lo, c, hi in box)
    step = result.metrics["next_step"]
    assert step["planner"] == "memoryless" and step["skill"] == "sit"
