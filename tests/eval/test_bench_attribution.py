"""The failure attribution rule (docs/benchmark.md) on hand-made trial records.

The ground truth is a small room: a cabinet (door, handle) hiding a cup, a chair hiding a
toy behind it, and a carton that hides nothing. Each test writes the planner's steps as
it would have seen and chosen them, the physics' reveal times, and checks the category.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from curiousbot.eval.attribution import (
    AttributionError,
    FailureCategory,
    TrialRecord,
    TrialStep,
    attribute,
    true_graph,
)
from curiousbot.exploration import graph_summary
from curiousbot.graph import ObjectGraph, ObjectNode
from curiousbot.graph.io import save_graph

P, D, A, OTHER = (
    FailureCategory.PERCEPTION,
    FailureCategory.DECISION,
    FailureCategory.ACTION,
    FailureCategory.OTHER,
)


def box(node_id: str, label: str, low, high, **attributes) -> ObjectNode:
    low, high = np.array(low, float), np.array(high, float)
    return ObjectNode(
        node_id,
        label,
        bounds_min=low,
        bounds_max=high,
        centroid=(low + high) / 2,
        attributes=attributes,
    )


def ground_truth(nested: bool = False) -> ObjectGraph:
    gt = ObjectGraph()
    gt.add_node(box("cabinet", "cabinet", (2.0, 0.0, 0.0), (2.5, 0.6, 0.8), reveals_with="open"))
    gt.add_node(box("cabinet/door", "door", (1.98, 0.0, 0.0), (2.0, 0.6, 0.8)), "cabinet", "of")
    gt.add_node(
        box("cabinet/door/handle", "handle", (1.95, 0.5, 0.4), (1.98, 0.55, 0.5)),
        "cabinet/door",
        "of",
    )
    if nested:  # a box inside the cabinet hides the cup
        gt.add_node(
            box("box", "box", (2.1, 0.1, 0.0), (2.3, 0.3, 0.2), hidden=True, reveals_with="flip"),
            "cabinet",
            "inside",
        )
        gt.add_node(
            box("cup", "cup", (2.15, 0.15, 0.0), (2.2, 0.2, 0.1), hidden=True), "box", "inside"
        )
    else:
        gt.add_node(
            box("cup", "cup", (2.1, 0.1, 0.0), (2.2, 0.2, 0.1), hidden=True), "cabinet", "inside"
        )
    gt.add_node(box("chair", "chair", (0.0, 2.0, 0.0), (0.5, 2.5, 0.9), reveals_with="push"))
    gt.add_node(box("toy", "toy", (0.1, 2.6, 0.0), (0.2, 2.7, 0.1), hidden=True), "chair", "behind")
    gt.add_node(box("carton", "large_box", (3.0, 2.0, 0.0), (3.6, 2.6, 0.6)))
    return gt


def seen(
    gt: ObjectGraph,
    *,
    visible: tuple[str, ...] = (
        "cabinet",
        "cabinet/door",
        "cabinet/door/handle",
        "chair",
        "carton",
    ),
    explored: tuple[str, ...] = (),
    labels: dict[str, str] | None = None,
    shift_m: dict[str, tuple[float, float, float]] | None = None,
) -> ObjectGraph:
    """What the robot's graph could hold: `visible` gt nodes under int ids (1, 2, ...),
    the obstructions marked, `explored` ones explored, labels and positions changed."""
    graph = ObjectGraph()
    ids: dict[str, int] = {}
    for number, name in enumerate(visible, start=1):
        true = gt.node(name)
        offset = np.array((shift_m or {}).get(name, (0.0, 0.0, 0.0)))
        node = ObjectNode(
            number,
            (labels or {}).get(name, true.label),
            bounds_min=true.bounds_min + offset,
            bounds_max=true.bounds_max + offset,
            centroid=true.centroid + offset,
            obstruction=name in ("cabinet", "chair", "carton") and name not in explored,
            explored=name in explored,
        )
        parents = [(p, r) for p, r in gt.parents(name) if str(p) in ids]
        if parents:
            graph.add_node(node, ids[str(parents[0][0])], parents[0][1])
        else:
            graph.add_node(node)
        ids[name] = number
    return graph


IDS = {"cabinet": 1, "door": 2, "handle": 3, "chair": 4, "carton": 5}


def step(index, skill, node, graph, start, end=None, ok=None) -> TrialStep:
    return TrialStep(index, skill, node, graph, start, start + 5.0 if end is None else end, ok)


def done(index, graph, at) -> TrialStep:
    return TrialStep(index, "done", None, graph, at, at)


def test_a_successful_trial_has_no_category() -> None:
    gt = ground_truth()
    record = TrialRecord(gt, {"cabinet": 3.0, "chair": 9.0}, (), success=True)
    assert attribute(record).category is None


def test_a_crash_is_other() -> None:
    record = TrialRecord(ground_truth(), {}, (), success=False, crashed="RuntimeError: boom")
    attribution = attribute(record)
    assert attribution.category is OTHER and "boom" in attribution.reason


def test_a_right_skill_the_physics_shows_failed_is_an_action_failure() -> None:
    gt = ground_truth()
    g = seen(gt)
    steps = (
        step(1, "open", IDS["handle"], g, 10.0, ok=True),  # cabinet revealed at 12
        step(2, "push", IDS["chair"], seen(gt, explored=("cabinet",)), 20.0, ok=True),
        done(3, seen(gt, explored=("cabinet", "chair")), 30.0),
    )
    record = TrialRecord(gt, {"cabinet": 12.0, "chair": None}, steps, success=False)
    attribution = attribute(record)
    assert attribution.category is A
    assert attribution.host == "chair" and attribution.step == 2
    verdicts = {v.index: v for v in attribution.steps}
    assert verdicts[1].verdict == "right" and verdicts[1].revealed
    assert verdicts[2].verdict == "right" and verdicts[2].revealed is False


def test_an_action_on_wrongly_placed_geometry_is_a_perception_failure() -> None:
    gt = ground_truth()
    g = seen(gt, shift_m={"chair": (0.0, -0.45, 0.0)})  # its center 0.2 m off the chair
    steps = (step(1, "push", IDS["chair"], g, 10.0, ok=False),)
    record = TrialRecord(gt, {"cabinet": 2.0, "chair": None}, steps, success=False)
    attribution = attribute(record)
    assert attribution.category is P
    assert "0.20 m from the true one" in attribution.reason


def test_done_on_a_right_graph_is_a_decision_failure() -> None:
    gt = ground_truth()
    steps = (
        step(1, "open", IDS["handle"], seen(gt), 10.0, ok=True),
        done(2, seen(gt, explored=("cabinet",)), 20.0),  # the chair still shows as obstruction
    )
    record = TrialRecord(gt, {"cabinet": 12.0, "chair": None}, steps, success=False)
    attribution = attribute(record)
    assert attribution.category is D and attribution.step == 2 and attribution.host == "chair"


def test_the_wrong_skill_on_the_right_object_is_a_decision_failure() -> None:
    gt = ground_truth()
    steps = (step(1, "lift", IDS["chair"], seen(gt), 10.0, ok=False),)
    record = TrialRecord(gt, {"cabinet": 3.0, "chair": None}, steps, success=False)
    assert attribute(record).category is D


def test_done_on_a_graph_that_misses_the_host_is_a_perception_failure() -> None:
    gt = ground_truth()
    no_chair = ("cabinet", "cabinet/door", "cabinet/door/handle", "carton")
    steps = (
        step(1, "open", IDS["handle"], seen(gt, visible=no_chair), 10.0, ok=True),
        done(2, seen(gt, visible=no_chair, explored=("cabinet", "carton")), 20.0),
    )
    record = TrialRecord(gt, {"cabinet": 12.0, "chair": None}, steps, success=False)
    attribution = attribute(record)
    assert attribution.category is P and attribution.step == 2
    assert "rule planner would have chosen it too" in attribution.reason


def test_a_mislabelled_object_acted_on_by_its_wrong_label_is_a_perception_failure() -> None:
    gt = ground_truth()
    g = seen(gt, labels={"chair": "table"})  # the detector called the chair a table
    steps = (
        step(1, "sit", IDS["chair"], g, 10.0, ok=True),
        done(2, seen(gt, labels={"chair": "table"}, explored=("cabinet", "chair", "carton")), 20.0),
    )
    record = TrialRecord(gt, {"cabinet": 3.0, "chair": None}, steps, success=False)
    attribution = attribute(record)
    assert attribution.category is P
    first = attribution.steps[0]
    assert first.verdict == "wrong" and first.choice == ("sit", "seen:4")


def test_exploring_an_object_that_hides_nothing_is_no_mistake() -> None:
    gt = ground_truth()
    steps = (
        step(1, "push", IDS["carton"], seen(gt), 5.0, ok=True),
        step(2, "open", IDS["handle"], seen(gt, explored=("carton",)), 12.0, ok=True),
        step(3, "push", IDS["chair"], seen(gt, explored=("carton", "cabinet")), 20.0, ok=False),
    )
    record = TrialRecord(gt, {"cabinet": 15.0, "chair": None}, steps, success=False)
    attribution = attribute(record)
    assert [v.verdict for v in attribution.steps] == ["acceptable", "right", "right"]
    assert attribution.category is A and attribution.step == 3


def test_a_failed_attempt_retried_with_success_does_not_count() -> None:
    gt = ground_truth()
    steps = (
        step(1, "open", IDS["handle"], seen(gt), 10.0, ok=False),  # not revealed
        step(2, "open", IDS["handle"], seen(gt), 20.0, ok=True),  # revealed at 22
        done(3, seen(gt, explored=("cabinet", "chair", "carton")), 30.0),  # chair wrongly explored
    )
    record = TrialRecord(gt, {"cabinet": 22.0, "chair": None}, steps, success=False)
    attribution = attribute(record)
    assert attribution.steps[0].category is A  # the step on its own was an action failure
    assert attribution.category is P and attribution.host == "chair" and attribution.step == 3


def test_the_earliest_deciding_step_names_the_trial() -> None:
    gt = ground_truth()
    steps = (
        step(1, "push", IDS["chair"], seen(gt), 10.0, ok=False),  # chair: action at step 1
        step(2, "push", IDS["chair"], seen(gt), 20.0, ok=False),  # ... and again at step 2
        done(3, seen(gt, explored=("chair",)), 30.0),  # cabinet: decision at step 3
    )
    record = TrialRecord(gt, {"cabinet": None, "chair": None}, steps, success=False)
    attribution = attribute(record)
    causes = {c.host: c for c in attribution.hosts}
    assert causes["chair"].category is A and causes["chair"].step == 2
    assert causes["cabinet"].category is D and causes["cabinet"].step == 3
    assert attribution.category is A and attribution.host == "chair"


def test_a_host_hidden_behind_an_unrevealed_host_takes_its_cause() -> None:
    gt = ground_truth(nested=True)
    steps = (
        step(1, "push", IDS["chair"], seen(gt), 5.0, ok=True),
        step(2, "open", IDS["handle"], seen(gt, explored=("chair",)), 10.0, ok=True),
    )
    record = TrialRecord(gt, {"chair": 7.0, "cabinet": None, "box": None}, steps, success=False)
    attribution = attribute(record)
    causes = {c.host: c for c in attribution.hosts}
    assert causes["cabinet"].category is A
    assert causes["box"].category is A and "hidden behind cabinet" in causes["box"].note


def test_a_budget_spent_on_harmless_choices_is_a_decision_failure() -> None:
    gt = ground_truth()
    steps = tuple(step(k, "push", IDS["carton"], seen(gt), 5.0 * k, ok=False) for k in (1, 2))
    record = TrialRecord(gt, {"cabinet": 1.0, "chair": None}, steps, success=False)
    attribution = attribute(record)
    assert [v.verdict for v in attribution.steps] == ["acceptable", "acceptable"]
    assert attribution.category is D and "step budget" in attribution.reason


def test_acting_again_on_a_host_revealed_unnoticed_is_a_perception_failure() -> None:
    gt = ground_truth()  # the door swung open, but neither the skill nor the graph noticed
    steps = (
        step(1, "open", IDS["handle"], seen(gt), 10.0, ok=False),
        step(2, "open", IDS["handle"], seen(gt), 20.0, ok=True),
    )
    record = TrialRecord(gt, {"cabinet": 12.0, "chair": None}, steps, success=False)
    attribution = attribute(record)
    assert attribution.steps[1].verdict == "wrong" and attribution.steps[1].category is P
    assert attribution.category is P and attribution.host == "chair"


def test_repeating_a_step_the_history_shows_done_is_a_decision_failure() -> None:
    gt = ground_truth()
    steps = (
        step(1, "open", IDS["handle"], seen(gt), 10.0, ok=True),
        step(2, "open", IDS["handle"], seen(gt), 20.0, ok=True),
    )
    record = TrialRecord(gt, {"cabinet": 12.0, "chair": None}, steps, success=False)
    attribution = attribute(record)
    assert attribution.steps[1].verdict == "wrong" and attribution.category is D


def test_the_true_graph_shows_hidden_objects_once_their_host_is_revealed() -> None:
    gt = ground_truth()
    revealed = {"cabinet": 10.0, "chair": None}
    before = true_graph(gt, revealed, 9.0)
    after = true_graph(gt, revealed, 10.0)
    assert "cup" not in before and "toy" not in before and "cup" in after
    assert before.node("cabinet").obstruction and not before.node("cabinet").explored
    assert after.node("cabinet").explored and not after.node("cabinet").obstruction
    assert after.node("cabinet/door/handle").explored
    assert after.node("carton").obstruction  # hides nothing, but nobody can know


def write_run(out: Path, record: TrialRecord, *, metrics_extra: dict | None = None) -> None:
    out.mkdir(parents=True, exist_ok=True)
    save_graph(record.gt, out / "gt.json")
    rows, final = [], None
    for s in record.steps:
        if s.done:
            final = {
                "plan": {"skill": "done"},
                "graph_seen": graph_summary(s.graph_seen),
                "robot_time_s": s.start_s,
            }
            continue
        rows.append(
            {
                "index": s.index,
                "plan": {"skill": s.skill, "node_id": s.node_id},
                "result": {"success": bool(s.skill_success)},
                "robot_start_s": s.start_s,
                "robot_time_s": s.end_s - s.start_s,
                "graph_seen": graph_summary(s.graph_seen),
            }
        )
    (out / "steps.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    hosts = [{"host": h, "first_revealed_s": t} for h, t in record.revealed_at_s.items()]
    metrics = {"success": record.success, "judgement": {"hosts": hosts}, "final_plan": final}
    metrics.update(metrics_extra or {})
    (out / "metrics.json").write_text(json.dumps(metrics))


def test_a_record_read_from_run_files_gets_the_same_verdict(tmp_path: Path) -> None:
    gt = ground_truth()
    steps = (
        step(1, "open", IDS["handle"], seen(gt), 10.0, ok=True),
        done(2, seen(gt, explored=("cabinet",)), 20.0),
    )
    record = TrialRecord(gt, {"cabinet": 12.0, "chair": None}, steps, success=False)
    write_run(tmp_path, record)
    read = TrialRecord.from_run_dir(tmp_path)
    assert [s.skill for s in read.steps] == ["open", "done"]
    assert attribute(read).to_dict() == attribute(record).to_dict()


def test_run_files_without_the_seen_graphs_are_refused(tmp_path: Path) -> None:
    gt = ground_truth()
    write_run(tmp_path, TrialRecord(gt, {"cabinet": None}, (), success=False))
    (tmp_path / "steps.jsonl").write_text(json.dumps({"index": 1, "plan": {}}) + "\n")
    with pytest.raises(AttributionError, match="no graph_seen"):
        TrialRecord.from_run_dir(tmp_path)


def test_one_frame_graphs_match_past_targets_by_position() -> None:
    gt = ground_truth()  # a memoryless planner: every frame numbers its objects anew
    first = seen(gt)
    renumbered = seen(
        gt, visible=("chair", "carton", "cabinet", "cabinet/door", "cabinet/door/handle")
    )
    steps = (
        step(1, "open", IDS["handle"], first, 10.0, ok=True),
        step(2, "open", 5, renumbered, 20.0, ok=True),  # the same handle, now id 5
    )
    revealed = {"cabinet": 12.0, "chair": None}
    by_position = attribute(TrialRecord(gt, revealed, steps, success=False, frame_graphs=True))
    by_id = attribute(TrialRecord(gt, revealed, steps, success=False))
    assert by_position.steps[1].category is D  # its own history shows the handle done
    assert by_id.steps[1].category is P  # with ids, the rule planner would open "5" too
