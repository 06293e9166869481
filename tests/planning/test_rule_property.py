"""Laws of the rule planner on random graphs: valid steps, termination, nothing left."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from curiousbot import categories
from curiousbot.graph import ObjectGraph, ObjectNode, Relation
from curiousbot.planning import Affordances, PlanContext, RulePlanner, parse_reply, validate_step
from curiousbot.planning.affordances import part_descendants

from . import graphs

LABELS = [*categories.ALL_LABELS, "cupboard", "towel", "mystery_thing"]


@st.composite
def random_graphs(draw) -> ObjectGraph:
    graph = ObjectGraph()
    count = draw(st.integers(0, 14))
    for node_id in range(1, count + 1):
        parent = draw(st.sampled_from([None, *range(1, node_id)]))
        relation = draw(st.sampled_from(list(Relation)))
        xyz = draw(st.one_of(st.none(), st.tuples(*[st.floats(-3, 3)] * 3)))
        node = ObjectNode(
            id=node_id,
            label=draw(st.sampled_from(LABELS)),
            centroid=xyz,
            obstruction=draw(st.booleans()),
            explored=draw(st.booleans()),
        )
        graph.add_node(node, parent, relation)
    return graph


@settings(max_examples=150, deadline=None)
@given(random_graphs(), st.sampled_from(["explore", "collect"]))
def test_rule_planner_steps_are_valid_and_it_terminates(graph: ObjectGraph, task: str) -> None:
    planner, affordances = RulePlanner(), Affordances()
    context = PlanContext(robot_xy_m=(0.5, -0.5), task=task)  # type: ignore[arg-type]
    history = []
    for _ in range(len(graph) + 1):
        step = planner.plan(graph, None, history, context)
        if step.done:
            break
        reply = parse_reply(f'{{"skill": "{step.skill}", "node_id": {step.node_id}}}')
        assert validate_step(graph, reply, affordances) == (step.skill, step.node_id)
        assert not graph.node(step.node_id).explored
        history.append(graphs.execute(graph, step))
    else:
        raise AssertionError("the rule planner did not finish")
    for node in graph.non_root_nodes():  # nothing actionable is left behind
        skill = affordances.skill_for(node.label)
        if node.obstruction and not node.explored and skill not in (None, "collect"):
            handles = [p for p in part_descendants(graph, node.id) if p.label == "handle"]
            assert skill == "open" and handles and all(h.explored for h in handles)
