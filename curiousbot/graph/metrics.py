"""Evaluation metrics of the paper (Table I): Object Recovery and graph edit distance.

Both compare a predicted graph G with the ground truth G_gt, root excluded. Nodes match
only when their labels are equal. The edit costs (docs/graph-format.md): adding or deleting
a node 1, adding or deleting an edge 1, moving an edge (same child, other parent) 1, and
changing the relation of an edge (same parent and child) 1.

Why our own search rather than `networkx.graph_edit_distance`: networkx has no "move"
operation (a moved edge costs a deletion plus an insertion there) and its search does not
scale past a dozen nodes. Two facts make an exact search cheap here:

1. Matching a same-label pair never costs more than leaving both unmatched, so some
   optimal matching is *maximal* per label: min(|P_l|, |G_l|) pairs for every label l.
   Object Recovery follows directly from the label counts.
2. With the predicted nodes taken in topological order, an edge's cost is known as soon
   as its child is matched (its parents come first), which gives a branch and bound.
"""

from __future__ import annotations

import logging
from collections import Counter, defaultdict
from dataclasses import dataclass, field

from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.relation import Relation

log = logging.getLogger(__name__)

MAX_EXACT_DUPLICATES = 8
DEFAULT_EXPANSION_BUDGET = 200_000


@dataclass(frozen=True)
class GraphComparison:
    """The outcome of comparing a predicted graph with the ground truth."""

    object_recovery: float
    ged: float
    node_edits: int
    edge_edits: float
    matching: dict[NodeId, NodeId] = field(default_factory=dict)  # predicted id -> gt id
    exact: bool = True  # False when the search fell back to an upper bound


def _label_counts(graph: ObjectGraph) -> Counter[str]:
    return Counter(node.label for node in graph.non_root_nodes())


def object_recovery(pred: ObjectGraph, gt: ObjectGraph) -> float:
    """|V_gt ∩ V| / |V_gt| over non-root nodes, intersecting by label (multiset)."""
    gt_counts = _label_counts(gt)
    total = sum(gt_counts.values())
    if total == 0:
        return 1.0
    pred_counts = _label_counts(pred)
    recovered = sum(min(count, pred_counts[label]) for label, count in gt_counts.items())
    return recovered / total


class _Deleted:
    """Stand-in image of a deleted predicted node: equal to nothing in the gt graph."""

    __slots__ = ("node_id",)

    def __init__(self, node_id: NodeId) -> None:
        self.node_id = node_id


def _child_cost(
    pred_parents: dict[object, Relation],
    gt_parents: dict[NodeId, Relation],
    move_cost: float,
) -> float:
    """Edits that turn one child's in-edges (parents mapped to gt ids) into the gt ones."""
    cost = 0.0
    for parent, relation in pred_parents.items():
        if parent in gt_parents and gt_parents[parent] != relation:
            cost += 1.0  # same parent, other relation
    pred_only = sum(1 for parent in pred_parents if parent not in gt_parents)
    gt_only = sum(1 for parent in gt_parents if parent not in pred_parents)
    moves = min(pred_only, gt_only)
    return cost + moves * min(move_cost, 2.0) + abs(pred_only - gt_only)


def _child_signature(graph: ObjectGraph, node_id: NodeId) -> Counter[tuple[int, str, Relation]]:
    """Labels and relations of the children and grandchildren, for candidate ordering."""
    signature: Counter[tuple[int, str, Relation]] = Counter()
    for child, relation in graph.children(node_id):
        signature[(1, graph.node(child).label, relation)] += 1
        for grandchild, relation2 in graph.children(child):
            signature[(2, graph.node(grandchild).label, relation2)] += 1
    return signature


def _depth_first_topological_order(graph: ObjectGraph) -> list[NodeId]:
    """Non-root nodes, each after all its parents, children right after their parent.

    Kahn's algorithm with a stack: matching a child right after its parent lets the
    branch and bound see the cost of a wrong parent match early.
    """
    waiting = {node.id: len(graph.parents(node.id)) for node in graph}
    stack = [graph.root_id]
    order: list[NodeId] = []
    while stack:
        node_id = stack.pop()
        if node_id != graph.root_id:
            order.append(node_id)
        for child, _ in reversed(graph.children(node_id)):
            waiting[child] -= 1
            if waiting[child] == 0:
                stack.append(child)
    return order


def compare_graphs(
    pred: ObjectGraph,
    gt: ObjectGraph,
    *,
    move_cost: float = 1.0,
    max_exact_duplicates: int = MAX_EXACT_DUPLICATES,
    expansion_budget: int = DEFAULT_EXPANSION_BUDGET,
) -> GraphComparison:
    """Object Recovery and GED with the node matching that minimises the edits.

    Exact when every label occurs at most `max_exact_duplicates` times in each graph and
    the branch and bound finishes within `expansion_budget` expansions. Beyond that, the
    predicted nodes of an over-represented label are matched greedily (each to the gt node
    that is cheapest given the matches so far) and the search stops at the budget: the
    GED returned is then an upper bound, `exact` is False and a warning is logged.
    `move_cost=2` disables moves (a move then costs a deletion plus an insertion), which
    is the cost model `networkx.graph_edit_distance` can express.
    """
    pred_counts, gt_counts = _label_counts(pred), _label_counts(gt)
    node_edits = sum(
        abs(pred_counts[label] - gt_counts[label]) for label in pred_counts | gt_counts
    )
    greedy_labels = {
        label
        for label in pred_counts | gt_counts
        if max(pred_counts[label], gt_counts[label]) > max_exact_duplicates
    }

    pred_order = _depth_first_topological_order(pred)
    pred_parents = {n: pred.parents(n) for n in pred_order}
    gt_parents = {node.id: dict(gt.parents(node.id)) for node in gt.non_root_nodes()}
    gt_by_label: dict[str, list[NodeId]] = defaultdict(list)
    for node in gt.non_root_nodes():
        gt_by_label[node.label].append(node.id)
    pred_label = {n: pred.node(n).label for n in pred_order}
    # Tie-break between equally cheap candidates: prefer the gt node whose children look
    # like the predicted node's (same labels and relations), so the first leaf is good.
    pred_kids = {n: _child_signature(pred, n) for n in pred_order}
    gt_kids = {g: _child_signature(gt, g) for g in gt_parents}

    # Unmatched gt nodes cost their in-edges; the cheapest possible set bounds from below.
    gt_in_degree = {g: len(parents) for g, parents in gt_parents.items()}
    surplus_bound = 0.0
    for label, ids in gt_by_label.items():
        surplus = len(ids) - pred_counts[label]
        if surplus > 0:
            surplus_bound += sum(sorted(gt_in_degree[g] for g in ids)[:surplus])

    deletions_left = {label: max(0, pred_counts[label] - gt_counts[label]) for label in pred_counts}
    mapping: dict[NodeId, object] = {pred.root_id: gt.root_id}
    used: set[NodeId] = set()
    best_cost = float("inf")
    best_mapping: dict[NodeId, object] = {}
    expansions = 0
    exact = not greedy_labels

    def cost_of(index: int, image: object) -> float:
        node_id = pred_order[index]
        if isinstance(image, _Deleted):
            return float(len(pred_parents[node_id]))
        mapped = {mapping[p]: rel for p, rel in pred_parents[node_id]}
        return _child_cost(mapped, gt_parents[image], move_cost)  # type: ignore[index]

    def finish(accumulated: float) -> float:
        unmatched = [g for g in gt_parents if g not in used]
        return accumulated + sum(gt_in_degree[g] for g in unmatched)

    def search(index: int, accumulated: float) -> None:
        nonlocal best_cost, best_mapping, expansions, exact
        if accumulated + node_edits + surplus_bound >= best_cost:
            return
        if index == len(pred_order):
            total = finish(accumulated) + node_edits
            if total < best_cost:
                best_cost, best_mapping = total, dict(mapping)
            return
        expansions += 1
        if expansions > expansion_budget and best_cost < float("inf"):
            exact = False
            return
        node_id = pred_order[index]
        label = pred_label[node_id]
        options: list[tuple[float, int, int, object]] = []
        for order, g in enumerate(gt_by_label.get(label, [])):
            if g not in used:
                unlike = sum((pred_kids[node_id] - gt_kids[g]).values())
                unlike += sum((gt_kids[g] - pred_kids[node_id]).values())
                options.append((cost_of(index, g), unlike, order, g))
        if deletions_left.get(label, 0) > 0:
            deleted = _Deleted(node_id)
            options.append((cost_of(index, deleted), 0, len(options), deleted))
        options.sort(key=lambda item: (item[0], item[1], item[2]))
        if label in greedy_labels:
            options = options[:1]
        for step_cost, _, _, image in options:
            mapping[node_id] = image
            if isinstance(image, _Deleted):
                deletions_left[label] -= 1
            else:
                used.add(image)  # type: ignore[arg-type]
            search(index + 1, accumulated + step_cost)
            if isinstance(image, _Deleted):
                deletions_left[label] += 1
            else:
                used.discard(image)  # type: ignore[arg-type]
            del mapping[node_id]

    search(0, 0.0)
    if not exact:
        log.warning(
            "GED search was not exhaustive (labels over %d duplicates: %s; %d expansions): "
            "the value is an upper bound",
            max_exact_duplicates,
            sorted(greedy_labels),
            expansions,
        )
    matching = {
        p: g for p, g in best_mapping.items() if p != pred.root_id and not isinstance(g, _Deleted)
    }
    return GraphComparison(
        object_recovery=object_recovery(pred, gt),
        ged=best_cost,
        node_edits=node_edits,
        edge_edits=best_cost - node_edits,
        matching=matching,  # type: ignore[arg-type]
        exact=exact,
    )


def graph_edit_distance(pred: ObjectGraph, gt: ObjectGraph, *, move_cost: float = 1.0) -> float:
    """Fewest edits turning `pred` into `gt` (see `compare_graphs`)."""
    return compare_graphs(pred, gt, move_cost=move_cost).ged
