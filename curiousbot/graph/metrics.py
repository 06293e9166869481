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

At scale (the graphs of a long house exploration: thousands of nodes, hundreds of handles
and drawers) the search is bounded (docs/graph-format.md, "At scale"):

- A first matching comes from a linear assignment per label on the nodes' neighborhoods
  (the bipartite approximation of GED of Riesen and Bunke, 2009), refined once with the
  parents' matches, then top-down: a node takes the true node whose in-edges are exactly
  its own under the matches so far. Its edit cost is an upper bound and seeds the search.
- Nodes of labels with more than `max_exact_duplicates` nodes in either graph take one
  option only (the cheapest among their first match and the same-label children of
  their parents' matches); the branch and bound (an explicit stack: no recursion limit)
  searches the others and stops after `expansion_budget` expansions.
- `exact` is True when no label was approximated and the search finished, or when the
  matching found meets the lower bound: the GED is then the minimum. Otherwise it is the
  cost of the best matching found: an upper bound, and `approximation` says why.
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
APPROXIMATE_EXPANSION_BUDGET = 20_000
"""Where some label is approximated the result cannot be proven minimal anyway; the search
then only improves the approximation and stops after this many expansions."""
MAX_ASSIGNMENT_NODES = 600
"""Labels with more nodes than this (in either graph) are paired by identical
neighborhoods, then in id order, instead of by a linear assignment (O(n^3))."""
REFINEMENT_ROUNDS = 1
MAX_GREEDY_CANDIDATES = 32
"""An approximate-label node considers the same-label children of its parents' matches
only where there are at most this many (else just its assignment match)."""
MAX_FEATURE_UNITS = 32
"""A neighborhood count (children or grandchildren of one label and relation) counts up
to this many in the assignment's features: a node of a dense graph with thousands of
alike grandchildren would otherwise make thousands of features (minutes on a lattice of
3,600 boxes), and beyond it the assignment treats such counts as equal."""
_DENSE_PAIRS = 400  # below this many pairs a plain double loop beats building sparse matrices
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
    return Counter(label for node_id, label in graph.labels().items() if node_id != graph.root_id)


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
        self.pred_label = {n: pred.node(n).label for n in self.order}
        self.deleted = {n: _Deleted(n) for n in self.order}
        self.gt_ids = [node.id for node in gt.non_root_nodes()]
        self.gt_parents = {g: dict(gt.parents(g)) for g in self.gt_ids}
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


ChildCounts = dict[NodeId, Counter[tuple[str, Relation]]]


def _child_counts(graph: ObjectGraph) -> ChildCounts:
    """Per node, its children counted by (label, relation): one pass over the edges."""
    counts: ChildCounts = {node.id: Counter() for node in graph}
    for edge in graph.edges():
        counts[edge.parent][(graph.node(edge.child).label, edge.relation)] += 1
    return counts


def _neighborhood(
    parents: Counter[tuple[Hashable, Relation]],
    children: Counter[tuple[str, Relation]],
    grandchildren: Counter[tuple[str, Relation]],
) -> dict[Hashable, float]:
    """Weighted indicator features of a node's neighborhood. Counts (up to
    `MAX_FEATURE_UNITS`) become one feature per unit (`(..., 1)`, `(..., 2)`, ...), so that
    the weighted symmetric difference of two feature sets is the weighted L1 distance of
    the counts."""
    features: dict[Hashable, float] = {}
    for kind, items, weight in (
        ("in", parents, 1.0),
        ("out", children, _OUT_WEIGHT),
        ("out2", grandchildren, _OUT_WEIGHT / 2),
    ):
        for item, count in items.items():
            for unit in range(1, min(count, MAX_FEATURE_UNITS) + 1):
                features[(kind, item, unit)] = weight
    return features


def _features(
    graph: ObjectGraph,
    node_id: NodeId,
    label_of: dict[NodeId, str],
    parent_name: dict[NodeId, Hashable] | None,
    child_counts: ChildCounts,
) -> dict[Hashable, float]:
    """The neighborhood of a node; parents by label, or by `parent_name` (their match).
    Grandchildren are summed from the children's counts: O(degree), not O(degree^2)."""

    def name(parent: NodeId) -> Hashable:
        if parent == graph.root_id:
            return ("root",)
        if parent_name is None:
            return ("label", label_of[parent])
        return parent_name.get(parent, ("unmatched", parent))

    grandchildren: Counter[tuple[str, Relation]] = Counter()
    for child, _ in graph.children(node_id):
        grandchildren.update(child_counts[child])
    return _neighborhood(
        Counter((name(parent), relation) for parent, relation in graph.parents(node_id)),
        child_counts[node_id],
        grandchildren,
    )


def _pair_by_assignment(
    pred_features: list[dict[Hashable, float]], gt_features: list[dict[Hashable, float]]
) -> list[tuple[int, int]]:
    """Index pairs minimising the summed weighted symmetric difference of the features."""
    if len(pred_features) * len(gt_features) <= _DENSE_PAIRS:
        cost = np.array(
            [
                [
                    sum(w for key, w in a.items() if key not in b)
                    + sum(w for key, w in b.items() if key not in a)
                    for b in gt_features
                ]
                for a in pred_features
            ]
        )
        rows, cols = linear_sum_assignment(cost)
        return list(zip(rows.tolist(), cols.tolist(), strict=True))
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


def _pair_by_neighborhood(
    pred_features: list[dict[Hashable, float]], gt_features: list[dict[Hashable, float]]
) -> list[tuple[int, int]]:
    """For very large labels: identical neighborhoods first, then the rest in id order."""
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
    """A maximal matching per label from neighborhood similarity: by the labels around
    the nodes first, then `REFINEMENT_ROUNDS` times by the parents' matches."""
    pred, gt = problem.pred, problem.gt
    pred_counts, gt_counts = _child_counts(pred), _child_counts(gt)
    images: dict[NodeId, Image] | None = None
    for _ in range(REFINEMENT_ROUNDS + 1):
        pred_names: dict[NodeId, Hashable] | None = None
        gt_names: dict[NodeId, Hashable] | None = None
        if images is not None:
            pred_names = {n: ("node", g) for n, g in images.items() if not isinstance(g, _Deleted)}
            gt_names = {g: ("node", g) for g in problem.gt_ids}
        new: dict[NodeId, Image] = {pred.root_id: gt.root_id}
        for label, pred_ids in problem.pred_by_label.items():
            gt_ids = problem.gt_by_label.get(label, [])
            if len(pred_ids) == 1 and len(gt_ids) == 1:
                pairs = [(0, 0)]
            elif gt_ids:
                pred_features = [
                    _features(pred, n, problem.pred_label, pred_names, pred_counts)
                    for n in pred_ids
                ]
                gt_features = [
                    _features(gt, g, problem.gt_label, gt_names, gt_counts) for g in gt_ids
                ]
                pair = (
                    _pair_by_assignment
                    if max(len(pred_ids), len(gt_ids)) <= MAX_ASSIGNMENT_NODES
                    else _pair_by_neighborhood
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
    that only lists its nodes in another order comes out whole); the nodes left over take
    their `suggestion` if it is free, else the first free gt node of their label."""
    index: dict[tuple[str, frozenset[tuple[Hashable, Relation]]], list[NodeId]] = defaultdict(list)
    for g in reversed(problem.gt_ids):
        index[(problem.gt_label[g], frozenset(problem.gt_parents[g].items()))].append(g)
    images: dict[NodeId, Image] = {problem.pred.root_id: problem.gt.root_id}
    used: set[NodeId] = set()
    pending: list[NodeId] = []
    for node_id in problem.order:
        parents = [(images.get(p), relation) for p, relation in problem.pred_parents[node_id]]
        key = frozenset(parents)
        queue = index.get((problem.pred_label[node_id], key), [])
        while queue and queue[-1] in used:
            queue.pop()
        hint = suggestion.get(node_id)
        if not queue or any(parent is None for parent, _ in parents):
            pending.append(node_id)  # its children cannot match exactly either
            continue
        if (
            not isinstance(hint, _Deleted)
            and hint is not None
            and hint not in used
            and frozenset(problem.gt_parents[hint].items()) == key
        ):
            chosen = hint  # several fit exactly: the one whose children fit best
        else:
            chosen = queue.pop()
        images[node_id] = chosen
        used.add(chosen)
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


# -- the search: branch and bound with an explicit stack ------------------------------


class _Search:
    """Depth-first branch and bound over the predicted nodes in topological order.

    Nodes of an `approximate` label take one option only: the cheapest given the matches
    so far among their assignment match and the same-label children of their parents'
    matches (a greedy, top-down refinement of the assignment; cheap at any size).
    """

    def __init__(
        self, problem: _Problem, approximate: set[str], suggestion: dict[NodeId, Image]
    ) -> None:
        self.problem, self.approximate, self.suggestion = problem, approximate, suggestion
        self.best_images = dict(suggestion)
        self.best_cost = problem.total_cost(suggestion)
        self.images: dict[NodeId, Image] = {problem.pred.root_id: problem.gt.root_id}
        self.used: set[NodeId] = set()
        self.matched_in_degree = 0
        self.deletions_left = {
            label: max(0, pred - gt) for label, (pred, gt) in problem.counts.items()
        }
        self.lower = problem.node_edits + problem.surplus_bound
        self.expansions = 0
        self._signatures: dict[tuple[str, NodeId], Counter[tuple[int, str, Relation]]] = {}
        self._children_by_label: dict[tuple[NodeId, str], list[NodeId]] = defaultdict(list)
        for g in problem.gt_ids:
            for parent in problem.gt_parents[g]:
                self._children_by_label[(parent, problem.gt_label[g])].append(g)
        # Per label, the gt nodes in the order the assignment gave them out (fallbacks).
        self._by_preference: dict[str, list[NodeId]] = {}
        for label, ids in problem.gt_by_label.items():
            suggested: list[NodeId] = []
            for n in problem.pred_by_label.get(label, []):
                image = suggestion[n]
                if not isinstance(image, _Deleted):
                    suggested.append(image)
            self._by_preference[label] = list(dict.fromkeys([*suggested, *ids]))

    def _signature(self, side: str, node_id: NodeId) -> Counter[tuple[int, str, Relation]]:
        key = (side, node_id)
        if key not in self._signatures:
            graph = self.problem.pred if side == "pred" else self.problem.gt
            self._signatures[key] = _child_signature(graph, node_id)
        return self._signatures[key]

    def _candidates(self, node_id: NodeId, label: str) -> list[NodeId]:
        """The gt nodes an approximate-label node may take (see the class docstring)."""
        found: list[NodeId] = []
        hint = self.suggestion[node_id]
        if not isinstance(hint, _Deleted) and hint not in self.used:
            found.append(hint)
        for parent, _ in self.problem.pred_parents[node_id]:
            image = self.images[parent]
            if isinstance(image, _Deleted):
                continue
            siblings = self._children_by_label.get((image, label), [])
            if len(siblings) <= MAX_GREEDY_CANDIDATES:
                found.extend(g for g in siblings if g not in self.used)
        if not found and self.deletions_left.get(label, 0) == 0:
            first = next((g for g in self._by_preference[label] if g not in self.used), None)
            if first is not None:
                found.append(first)
        return list(dict.fromkeys(found))

    def _options(self, node_id: NodeId) -> list[tuple[float, Image]]:
        """(step cost, image) choices for a node, cheapest first; ties: similar children."""
        label = self.problem.pred_label[node_id]
        greedy = label in self.approximate
        if greedy:
            candidates = self._candidates(node_id, label)
        else:
            candidates = [g for g in self.problem.gt_by_label.get(label, []) if g not in self.used]
        ranked: list[tuple[float, int, int, Image]] = []
        mine = self._signature("pred", node_id)
        for order, g in enumerate(candidates):
            theirs = self._signature("gt", g)
            unlike = sum((mine - theirs).values()) + sum((theirs - mine).values())
            ranked.append((self.problem.step_cost(node_id, g, self.images), unlike, order, g))
        if self.deletions_left.get(label, 0) > 0:
            deleted = self.problem.deleted[node_id]
            cost = float(len(self.problem.pred_parents[node_id]))
            ranked.append((cost, 0, len(ranked), deleted))
        # Cheapest first; among equals the gt node whose children and grandchildren look
        # alike, then the candidate order (for approximate labels the assignment's first).
        ranked.sort(key=lambda item: item[:3])
        if greedy:
            ranked = ranked[:1]
        return [(item[0], item[3]) for item in ranked]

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
    fixed_labels = sorted(
        label for label, counts in problem.counts.items() if max(counts) > max_exact_duplicates
    )
    search = _Search(problem, set(fixed_labels), _approximate_matching(problem))
    budget = (
        min(expansion_budget, APPROXIMATE_EXPANSION_BUDGET) if fixed_labels else expansion_budget
    )
    finished = search.run(budget)
    reasons = []
    if fixed_labels:
        shown = ", ".join(fixed_labels[:5]) + (" ..." if len(fixed_labels) > 5 else "")
        reasons.append(
            f"labels over {max_exact_duplicates} duplicates matched by assignment ({shown})"
        )
    if not finished:
        reasons.append(f"search stopped after {budget} expansions")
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
