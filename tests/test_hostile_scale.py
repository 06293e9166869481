"""Graphs a long exploration makes (issue 11): `metrics` and `plan` on thousands of nodes.

No timing here (benchmarks/graph_metrics.py measures it); these check that the commands
finish with the right answer where there used to be a RecursionError, and that the rule
planner's one-pass "what waits behind what" agrees with walking up from every candidate.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from hostile_helpers import invoke
from hypothesis import given, settings
from hypothesis import strategies as st

from curiousbot.graph import ObjectGraph, ObjectNode, Relation
from curiousbot.graph.io import save_graph
from curiousbot.planning.affordances import nearest_first, open_targets, part_descendants
from curiousbot.planning.rule import HIDING_RELATIONS, RulePlanner


def flat(count: int, misplaced: int = 0) -> ObjectGraph:
    """`count` objects with distinct labels on the floor, `misplaced` of them inside others."""
    g = ObjectGraph()
    for i in range(count):
        g.add_node(ObjectNode(i + 1, f"object_{i}"))
    for i in range(misplaced):
        g.add_edge(count - i, i + 1, "inside")
    return g


def chain(depth: int, label: str | None = None, obstruction: bool = False) -> ObjectGraph:
    g = ObjectGraph()
    parent = None
    for i in range(1, depth + 1):
        g.add_node(ObjectNode(i, label or f"object_{i}", obstruction=obstruction), parent, "inside")
        parent = i
    return g


def metrics(tmp_path: Path, pred: ObjectGraph, gt: ObjectGraph) -> dict[str, object]:
    pred_file = save_graph(pred, tmp_path / "pred.json")
    gt_file = save_graph(gt, tmp_path / "gt.json")
    outcome = invoke("metrics", "--pred", str(pred_file), "--gt", str(gt_file))
    assert outcome.exit_code == 0, outcome.stderr
    return json.loads(outcome.stdout)


def test_metrics_on_1000_unique_labels(tmp_path) -> None:
    result = metrics(tmp_path, flat(1000, misplaced=7), flat(1000))
    assert result == {
        "edge_edits": 7.0,
        "exact": True,
        "ged": 7.0,
        "node_edits": 0,
        "object_recovery": 1.0,
    }


def test_metrics_on_a_5000_deep_chain(tmp_path) -> None:
    pred = chain(5000)
    pred.set_parent(2500, pred.root_id, "on")  # one link missed: half the chain on the floor
    result = metrics(tmp_path, pred, chain(5000))
    assert result["ged"] == 1 and result["exact"] is True


def test_metrics_on_a_5000_deep_chain_of_one_label_is_a_bounded_upper_bound(tmp_path) -> None:
    pred = chain(5000, "box")
    pred.set_parent(2500, pred.root_id, "on")
    result = metrics(tmp_path, pred, chain(5000, "box"))
    assert result["exact"] is False and 1 <= result["ged"] <= 5  # the true GED is 1


def test_plan_on_a_5000_deep_chain_of_obstructions(tmp_path) -> None:
    path = save_graph(chain(5000, "box", obstruction=True), tmp_path / "g.json")
    outcome = invoke("plan", str(path))
    assert outcome.exit_code == 0, outcome.stderr
    step = json.loads(outcome.stdout)
    assert (step["skill"], step["node_id"]) == ("flip", 1)  # the outermost box first
    assert "4999 obstruction(s) wait behind others" in step["reason"]


def walk_up_hiders(graph: ObjectGraph, node_id: object) -> set[object]:
    """The rule planner's former per-candidate walk, kept here as the reference."""
    hiders: set[object] = set()
    seen: set[tuple[object, bool]] = set()
    stack = [(node_id, False)]
    while stack:
        current, current_hides = stack.pop()
        for parent, relation in graph.parents(current):
            if parent == graph.root_id:
                continue
            hides = relation in HIDING_RELATIONS or (current_hides and relation is Relation.OF)
            if hides:
                hiders.add(parent)
            if (parent, hides) not in seen:
                seen.add((parent, hides))
                stack.append((parent, hides))
    return hiders


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_the_one_pass_agrees_with_walking_up_from_each_candidate(data) -> None:
    g = ObjectGraph()
    count = data.draw(st.integers(1, 25))
    relations = st.sampled_from(list(Relation))
    for i in range(1, count + 1):
        parent = data.draw(st.sampled_from([None, *range(1, i)]))
        g.add_node(ObjectNode(i, "box"), parent, data.draw(relations))
        if i > 2 and data.draw(st.booleans()):
            extra = data.draw(st.integers(1, i - 1))
            if g.relation(extra, i) is None:
                g.add_edge(extra, i, data.draw(relations))
    candidates = set(data.draw(st.sets(st.integers(1, count))))
    expected = {c for c in candidates if walk_up_hiders(g, c) & candidates}
    assert RulePlanner()._blocked(g, candidates) == expected


# -- review of issue 11: chains of parts ----------------------------------------------------


def part_chain(depth: int, labels: tuple[str, str]) -> ObjectGraph:
    """A `depth`-deep chain of parts (`door` of `handle` of `door` ...), all obstructions."""
    g = ObjectGraph()
    parent = None
    for i in range(1, depth + 1):
        g.add_node(ObjectNode(i, labels[i % 2], obstruction=True), parent, "of")
        parent = i
    return g


def test_plan_on_a_5000_deep_chain_of_parts(tmp_path) -> None:
    path = save_graph(part_chain(5000, ("drawer_unit", "drawer")), tmp_path / "g.json")
    outcome = invoke("plan", str(path))
    assert outcome.exit_code == 0, outcome.stderr
    step = json.loads(outcome.stdout)
    assert (step["skill"], step["node_id"]) == ("open", 1)  # no handle: the outermost part


def test_the_rule_planner_reads_each_child_list_a_bounded_number_of_times(monkeypatch) -> None:
    """Linear, not quadratic, in a chain of parts: resolving every door and drawer to its
    handle used to walk all the parts below each of them (53 s on 5000 nodes)."""
    graph = part_chain(2000, ("handle", "door"))
    calls = 0
    children = ObjectGraph.children

    def counted(self: ObjectGraph, node_id: object) -> object:
        nonlocal calls
        calls += 1
        return children(self, node_id)

    monkeypatch.setattr(ObjectGraph, "children", counted)
    step = RulePlanner().plan(graph)
    assert (step.skill, step.node_id) == ("open", 2)  # the handle nearest the top
    assert calls <= 10 * len(graph)  # the walk from every door made about 1,000,000


@settings(max_examples=80, deadline=None)
@given(st.data())
def test_open_targets_agree_with_open_target_node_by_node(data) -> None:
    labels = st.sampled_from(["cabinet", "door", "handle", "drawer_unit", "drawer", "box"])
    relations = st.sampled_from([Relation.OF, Relation.OF, Relation.INSIDE, Relation.ON])
    g = ObjectGraph()
    count = data.draw(st.integers(1, 20))
    for i in range(1, count + 1):
        parent = data.draw(st.sampled_from([None, *range(1, i)]))
        xy = data.draw(st.none() | st.tuples(st.integers(0, 3), st.integers(0, 3)))
        centroid = None if xy is None else np.array([*xy, 0.5], dtype=float)
        node = ObjectNode(
            i, data.draw(labels), centroid=centroid, explored=data.draw(st.booleans())
        )
        g.add_node(node, parent, data.draw(relations))
        if i > 2 and data.draw(st.booleans()):
            extra = data.draw(st.integers(1, i - 1))
            if g.relation(extra, i) is None:
                g.add_edge(extra, i, data.draw(relations))
    skip = set(data.draw(st.sets(st.integers(1, count))))
    robot = data.draw(st.none() | st.tuples(st.floats(-1, 4), st.floats(-1, 4)))
    affordances = RulePlanner().affordances
    ids = [node.id for node in g.non_root_nodes()]
    batch = open_targets(g, ids, affordances, robot, skip=skip)
    assert batch == {i: reference_open_target(g, i, affordances, robot, skip) for i in ids}


def reference_open_target(graph, node_id, affordances, robot_xy_m, skip):
    """The former `open_target`, one walk over the parts per node, as the reference."""
    if affordances.category(graph.node(node_id).label) == "handle":
        return node_id
    handles = [p for p in part_descendants(graph, node_id) if p.label == "handle"]
    usable = [h for h in handles if not h.explored and h.id not in skip]
    if usable:
        return nearest_first(usable, robot_xy_m)[0].id
    return None if handles else node_id
