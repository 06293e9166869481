"""Property tests of the metrics: GED against a brute-force oracle and networkx.

networkx's `graph_edit_distance` is exact in intent but known to miss the optimum in some
corner cases (networkx issue #8099), so it serves as an upper bound that we must match
on nearly every pair; the brute-force oracle below must be matched on every pair.
"""

import itertools
from collections import defaultdict

import networkx as nx
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from curiousbot.graph import ObjectGraph, ObjectNode, Relation
from curiousbot.graph.metrics import compare_graphs, graph_edit_distance

LABELS = ["cabinet", "handle", "toy"]
RELATIONS = [Relation.ON, Relation.OF, Relation.INSIDE]


def build_random_graph(choose, count: int) -> ObjectGraph:
    """Random rooted DAG: each node picks an earlier node (or the root), maybe a second."""
    graph = ObjectGraph()
    ids: list = [graph.root_id]
    for index in range(count):
        node_id = index + 1
        graph.add_node(
            ObjectNode(node_id, choose(LABELS)), parent=choose(ids), relation=choose(RELATIONS)
        )
        if len(ids) > 1 and choose([True, False]):
            extra = choose(ids[1:])
            if graph.relation(extra, node_id) is None:
                graph.add_edge(extra, node_id, choose(RELATIONS))
        ids.append(node_id)
    return graph


@st.composite
def small_graphs(draw, max_nodes: int = 4) -> ObjectGraph:
    count = draw(st.integers(min_value=0, max_value=max_nodes))
    return build_random_graph(lambda items: draw(st.sampled_from(items)), count)


def brute_force_ged(pred: ObjectGraph, gt: ObjectGraph, move_cost: float = 1.0) -> float:
    """Minimum over every label-consistent partial injective matching (maximal or not)."""
    pred_ids = [n.id for n in pred.non_root_nodes()]
    gt_ids = [n.id for n in gt.non_root_nodes()]
    pred_edges = {(e.parent, e.child): e.relation for e in pred.edges()}
    gt_edges = {(e.parent, e.child): e.relation for e in gt.edges()}
    best = float("inf")
    options = [
        [None] + [g for g in gt_ids if gt.node(g).label == pred.node(p).label] for p in pred_ids
    ]
    for choice in itertools.product(*options):
        images = [g for g in choice if g is not None]
        if len(images) != len(set(images)):
            continue
        mapping = {pred.root_id: gt.root_id, **dict(zip(pred_ids, choice, strict=True))}
        cost = choice.count(None) + len(gt_ids) - len(images)
        # Map predicted edges; edges touching a deleted node get unique parent tokens.
        incoming_pred: dict = defaultdict(dict)
        for (parent, child), relation in pred_edges.items():
            if mapping[child] is None:
                cost += 1  # the edge of a deleted child is deleted
                continue
            image = mapping[parent] if mapping[parent] is not None else ("deleted", parent)
            incoming_pred[mapping[child]][image] = relation
        incoming_gt: dict = defaultdict(dict)
        for (parent, child), relation in gt_edges.items():
            incoming_gt[child][parent] = relation
        for child in set(incoming_pred) | set(incoming_gt):
            a, b = incoming_pred.get(child, {}), incoming_gt.get(child, {})
            cost += sum(1 for p in a if p in b and a[p] != b[p])
            only_a = sum(1 for p in a if p not in b)
            only_b = sum(1 for p in b if p not in a)
            moves = min(only_a, only_b)
            cost += moves * min(move_cost, 2) + abs(only_a - only_b)
        best = min(best, cost)
    return best


def networkx_ged(pred: ObjectGraph, gt: ObjectGraph) -> float:
    """networkx's GED with our costs and no moves; nodes match by label only."""
    return nx.graph_edit_distance(
        pred.to_networkx(),
        gt.to_networkx(),
        node_subst_cost=lambda a, b: 0.0 if a["label"] == b["label"] else 1e6,
        node_del_cost=lambda a: 1.0,
        node_ins_cost=lambda a: 1.0,
        edge_subst_cost=lambda a, b: 0.0 if a["relation"] == b["relation"] else 1.0,
        edge_del_cost=lambda a: 1.0,
        edge_ins_cost=lambda a: 1.0,
        roots=(pred.root_id, gt.root_id),
    )


@settings(max_examples=80, deadline=None)
@given(small_graphs(), small_graphs(), st.sampled_from([1.0, 2.0]))
def test_ged_equals_brute_force(pred: ObjectGraph, gt: ObjectGraph, move_cost: float) -> None:
    assert graph_edit_distance(pred, gt, move_cost=move_cost) == brute_force_ged(
        pred, gt, move_cost
    )


def test_ged_without_moves_matches_networkx() -> None:
    rng = np.random.default_rng(7)

    def choose(items):
        return items[rng.integers(len(items))]

    pairs, equal = 120, 0
    for _ in range(pairs):
        pred = build_random_graph(choose, int(rng.integers(0, 5)))
        gt = build_random_graph(choose, int(rng.integers(0, 5)))
        ours, theirs = graph_edit_distance(pred, gt, move_cost=2.0), networkx_ged(pred, gt)
        assert ours <= theirs, (pred, gt)
        if ours == theirs:
            equal += 1
        else:  # networkx missed the optimum: the oracle must side with us
            assert ours == brute_force_ged(pred, gt, 2.0), (pred, gt)
    assert equal >= 0.9 * pairs


@settings(max_examples=60, deadline=None)
@given(small_graphs(max_nodes=5), small_graphs(max_nodes=5))
def test_ged_is_symmetric_and_moves_help(a: ObjectGraph, b: ObjectGraph) -> None:
    assert graph_edit_distance(a, b) == graph_edit_distance(b, a)
    assert graph_edit_distance(a, a) == 0
    with_moves, without = graph_edit_distance(a, b), graph_edit_distance(a, b, move_cost=2.0)
    assert without / 2 <= with_moves <= without
    assert compare_graphs(a, b).exact


@settings(max_examples=40, deadline=None)
@given(small_graphs(), small_graphs(), small_graphs())
def test_ged_triangle_inequality(a: ObjectGraph, b: ObjectGraph, c: ObjectGraph) -> None:
    assert graph_edit_distance(a, c) <= graph_edit_distance(a, b) + graph_edit_distance(b, c)
