"""The benchmark baselines: heuristic (open every handle) and memoryless (one frame)."""

from __future__ import annotations

import pytest

from curiousbot.planning import (
    PLANNER_NAMES,
    ExecutedStep,
    FrameDetection,
    HeuristicPlanner,
    MemorylessPlanner,
    PlanContext,
    Planner,
    PlannerError,
    PlanStep,
    RulePlanner,
    graph_from_detections,
    make_planner,
)

from . import graphs
from .test_rule import run_to_done


@pytest.mark.parametrize(
    "make", [graphs.flip_boxes, graphs.check_underneath, graphs.push_boxes, graphs.lift_cloth]
)
def test_heuristic_ignores_boxes_cloth_chairs_and_tables(make) -> None:
    graph = make()
    assert not RulePlanner().plan(graph).done  # there is something to explore...
    step = HeuristicPlanner().plan(graph)
    assert step.done and step.planner == "heuristic"  # ...but not for the heuristic


def test_heuristic_opens_every_handle_even_without_obstructions() -> None:
    graph = graphs.household()
    steps = run_to_done(graph, HeuristicPlanner())
    assert [(s.skill, s.node_id) for s in steps] == [("open", 10), ("open", 8)]
    drawers = graphs.open_drawers()
    drawers.node(1).obstruction = False
    assert sorted(s.node_id for s in run_to_done(drawers, HeuristicPlanner())) == [3, 5, 7]


def test_heuristic_gives_up_a_handle_after_failures() -> None:
    graph = graphs.household()
    fail = ExecutedStep(PlanStep("open", 10), success=False)
    assert HeuristicPlanner().plan(graph, history=[fail, fail]).node_id == 8


def detections() -> list[FrameDetection]:
    return [
        FrameDetection("chair", 0.9, (1.0, -0.6, 0.45)),
        FrameDetection("cloth", 0.8, (2.0, 1.0, 0.02)),
        FrameDetection("sofa", 0.9, (0.5, 0.0, 0.4)),
        FrameDetection("box", 0.05, (0.2, 0.0, 0.1)),  # below the detection threshold
        FrameDetection("table", 0.7, (1.5, 0.0, 0.35), obstruction=False),
    ]


def test_memoryless_acts_on_the_current_frame_only() -> None:
    memory = graphs.household()  # a rich graph memory the baseline must not use
    context = PlanContext(detections=detections())
    step = MemorylessPlanner().plan(memory, context=context)
    assert (step.skill, step.node_id) == ("push", 1)  # detections[0]
    assert step.planner == "memoryless"
    planner = MemorylessPlanner()
    planner.plan(memory, context=context)
    assert planner.last_frame is not None and planner.last_frame.node(1).label == "chair"


def test_memoryless_remembers_acted_positions_not_ids() -> None:
    planner = MemorylessPlanner()
    context = PlanContext(detections=detections())
    pushed = ExecutedStep(PlanStep("push", 1), target_xyz_m=(1.05, -0.62, 0.45))
    assert planner.plan(graphs.household(), history=[pushed], context=context).node_id == 2
    lifted = ExecutedStep(PlanStep("lift", 2), target_xyz_m=(2.0, 1.0, 0.02))
    assert planner.plan(graphs.household(), history=[pushed, lifted], context=context).done
    # a past target 1 m away is another object: the chair is still a candidate
    elsewhere = ExecutedStep(PlanStep("push", 1), target_xyz_m=(2.0, -0.6, 0.45))
    assert planner.plan(graphs.household(), history=[elsewhere], context=context).node_id == 1


def test_memoryless_without_detections_refuses_to_plan_from_the_graph() -> None:
    planner = MemorylessPlanner()
    with pytest.raises(PlannerError, match=r"pass context\.detections"):
        planner.plan(graphs.household())
    with pytest.raises(PlannerError, match="memoryless"):
        planner.plan(graphs.household(), context=PlanContext(robot_xy_m=(0.0, 0.0)))
    assert planner.last_frame is None
    # an empty frame is a frame: nothing seen, nothing to do
    assert planner.plan(graphs.household(), context=PlanContext(detections=[])).done


def test_graph_from_detections_is_flat_and_thresholded() -> None:
    graph = graph_from_detections(detections(), min_score=0.1)
    assert [n.label for n in graph.non_root_nodes()] == ["chair", "cloth", "sofa", "table"]
    assert all(p == graph.root_id for n in graph.non_root_nodes() for p, _ in graph.parents(n.id))
    assert graph.node(5).obstruction is False and graph.node(1).obstruction is True


def test_factory_builds_every_named_planner(monkeypatch) -> None:
    monkeypatch.setenv("CURIOUSBOT_LLM_BASE_URL", "http://127.0.0.1:9/v1")
    for name in PLANNER_NAMES:
        planner = make_planner(name)
        assert isinstance(planner, Planner) and planner.name == name
    with pytest.raises(PlannerError, match="unknown planner 'gpt'; valid: rule, llm"):
        make_planner("gpt")
