"""Evaluation metrics of the paper (Table I): Object Recovery and graph edit distance.

Both compare a predicted graph G with the ground truth G_gt, root excluded. Nodes match
only when their labels are equal. The edit costs (DESIGN.md): adding or deleting a node 1,
adding or deleting an edge 1, moving an edge (same child, other parent) 1, and changing
the relation of an edge (same parent and child) 1.

Why our own search rather than `networkx.graph_edit_distance`: networkx has no "move"
operation (a moved edge costs a deletion plus an insertion there) and its search does not
scale past a dozen nodes. Two facts make an exact search cheap here:

1. Matching a same-label pair never costs more than leaving both unmatched, so some
   optimal matching is *maximal* per label: min(|P_l|, |G_l|) pairs for every label l.
   Object Recovery follows directly from the label counts.
2. With the predicted nodes taken in topological order, an edge's cost is known as soon
   as its child is matched (its parents come first), which gives a branch and bound.

At scale (the graphs of a long house exploration: thousands of nodes, dozens of handles
and drawers) the search is bounded (docs/graph-format.md, "Metrics"):

- A first matching comes from a linear assignment per label on the nodes' neighbourhoods
  (the bipartite approximation of GED of Riesen and Bunke, 2009), refined twice with the
  parents' and children's matches; its edit cost is an upper bound and seeds the search.
- Labels with more than `max_exact_duplicates` nodes in either graph keep that matching;
  the branch and bound (an explicit stack: no recursion limit) searches the others and
  stops after `expansion_budget` expansions.
- `exact` is True only when no label was fixed and the search finished: the GED is then
  the minimum. Otherwise it is the cost of the best matching found: an upper bound.
"""

from __future__ import annotations

import logging
from collections import Counter, defaultdict
from collections.abc import Hashable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.sparse import csr_matrix

from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.relation import Relation

log = logging.getLogger(__name__)

MAX_EXACT_DUPLICATES = 8
DEFAULT_EXPANSION_BUDGET = 200_000
MAX_ASSIGNMENT_NODES = 600
"""Labels with more nodes than this (in either graph) are paired by identical
neighbourhoods, then in id order, instead of by a linear assignment (O(n^3))."""
REFINEMENT_ROUNDS = 2
_OUT_WEIGHT = 0.5  # an out-edge is its child's in-edge too: count it half per endpoint


@dataclass(frozen=True)
class GraphComparison:
    """The outcome of comparing a predicted graph with the ground truth."""

    object_recovery: float
    ged: float
    node_edits: int
    edge_edits: float
    matching: dict[NodeId, NodeId] = field(default_factory=dict)  # predicted id -> gt id
    exact: bool = True  # False: `ged` is an upper bound (the cost of the best matching found)
    approximation: str = ""  # why the value is not exact ("" when it is)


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


Image = NodeId | _Deleted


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


class _Problem:
    """What the matching needs of both graphs, computed once."""

    def __init__(self, pred: ObjectGraph, gt: ObjectGraph, move_cost: float) -> None:
        self.pred, self.gt, self.move_cost = pred, gt, move_cost
        self.order = pred.topological_order()[1:]  # parents first, the root left out
        self.pred_parents = {n: pred.parents(n) for n in self.order}
        self.pred_children = {n: pred.children(n) for n in self.order}
        self.pred_label = {n: pred.node(n).label for n in self.order}
        self.deleted = {n: _Deleted(n) for n in self.order}
        self.gt_ids = [node.id for node in gt.non_root_nodes()]
        self.gt_parents = {g: dict(gt.parents(g)) for g in self.gt_ids}
        self.gt_children = {g: gt.children(g) for g in self.gt_ids}
        self.gt_label = {g: gt.node(g).label for g in self.gt_ids}
        self.gt_in_degree = {g: len(parents) for g, parents in self.gt_parents.items()}
        self.gt_total_in_degree = sum(self.gt_in_degree.values())
        self.pred_by_label: dict[str, list[NodeId]] = defaultdict(list)
        for n in self.order:
            self.pred_by_label[self.pred_label[n]].append(n)
        self.gt_by_label: dict[str, list[NodeId]] = defaultdict(list)
        for g in self.gt_ids:
            self.gt_by_label[self.gt_label[g]].append(g)
        pred_counts, gt_counts = _label_counts(pred), _label_counts(gt)
        labels = pred_counts | gt_counts
        self.node_edits = sum(abs(pred_counts[label] - gt_counts[label]) for label in labels)
        self.counts = {label: (pred_counts[label], gt_counts[label]) for label in labels}
        # Unmatched gt nodes cost their in-edges; the cheapest possible set bounds from below.
        self.surplus_bound = 0.0
        for label, ids in self.gt_by_label.items():
            surplus = len(ids) - pred_counts[label]
            if surplus > 0:
                self.surplus_bound += sum(sorted(self.gt_in_degree[g] for g in ids)[:surplus])

    def step_cost(self, node_id: NodeId, image: Image, images: dict[NodeId, Image]) -> float:
        """Cost of the in-edges of `node_id` mapped to `image` (its parents mapped already)."""
        if isinstance(image, _Deleted):
            return float(len(self.pred_parents[node_id]))
        mapped: dict[object, Relation] = {
            images[p]: relation for p, relation in self.pred_parents[node_id]
        }
        return _child_cost(mapped, self.gt_parents[image], self.move_cost)

    def total_cost(self, images: dict[NodeId, Image]) -> float:
        """GED of a complete matching (every predicted node mapped or deleted)."""
        cost = float(self.node_edits)
        matched_in_degree = 0
        for node_id in self.order:
            image = images[node_id]
            cost += self.step_cost(node_id, image, images)
            if not isinstance(image, _Deleted):
                matched_in_degree += self.gt_in_degree[image]
        return cost + self.gt_total_in_degree - matched_in_degree


# -- the approximation: linear assignment per label -------------------------------------


def _pred_features(
    problem: _Problem, node_id: NodeId, images: dict[NodeId, Image] | None
) -> dict[Hashable, float]:
    """A node's neighbourhood as weighted features: in-edges (parent, relation) and
    out-edges (child, relation); neighbours by label, or by their gt image once known."""

    def name(other: NodeId, label: str) -> Hashable:
        if other == problem.pred.root_id:
            return ("root",)
        if images is None:
            return ("label", label)
        image = images.get(other)
        return ("node", image) if image is not None and not isinstance(image, _Deleted) else None

    features: dict[Hashable, float] = {}
    for parent, relation in problem.pred_parents[node_id]:
        key = name(parent, problem.pred_label.get(parent, ""))
        if key is not None:
            features[("in", key, relation)] = 1.0
    for child, relation in problem.pred_children[node_id]:
        key = name(child, problem.pred_label[child])
        if key is not None:
            features[("out", key, relation)] = _OUT_WEIGHT
    return features


def _gt_features(problem: _Problem, node_id: NodeId, by_label: bool) -> dict[Hashable, float]:
    def name(other: NodeId) -> Hashable:
        if other == problem.gt.root_id:
            return ("root",)
        return ("label", problem.gt_label[other]) if by_label else ("node", other)

    features: dict[Hashable, float] = {}
    for parent, relation in problem.gt_parents[node_id].items():
        features[("in", name(parent), relation)] = 1.0
    for child, relation in problem.gt_children[node_id]:
        features[("out", name(child), relation)] = _OUT_WEIGHT
    return features


def _pair_by_assignment(
    pred_features: list[dict[Hashable, float]], gt_features: list[dict[Hashable, float]]
) -> list[tuple[int, int]]:
    """Index pairs minimising the summed weighted symmetric difference of the features."""
    vocabulary: dict[Hashable, int] = {}
    weights: list[float] = []
    for features in (*pred_features, *gt_features):
        for key, weight in features.items():
            if key not in vocabulary:
                vocabulary[key] = len(vocabulary)
                weights.append(weight)

    def matrix(rows: list[dict[Hashable, float]]) -> csr_matrix:
        indptr, indices = [0], list[int]()
        for features in rows:
            indices.extend(vocabulary[key] for key in features)
            indptr.append(len(indices))
        values = np.ones(len(indices))
        return csr_matrix((values, indices, indptr), shape=(len(rows), max(len(vocabulary), 1)))

    a, b = matrix(pred_features), matrix(gt_features)
    w = np.asarray(weights if weights else [0.0])
    shared = np.asarray((a.multiply(w[None, :]) @ b.T).todense())
    own_a = np.asarray(a @ w).reshape(-1, 1)
    own_b = np.asarray(b @ w).reshape(1, -1)
    rows, cols = linear_sum_assignment(own_a + own_b - 2.0 * shared)
    return list(zip(rows.tolist(), cols.tolist(), strict=True))


def _pair_by_neighbourhood(
    pred_features: list[dict[Hashable, float]], gt_features: list[dict[Hashable, float]]
) -> list[tuple[int, int]]:
    """For very large labels: identical neighbourhoods first, then the rest in id order."""
    waiting: dict[frozenset[Hashable], list[int]] = defaultdict(list)
    for j, features in enumerate(gt_features):
        waiting[frozenset(features)].append(j)
    for same in waiting.values():
        same.reverse()
    pairs, left = [], []
    for i, features in enumerate(pred_features):
        queue = waiting.get(frozenset(features))
        if queue:
            pairs.append((i, queue.pop()))
        else:
            left.append(i)
    free = sorted(j for queue in waiting.values() for j in queue)
    pairs.extend(zip(left, free, strict=False))
    return pairs


def _assignment_matching(problem: _Problem) -> dict[NodeId, Image]:
    """A maximal matching per label from neighbourhood similarity: by labels first, then
    `REFINEMENT_ROUNDS` times by the neighbours' matches."""
    images: dict[NodeId, Image] | None = None
    for _ in range(REFINEMENT_ROUNDS + 1):
        new: dict[NodeId, Image] = {problem.pred.root_id: problem.gt.root_id}
        for label, pred_ids in problem.pred_by_label.items():
            gt_ids = problem.gt_by_label.get(label, [])
            if len(pred_ids) == 1 and len(gt_ids) == 1:
                pairs = [(0, 0)]
            elif gt_ids:
                pred_features = [_pred_features(problem, n, images) for n in pred_ids]
                gt_features = [_gt_features(problem, g, images is None) for g in gt_ids]
                pair = (
                    _pair_by_assignment
                    if max(len(pred_ids), len(gt_ids)) <= MAX_ASSIGNMENT_NODES
                    else _pair_by_neighbourhood
                )
                pairs = pair(pred_features, gt_features)
            else:
                pairs = []
            for i, j in pairs:
                new[pred_ids[i]] = gt_ids[j]
            for n in pred_ids:
                new.setdefault(n, problem.deleted[n])
        if new == images:
            break
        images = new
    assert images is not None
    return images


def _propagated_matching(problem: _Problem, suggestion: dict[NodeId, Image]) -> dict[NodeId, Image]:
    """Top-down matching: in topological order, a node takes the unused gt node of its
    label whose in-edges are exactly its own under the matches so far (a chain or a tree
    that only lists its nodes in another order comes out whole); nodes left over take
    their `suggestion` if free, else the first free gt node of their label."""
    index: dict[tuple[str, frozenset[tuple[Hashable, Relation]]], list[NodeId]] = defaultdict(list)
    for g in reversed(problem.gt_ids):
        key = frozenset(problem.gt_parents[g].items())
        index[(problem.gt_label[g], key)].append(g)
    images: dict[NodeId, Image] = {problem.pred.root_id: problem.gt.root_id}
    used: set[NodeId] = set()
    pending: list[NodeId] = []
    for node_id in problem.order:
        parents = []
        for parent, relation in problem.pred_parents[node_id]:
            parents.append((images.get(parent), relation))  # None: not matched (yet)
        queue = index.get((problem.pred_label[node_id], frozenset(parents)), [])
        while queue and queue[-1] in used:
            queue.pop()
        if queue and all(parent is not None for parent, _ in parents):
            chosen = queue.pop()
            images[node_id] = chosen
            used.add(chosen)
        else:
            pending.append(node_id)  # its children cannot match exactly either
    for node_id in pending:
        hint = suggestion.get(node_id)
        if hint is not None and not isinstance(hint, _Deleted) and hint not in used:
            images[node_id] = hint
            used.add(hint)
    free = {
        label: [g for g in reversed(ids) if g not in used]
        for label, ids in problem.gt_by_label.items()
    }
    for node_id in pending:
        if node_id in images:
            continue
        queue = free.get(problem.pred_label[node_id], [])
        while queue and queue[-1] in used:
            queue.pop()
        if queue:
            chosen = queue.pop()
            images[node_id] = chosen
            used.add(chosen)
        else:
            images[node_id] = problem.deleted[node_id]
    return images


def _approximate_matching(problem: _Problem) -> dict[NodeId, Image]:
    """The cheaper of the assignment matching and its top-down propagation."""
    assigned = _assignment_matching(problem)
    propagated = _propagated_matching(problem, assigned)
    if problem.total_cost(propagated) < problem.total_cost(assigned):
        return propagated
    return assigned


# -- the exact search: branch and bound with an explicit stack ------------------------


class _Search:
    """Depth-first branch and bound over the predicted nodes in topological order."""

    def __init__(
        self, problem: _Problem, fixed: dict[NodeId, Image], best: dict[NodeId, Image]
    ) -> None:
        self.problem, self.fixed = problem, fixed
        self.best_images = dict(best)
        self.best_cost = problem.total_cost(best)
        self.images: dict[NodeId, Image] = {problem.pred.root_id: problem.gt.root_id}
        self.used: set[NodeId] = set()
        self.matched_in_degree = 0
        self.deletions_left = {
            label: max(0, pred - gt) for label, (pred, gt) in problem.counts.items()
        }
        self.lower = problem.node_edits + problem.surplus_bound
        self.expansions = 0
        self._signatures: dict[tuple[str, NodeId], Counter[tuple[int, str, Relation]]] = {}

    def _signature(self, side: str, node_id: NodeId) -> Counter[tuple[int, str, Relation]]:
        key = (side, node_id)
        if key not in self._signatures:
            graph = self.problem.pred if side == "pred" else self.problem.gt
            self._signatures[key] = _child_signature(graph, node_id)
        return self._signatures[key]

    def _options(self, node_id: NodeId) -> list[tuple[float, Image]]:
        """(step cost, image) choices for a node, cheapest first; ties: similar children."""
        if node_id in self.fixed:
            image = self.fixed[node_id]
            return [(self.problem.step_cost(node_id, image, self.images), image)]
        label = self.problem.pred_label[node_id]
        ranked: list[tuple[float, int, int, Image]] = []
        mine = self._signature("pred", node_id)
        for order, g in enumerate(self.problem.gt_by_label.get(label, [])):
            if g not in self.used:
                theirs = self._signature("gt", g)
                unlike = sum((mine - theirs).values()) + sum((theirs - mine).values())
                cost = self.problem.step_cost(node_id, g, self.images)
                ranked.append((cost, unlike, order, g))
        if self.deletions_left.get(label, 0) > 0:
            deleted = self.problem.deleted[node_id]
            ranked.append((float(len(self.problem.pred_parents[node_id])), 0, len(ranked), deleted))
        ranked.sort(key=lambda item: (item[0], item[1], item[2]))
        return [(cost, image) for cost, _, _, image in ranked]

    def _apply(self, node_id: NodeId, image: Image) -> None:
        self.images[node_id] = image
        if isinstance(image, _Deleted):
            self.deletions_left[self.problem.pred_label[node_id]] -= 1
        else:
            self.used.add(image)
            self.matched_in_degree += self.problem.gt_in_degree[image]

    def _undo(self, node_id: NodeId, image: Image) -> None:
        del self.images[node_id]
        if isinstance(image, _Deleted):
            self.deletions_left[self.problem.pred_label[node_id]] += 1
        else:
            self.used.discard(image)
            self.matched_in_degree -= self.problem.gt_in_degree[image]

    def run(self, budget: int) -> bool:
        """Search until done (True) or until `budget` expansions are spent (False)."""
        order = self.problem.order
        if not order:
            return True
        # One frame per depth: [options, next option, applied image or None, cost so far].
        stack: list[list[object]] = [[self._options(order[0]), 0, None, 0.0]]
        finished = True
        while stack:
            frame = stack[-1]
            depth = len(stack) - 1
            options: list[tuple[float, Image]] = frame[0]  # type: ignore[assignment]
            position: int = frame[1]  # type: ignore[assignment]
            if frame[2] is not None:
                self._undo(order[depth], frame[2])  # type: ignore[arg-type]
                frame[2] = None
            if not finished or position == len(options):
                stack.pop()
                continue
            step, image = options[position]
            frame[1] = position + 1
            cost = frame[3] + step  # type: ignore[operator]
            if cost + self.lower >= self.best_cost:
                frame[1] = len(options)  # sorted: the other options cost no less
                continue
            self._apply(order[depth], image)
            frame[2] = image
            if depth + 1 == len(order):
                unmatched = self.problem.gt_total_in_degree - self.matched_in_degree
                total = cost + self.problem.node_edits + unmatched
                if total < self.best_cost:
                    self.best_cost, self.best_images = total, dict(self.images)
                continue
            self.expansions += 1
            if self.expansions > budget:
                finished = False
                continue
            stack.append([self._options(order[depth + 1]), 0, None, cost])
        return finished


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
    nodes of an over-represented label keep the linear-assignment matching (see the
    module docstring) and the search stops at the budget: the GED returned is then an
    upper bound, `exact` is False, `approximation` says why and a warning is logged.
    `move_cost=2` disables moves (a move then costs a deletion plus an insertion), which
    is the cost model `networkx.graph_edit_distance` can express.
    """
    problem = _Problem(pred, gt, move_cost)
    approximate = _approximate_matching(problem)
    fixed_labels = sorted(
        label for label, counts in problem.counts.items() if max(counts) > max_exact_duplicates
    )
    fixed_set = set(fixed_labels)
    fixed = {n: approximate[n] for n in problem.order if problem.pred_label[n] in fixed_set}
    search = _Search(problem, fixed, approximate)
    finished = search.run(expansion_budget)
    reasons = []
    if fixed_labels:
        shown = ", ".join(fixed_labels[:5]) + (" ..." if len(fixed_labels) > 5 else "")
        reasons.append(
            f"labels over {max_exact_duplicates} duplicates matched by assignment ({shown})"
        )
    if not finished:
        reasons.append(f"search stopped after {expansion_budget} expansions")
    if search.best_cost <= search.lower:
        reasons = []  # the matching found meets the lower bound: it is the minimum
    approximation = "; ".join(reasons)
    if approximation:
        log.warning("GED is an upper bound, not the minimum: %s", approximation)
    matching = {
        p: g
        for p, g in search.best_images.items()
        if p != pred.root_id and not isinstance(g, _Deleted)
    }
    return GraphComparison(
        object_recovery=object_recovery(pred, gt),
        ged=search.best_cost,
        node_edits=problem.node_edits,
        edge_edits=search.best_cost - problem.node_edits,
        matching=matching,  # type: ignore[arg-type]
        exact=not approximation,
        approximation=approximation,
    )


def graph_edit_distance(pred: ObjectGraph, gt: ObjectGraph, *, move_cost: float = 1.0) -> float:
    """Fewest edits turning `pred` into `gt` (see `compare_graphs`)."""
    return compare_graphs(pred, gt, move_cost=move_cost).ged
