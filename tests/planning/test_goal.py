"""Retrieval through the graph: find the goal object, clear what hides it, collect it."""

from __future__ import annotations

import pytest

from curiousbot.graph import ObjectNode, Relation
from curiousbot.graph.skill import Skill
from curiousbot.planning import ExecutedStep, PlanContext, PlannerError, PlanStep, RulePlanner
from curiousbot.planning.goal import Goal, GoalPlanner

from .graphs import build


def toy_in_box_in_cabinet():
    return build(
        [
            {"id": 1, "label": "cabinet", "xyz": (2.0, 0.0, 0.4), "obstruction": True},
            {
                "id": 2,
                "label": "door",
                "xyz": (1.8, 0.0, 0.4),
                "parent": 1,
                "relation": Relation.OF,
            },
            {
                "id": 3,
                "label": "handle",
                "xyz": (1.75, 0.2, 0.4),
                "parent": 2,
                "relation": Relation.OF,
            },
            {
                "id": 4,
                "label": "box",
                "xyz": (2.0, 0.0, 0.1),
                "parent": 1,
                "relation": Relation.INSIDE,
            },
            {
                "id": 5,
                "label": "toy",
                "xyz": (2.0, 0.0, 0.05),
                "parent": 4,
                "relation": Relation.INSIDE,
            },
            {"id": 6, "label": "blanket", "xyz": (0.0, 1.0, 0.0)},
        ]
    )


def test_goal_text_names_a_collectable_object() -> None:
    assert Goal.parse("collect toy").category == "toy"
    assert Goal.parse("  Collect the teddy bear ").category == "toy"
    assert Goal.parse("cup").category == "cup"
    with pytest.raises(PlannerError, match=r"valid objects: .*toy"):
        Goal.parse("collect cabinet")
    with pytest.raises(PlannerError, match="name a small object"):
        Goal.parse("")


def test_hiders_are_cleared_top_down_then_the_object_is_collected() -> None:
    graph = toy_in_box_in_cabinet()
    planner = GoalPlanner(RulePlanner(), Goal.parse("collect toy"))
    context = PlanContext(robot_xy_m=(0.0, 0.0))
    first = planner.plan(graph, None, [], context)
    # the cabinet first (through its handle), the box inside it next
    assert (first.skill, first.node_id) == (Skill.OPEN, 3)
    graph.node(1).explored = graph.node(2).explored = graph.node(3).explored = True
    second = planner.plan(graph, None, [ExecutedStep(first)], context)
    assert (second.skill, second.node_id) == (Skill.FLIP, 4)
    graph.node(4).explored = True
    third = planner.plan(graph, None, [ExecutedStep(first), ExecutedStep(second)], context)
    assert (third.skill, third.node_id) == (Skill.COLLECT, 5)
    done = planner.plan(graph, None, [ExecutedStep(third)], context)
    assert done.done and "toy collected" in done.reason


def test_without_the_object_the_inner_planner_explores() -> None:
    graph = toy_in_box_in_cabinet()
    graph.remove_node(5)
    planner = GoalPlanner(RulePlanner(), Goal.parse("collect toy"))
    step = planner.plan(graph, None, [], PlanContext(robot_xy_m=(0.0, 0.0)))
    assert step.skill is Skill.OPEN and step.planner == "goal>rule"
    for node in graph.non_root_nodes():
        node.explored, node.obstruction = True, False
    finished = planner.plan(graph, None, [], PlanContext())
    assert finished.done and "no toy found" in finished.reason


def test_a_goal_that_failed_too_often_is_given_up() -> None:
    graph = toy_in_box_in_cabinet()
    for node_id in (1, 2, 3, 4):
        graph.node(node_id).explored = True
    planner = GoalPlanner(RulePlanner(), Goal.parse("collect toy"), max_failures=2)
    failed = ExecutedStep(PlanStep(Skill.COLLECT, 5), success=False)
    step = planner.plan(graph, None, [failed], PlanContext())
    assert step.skill is Skill.COLLECT
    step = planner.plan(graph, None, [failed, failed], PlanContext())
    assert step.done


def test_the_inner_planner_explores_but_never_collects_other_objects() -> None:
    graph = toy_in_box_in_cabinet()
    graph.remove_node(5)
    for node in graph.non_root_nodes():
        node.explored, node.obstruction = True, False
    graph.add_node(ObjectNode(id=7, label="shoe", centroid=(1.0, 1.0, 0.05)))
    # a rule planner on the collect task would gather the shoe; the goal planner stops
    collect = PlanContext(robot_xy_m=(0.0, 0.0), task="collect")
    assert RulePlanner().plan(graph, None, [], collect).skill is Skill.COLLECT
    step = GoalPlanner(RulePlanner(), Goal.parse("collect toy")).plan(graph, None, [], collect)
    assert step.done and "no toy found" in step.reason


def test_a_found_but_caged_object_ends_the_run_with_its_failure() -> None:
    graph = toy_in_box_in_cabinet()
    for node in graph.non_root_nodes():
        node.explored, node.obstruction = True, False
    caged = ExecutedStep(
        PlanStep(Skill.COLLECT, 5),
        success=False,
        note="unreachable: toy 5 lies under table 9: no way down to it from above",
    )
    planner = GoalPlanner(RulePlanner(), Goal.parse("collect toy"), max_failures=2)
    step = planner.plan(graph, None, [caged, caged], PlanContext(task="collect"))
    assert step.done
    assert "toy 5 found but not collected" in step.reason
    assert "no way down to it" in step.reason
