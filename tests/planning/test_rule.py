"""The rule planner on hand-built graphs of every task family and the household scene."""

from __future__ import annotations

import numpy as np
import pytest

from curiousbot.graph import ObjectGraph, ObjectNode, Relation
from curiousbot.graph.skill import Skill
from curiousbot.planning import (
    ExecutedStep,
    PlanContext,
    PlannerError,
    PlanStep,
    RulePlanner,
    RulePlannerConfig,
)

from . import graphs


def run_to_done(graph: ObjectGraph, planner, context=None, max_steps: int = 20) -> list[PlanStep]:
    history: list[ExecutedStep] = []
    steps: list[PlanStep] = []
    for _ in range(max_steps):
        step = planner.plan(graph, None, history, context)
        if step.done:
            return steps
        steps.append(step)
        history.append(graphs.execute(graph, step))
    raise AssertionError(f"no done after {max_steps} steps: {steps}")


@pytest.mark.parametrize(
    ("make", "first", "sequence"),
    [
        (graphs.flip_boxes, ("flip", 2), [("flip", 2), ("flip", 1)]),
        (graphs.check_underneath, ("sit", 1), [("sit", 1)]),
        (graphs.push_boxes, ("push", 1), [("push", 1), ("push", 2)]),
        (graphs.lift_cloth, ("lift", 1), [("lift", 1), ("lift", 2)]),
    ],
)
def test_task_families_pick_the_revealing_skill_nearest_first(make, first, sequence) -> None:
    graph = make()
    step = RulePlanner().plan(graph)
    assert (step.skill, step.node_id) == first
    assert step.planner == "rule" and step.reason
    assert [(s.skill, s.node_id) for s in run_to_done(make(), RulePlanner())] == sequence


def test_drawers_open_through_the_nearest_handle_then_the_next() -> None:
    graph = graphs.open_drawers()
    steps = run_to_done(graph, RulePlanner())
    # The unit is explored once one drawer is open (the agent marks parents); the
    # remaining handles are plain parts, not obstructions.
    assert steps[0].skill == "open" and steps[0].node_id == 3
    assert graph.node(1).explored


def test_drawers_each_an_obstruction_are_all_opened() -> None:
    graph = graphs.open_drawers()
    graph.node(1).obstruction = False
    for drawer in (2, 4, 6):
        graph.node(drawer).obstruction = True
    steps = run_to_done(graph, RulePlanner(), PlanContext(robot_xy_m=(1.5, 0.12)))
    # One stack: bottom up, though the top handle (y = 0.1) is the nearest from y = 0.12
    # (a drawer pulled out stands in the way of those below it).
    assert [s.node_id for s in steps] == [3, 5, 7]
    assert {s.skill for s in steps} == {"open"}


def test_handles_side_by_side_open_nearest_first_and_a_stack_bottom_up() -> None:
    graph = graphs.open_drawers()
    graph.node(1).obstruction = False
    for drawer in (2, 4, 6):
        graph.node(drawer).obstruction = True
    graph.node(3).centroid = np.array([1.55, 0.6, 0.2])  # the low one 0.6 m aside
    steps = run_to_done(graph, RulePlanner(), PlanContext(robot_xy_m=(1.5, 0.12)))
    assert [s.node_id for s in steps] == [5, 7, 3]  # the stack of two bottom up, then 0.6 m off


def test_a_lower_handle_of_a_unit_goes_first_but_never_one_that_hides_nothing() -> None:
    graph = graphs.open_drawers()  # the unit is the obstruction: any of its handles
    first = RulePlanner().plan(graph, context=PlanContext(robot_xy_m=(1.5, 0.12)))
    assert first.node_id == 3
    graph.node(1).obstruction = False
    graph.node(6).obstruction = True  # only the top drawer hides something
    only = RulePlanner().plan(graph, context=PlanContext(robot_xy_m=(1.5, 0.12)))
    assert only.node_id == 7


def test_household_pushes_the_chair_before_the_cabinet_behind_it() -> None:
    graph = graphs.household()
    steps = run_to_done(graph, RulePlanner())
    order = [(s.skill, s.node_id) for s in steps]
    assert order[0] == ("push", 5)  # chair (1.17 m) before table (1.5 m)
    assert order.index(("push", 5)) < order.index(("open", 10))
    assert set(order) == {("push", 5), ("sit", 3), ("open", 10), ("lift", 11)}
    assert all(s.node_id != 1 for s in steps)  # the sofa affords no skill


def test_cabinet_wait_is_independent_of_distance() -> None:
    graph = graphs.household()
    step = RulePlanner().plan(graph, context=PlanContext(robot_xy_m=(1.9, -0.6)))
    assert (step.skill, step.node_id) == ("push", 5)
    assert "wait behind" in step.reason


def test_a_box_on_an_obstructing_table_does_not_wait_for_sit() -> None:
    graph = graphs.build(
        [
            {"id": 1, "label": "table", "xyz": (1.5, 0.0, 0.35), "obstruction": True},
            {"id": 2, "label": "box", "xyz": (1.0, 0.0, 0.8), "parent": 1, "obstruction": True},
        ]
    )
    step = RulePlanner().plan(graph, context=PlanContext(robot_xy_m=(0.0, 0.0)))
    assert (step.skill, step.node_id) == ("flip", 2)  # nearer, and `on` hides nothing
    assert "wait behind" not in step.reason
    # the same box under the table waits for the table although it is nearer
    graph = graphs.build(
        [
            {"id": 1, "label": "table", "xyz": (1.5, 0.0, 0.35), "obstruction": True},
            {
                "id": 2,
                "label": "box",
                "xyz": (1.0, 0.0, 0.1),
                "parent": 1,
                "relation": Relation.UNDER,
                "obstruction": True,
            },
        ]
    )
    assert planner_step(graph, []) == ("sit", 1)


def test_a_drawer_that_is_an_obstruction_does_not_wait_for_its_unit() -> None:
    graph = graphs.open_drawers()  # unit 1 and drawer 2 both flagged; drawer 2 `of` unit 1
    graph.node(2).obstruction = True
    step = RulePlanner().plan(graph, context=PlanContext(robot_xy_m=(1.55, 0.0)))
    assert "wait behind" not in step.reason


def test_hidden_things_wait_for_what_hides_them_and_its_whole() -> None:
    # box inside drawer 2 of closed unit 1: the drawer is not flagged, the unit is
    graph = graphs.open_drawers()
    graph.add_node(
        ObjectNode(id=20, label="box", centroid=(1.5, 0.0, 0.2), obstruction=True),
        2,
        Relation.INSIDE,
    )
    # cloth on a table behind a chair: the chair hides the table and what lies on it
    graph.add_node(ObjectNode(id=30, label="chair", centroid=(3.0, 0.0, 0.4), obstruction=True))
    graph.add_node(ObjectNode(id=31, label="table", centroid=(3.6, 0.0, 0.35)), 30, Relation.BEHIND)
    graph.add_node(
        ObjectNode(id=32, label="cloth", centroid=(3.6, 0.0, 0.8), obstruction=True),
        31,
        Relation.ON,
    )
    steps = run_to_done(graph, RulePlanner(), PlanContext(robot_xy_m=(1.5, 0.0)))
    order = [(s.skill, s.node_id) for s in steps]
    assert order.index(("open", 3)) < order.index(("flip", 20))
    assert order.index(("push", 30)) < order.index(("lift", 32))


def test_nearest_first_follows_the_robot_position() -> None:
    graph = graphs.lift_cloth()
    step = RulePlanner().plan(graph, context=PlanContext(robot_xy_m=(1.0, -1.0)))
    assert step.node_id == 2


def test_unknown_labels_resolve_through_synonyms() -> None:
    graph = graphs.build(
        [
            {"id": 1, "label": "Office Chair", "xyz": (1.0, 0.0, 0.4), "obstruction": True},
            {"id": 2, "label": "towels", "xyz": (3.0, 0.0, 0.0), "obstruction": True},
            {"id": 3, "label": "spaceship", "xyz": (0.1, 0.0, 0.0), "obstruction": True},
        ]
    )
    steps = run_to_done(graph, RulePlanner())
    assert [(s.skill, s.node_id) for s in steps] == [("push", 1), ("lift", 2)]


def test_extra_synonyms_and_affordances_extend_the_tables() -> None:
    graph = graphs.build(
        [{"id": 1, "label": "ottoman", "xyz": (1.0, 0.0, 0.2), "obstruction": True}]
    )
    assert RulePlanner().plan(graph).done
    config = RulePlannerConfig(extra_synonyms={"ottoman": "large_box"})
    assert RulePlanner(config).plan(graph).skill == "push"
    never = RulePlannerConfig(
        extra_affordances={"large_box": None}, extra_synonyms={"ottoman": "large_box"}
    )
    assert RulePlanner(never).plan(graph).done


def test_bad_table_entries_name_the_valid_choices() -> None:
    with pytest.raises(PlannerError, match=r"unknown skill.*valid: open, flip"):
        RulePlanner(RulePlannerConfig(extra_affordances={"sofa": "sleep"}))
    with pytest.raises(PlannerError, match="not a known category"):
        RulePlanner(RulePlannerConfig(extra_synonyms={"ottoman": "pouf"}))


def test_failed_targets_are_given_up_after_the_configured_attempts() -> None:
    graph = graphs.push_boxes()
    planner = RulePlanner(RulePlannerConfig(max_failures_per_node=2))
    fail = ExecutedStep(PlanStep("push", 1), success=False)
    assert planner.plan(graph, history=[fail, fail]).node_id == 2
    other_done = ExecutedStep(PlanStep("push", 2), success=True)
    assert planner.plan(graph, history=[fail, other_done]).node_id == 1  # tried again
    assert planner.plan(graph, history=[fail, fail, other_done]).done


def test_a_target_out_of_reach_is_tried_again_once_the_room_changed() -> None:
    graph = graphs.push_boxes()
    planner = RulePlanner(RulePlannerConfig(max_failures_per_node=2, max_attempts_per_node=4))
    missed = ExecutedStep(PlanStep("push", 1), success=False, note="unreachable: no path")
    slipped = ExecutedStep(PlanStep("push", 1), success=False, note="slipped: let go")
    short = ExecutedStep(PlanStep("push", 1), success=False, note="unreachable: IK stopped")
    other_done = ExecutedStep(PlanStep("push", 2), success=True)
    assert planner.plan(graph, history=[missed, missed]).node_id == 2
    # the other push changed the room: the way may be open now
    assert planner.plan(graph, history=[missed, missed, other_done]).node_id == 1
    # a failure with the robot at the target still counts: the room made no difference
    assert planner.plan(graph, history=[missed, slipped, other_done]).node_id == 1
    assert planner.plan(graph, history=[slipped, slipped, other_done]).done
    assert planner.plan(graph, history=[short, short, other_done]).done  # the arm, not the way
    # and the attempts in all stay bounded
    assert planner.plan(graph, history=[missed, missed, other_done, missed, missed]).done


def test_a_blocked_target_waits_until_the_others_are_tried() -> None:
    graph = graphs.push_boxes()  # node 1 is the nearer one
    assert RulePlanner().plan(graph).node_id == 1
    missed = ExecutedStep(PlanStep("push", 1), success=False, note="unreachable: no path")
    assert RulePlanner().plan(graph, history=[missed]).node_id == 1  # again at once
    blocked = ExecutedStep(PlanStep("push", 1), success=False, note="blocked: boxed in")
    assert RulePlanner().plan(graph, history=[blocked]).node_id == 2


def test_a_success_in_history_is_not_repeated_even_if_still_flagged() -> None:
    graph = graphs.flip_boxes()
    done = ExecutedStep(PlanStep("flip", 2), success=True)
    assert planner_step(graph, [done]) == ("flip", 1)


def test_cabinet_with_all_handles_opened_is_not_reopened() -> None:
    graph = graphs.household()
    for node_id in (5, 3, 11):
        graphs.execute(graph, PlanStep("open", node_id))
    history = [ExecutedStep(PlanStep("open", 10)), ExecutedStep(PlanStep("open", 8))]
    # the agent left the cabinet flagged: nothing left to grasp, so done
    graph.node(6).explored = False
    graph.node(6).obstruction = True
    graph.node(8).explored = graph.node(10).explored = False
    assert RulePlanner().plan(graph, history=history).done


def test_open_without_handles_targets_the_part_itself() -> None:
    graph = graphs.build(
        [
            {"id": 1, "label": "cabinet", "xyz": (1.0, 0.0, 0.4), "obstruction": True},
            {
                "id": 2,
                "label": "door",
                "xyz": (0.8, 0.0, 0.4),
                "parent": 1,
                "relation": Relation.OF,
            },
        ]
    )
    assert planner_step(graph, []) == ("open", 1)


def test_nodes_without_geometry_come_last() -> None:
    graph = graphs.flip_boxes()
    graph.add_node(ObjectNode(id=9, label="box", obstruction=True))
    steps = run_to_done(graph, RulePlanner())
    assert [s.node_id for s in steps] == [2, 1, 9]


def test_collect_task_gathers_small_objects_after_exploring() -> None:
    graph = graphs.lift_cloth()
    graph.add_node(ObjectNode(id=4, label="toy", centroid=(1.0, 0.3, 0.05)), 1, Relation.UNDER)
    graph.add_node(ObjectNode(id=5, label="shoe", centroid=(-1.0, -1.0, 0.05)), 3, Relation.ON)
    context = PlanContext(task="collect")
    steps = run_to_done(graph, RulePlanner(), context)
    assert [(s.skill, s.node_id) for s in steps] == [("lift", 1), ("lift", 2), ("collect", 4)]
    explore_only = graphs.lift_cloth()
    explore_only.add_node(ObjectNode(id=4, label="toy", centroid=(1.0, 0.3, 0.05)))
    assert all(s.skill != "collect" for s in run_to_done(explore_only, RulePlanner()))


def test_done_on_an_empty_room() -> None:
    step = RulePlanner().plan(ObjectGraph())
    assert step.done and step.node_id is None and step.to_dict()["done"] is True


def planner_step(graph: ObjectGraph, history: list[ExecutedStep]) -> tuple[str, object]:
    step = RulePlanner().plan(graph, history=history)
    return step.skill, step.node_id


def test_what_stood_where_the_robot_must_stand_is_pushed_aside() -> None:
    """An open that failed because the chair (pushed before) stands where the robot must
    stand: push the chair, then open again; the chair at most twice, and never what cannot
    be pushed (the shelf) or the target itself."""
    graph = graphs.household()
    pushed = ExecutedStep(PlanStep("push", 5), success=True)
    graphs.execute(graph, PlanStep("push", 5))
    taken = ExecutedStep(
        PlanStep("open", 8), success=False, note="unreachable: ...", blocked_by=(2, 8, 5)
    )
    step = RulePlanner().plan(graph, history=[pushed, taken])
    assert (step.skill, step.node_id) == ("push", 5)
    assert "where the robot must stand" in step.reason
    again = ExecutedStep(PlanStep("push", 5), success=True)
    planner = RulePlanner()
    after = planner.plan(graph, history=[pushed, taken, again])
    assert (after.skill, after.node_id) != ("push", 5)  # back to exploring
    assert not planner.is_spent(graph, graph.node(8), Skill.OPEN, [pushed, taken, again])
    twice = RulePlanner().plan(graph, history=[pushed, taken, again, taken])
    assert (twice.skill, twice.node_id) == ("push", 5)  # a second time
    thrice = RulePlanner().plan(graph, history=[pushed, taken, again, taken, again, taken])
    assert (thrice.skill, thrice.node_id) != ("push", 5)  # no more
    shelf_only = ExecutedStep(PlanStep("open", 8), success=False, blocked_by=(2,))
    assert RulePlanner().plan(graph, history=[pushed, shelf_only]).node_id != 2
