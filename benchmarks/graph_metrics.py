"""Time Object Recovery + GED on graphs of growing size; prints a table.

Cases:

- `drawers K`: a ground truth of K drawer units (3 drawers, each with a handle and a
  hidden object) and a prediction that lists the nodes in another order with 3 errors (a
  missing object, a wrong container, an extra node): true GED 5.
- `house N`: what a long house exploration makes, about N nodes: cabinets (door, handle,
  things inside), drawer units (drawers, handles, things inside), tables (things on and
  under), chairs, boxes, cloths and shelves, with labels repeated hundreds of times. The
  prediction renumbers every node and injects errors in 3 % of them: missed objects,
  objects in the wrong host, false detections. `script` is the cost of the injected edits,
  an upper bound of the true GED.
- `unique 1000`: 1000 objects with distinct labels on the floor, 10 of them misplaced.
- `chain 5000`: a 5000-deep chain of distinct labels (each inside the one before), one
  link broken; `box chain 5000`: the same with one label for all (the worst case for the
  assignment, which sees 5000 identical neighborhoods).
- `lattice 40x40`: a dense graph, 40 layers of 40 boxes, each inside every box of the
  layer above (1600 nodes, 62,400 edges), one edge missed: the wide worst case for the
  neighborhood features.

Usage: python benchmarks/graph_metrics.py. The last line reads
`house_1000_s=<s> house_5000_s=<s> max_s=<s>` (targets: under 10 s each).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from curiousbot.graph import ObjectGraph, ObjectNode, Relation
from curiousbot.graph.metrics import compare_graphs

SMALL = ["toy", "cup", "ball", "shoe", "book", "bottle"]


def scene_graph(units: int, rng: np.random.Generator, noisy: bool) -> ObjectGraph:
    g = ObjectGraph()
    entries = []
    for u in range(units):
        for d in range(3):
            entries.append((u, d, SMALL[int(rng.integers(4))]))
    if noisy:
        entries = [entries[i] for i in rng.permutation(len(entries))]
    next_id = 1
    unit_ids: dict[int, int] = {}
    for u, _drawer, small in entries:
        if u not in unit_ids:
            unit_ids[u] = next_id
            g.add_node(ObjectNode(next_id, "drawer_unit"))
            next_id += 1
        drawer, handle, obj = next_id, next_id + 1, next_id + 2
        next_id += 3
        g.add_node(ObjectNode(drawer, "drawer"), unit_ids[u], "of")
        g.add_node(ObjectNode(handle, "handle"), drawer, "of")
        g.add_node(ObjectNode(obj, small), drawer, "inside")
    if noisy:
        objects = [n.id for n in g.non_root_nodes() if n.label in SMALL]
        g.remove_node(objects[0])
        g.set_parent(objects[1], unit_ids[0], "inside")
        g.add_node(ObjectNode(next_id, "chair"))
    return g


class _Builder:
    def __init__(self) -> None:
        self.graph = ObjectGraph()
        self.next_id = 1

    def add(self, label: str, parent: int | None = None, relation: str = "on") -> int:
        node_id = self.next_id
        self.next_id += 1
        self.graph.add_node(ObjectNode(node_id, label), parent, relation)
        return node_id


def house_graph(target_nodes: int, rng: np.random.Generator) -> ObjectGraph:
    """A ground truth of about `target_nodes` nodes (see the module docstring)."""
    b = _Builder()

    def small(parent: int, relation: str, most: int) -> None:
        for _ in range(int(rng.integers(0, most + 1))):
            b.add(SMALL[int(rng.integers(len(SMALL)))], parent, relation)

    while len(b.graph) - 1 < target_nodes:
        kind = int(rng.integers(7))
        if kind == 0:
            cabinet = b.add("cabinet")
            door = b.add("door", cabinet, "of")
            b.add("handle", door, "of")
            small(cabinet, "inside", 2)
        elif kind == 1:
            unit = b.add("drawer_unit")
            for _ in range(3):
                drawer = b.add("drawer", unit, "of")
                b.add("handle", drawer, "of")
                small(drawer, "inside", 1)
        elif kind == 2:
            table = b.add("table")
            small(table, "on", 2)
            small(table, "under", 1)
        elif kind == 3:
            small(b.add("chair"), "behind", 1)
        elif kind == 4:
            small(b.add("box"), "inside", 1)
        elif kind == 5:
            small(b.add("cloth"), "under", 1)
        else:
            small(b.add("shelf"), "on", 3)
    return b.graph


def perturbed(
    gt: ObjectGraph, rng: np.random.Generator, error_rate: float
) -> tuple[ObjectGraph, int]:
    """The ground truth renumbered, with missed, misplaced and false objects; the cost of
    those edits (an upper bound of the true GED)."""
    order = gt.topological_order()[1:]
    new_id = {
        old: int(new) + 1 for old, new in zip(order, rng.permutation(len(order)), strict=True)
    }
    small = [n for n in order if gt.node(n).label in SMALL and not gt.children(n)]
    errors = max(1, int(error_rate * len(order)))
    picked = rng.choice(len(small), size=min(len(small), 2 * errors), replace=False)
    missing = {small[i] for i in picked[:errors]}
    moved = {small[i] for i in picked[errors:]}
    pred = ObjectGraph()
    for node_id in order:
        if node_id in missing:
            continue
        parents = [(p, r) for p, r in gt.parents(node_id) if p not in missing]
        mapped = [(pred.root_id if p == gt.root_id else new_id[p], r) for p, r in parents]
        if node_id in moved:
            mapped = [(pred.root_id, Relation.ON)]  # seen on the floor, not in its host
        parent, relation = mapped[0]
        pred.add_node(ObjectNode(new_id[node_id], gt.node(node_id).label), parent, relation)
    extra_id = len(order) + 1
    for index in range(errors):
        pred.add_node(ObjectNode(extra_id + index, SMALL[index % len(SMALL)]))
    # A missed object: its node and in-edge (2); a misplaced one: a move (1); a false one:
    # its node and its floor edge (2).
    return pred, 2 * len(missing) + len(moved) + 2 * errors


def unique_labels(count: int, errors: int) -> tuple[ObjectGraph, ObjectGraph]:
    """Distinct labels on the floor; the prediction (numbered backwards) puts `errors` of
    them inside another object (one move each)."""
    gt, pred = ObjectGraph(), ObjectGraph()
    for i in range(count):
        gt.add_node(ObjectNode(f"o{i}", f"object_{i}"))
        pred.add_node(ObjectNode(count - i, f"object_{i}"))
    for i in range(errors):
        pred.add_edge(count - (i + count // 2), count - i, "inside")
    return pred, gt


def chain(depth: int, label: Callable[[int], str], broken: bool) -> ObjectGraph:
    g = ObjectGraph()
    parent: int | None = None
    for i in range(1, depth + 1):
        node_id = depth + 1 - i if broken else i  # the prediction numbers it the other way
        if broken and i == depth // 2:
            parent = None  # this link was missed: the rest hangs on the floor
        g.add_node(ObjectNode(node_id, label(i)), parent, "inside")
        parent = node_id
    return g


def lattice(layers: int, width: int, missed: bool) -> ObjectGraph:
    g = ObjectGraph()
    above: list[int] = []
    for layer in range(layers):
        here = [layer * width + k + 1 for k in range(width)]
        for node_id in here:
            g.add_node(ObjectNode(node_id, "box"))
            for parent in above:
                g.add_edge(parent, node_id, "inside")
        above = here
    if missed:
        g.remove_edge(1, width + 1)
    return g


def timed(pred: ObjectGraph, gt: ObjectGraph):
    start = time.perf_counter()
    result = compare_graphs(pred, gt)
    return result, time.perf_counter() - start


def main() -> None:
    print(f"{'case':>16} {'nodes':>6} {'script':>7} {'ged':>6} {'exact':>6} {'ms':>9}")

    def row(case: str, pred: ObjectGraph, gt: ObjectGraph, script: object) -> float:
        result, seconds = timed(pred, gt)
        print(
            f"{case:>16} {len(gt) - 1:>6} {script!s:>7} {result.ged:>6.0f} {result.exact!s:>6}"
            f" {seconds * 1000:>9.1f}"
        )
        return seconds

    for units in (1, 2, 4, 8):
        gt = scene_graph(units, np.random.default_rng(units), noisy=False)
        pred = scene_graph(units, np.random.default_rng(units), noisy=True)
        row(f"drawers {units}", pred, gt, 5)
    times: dict[str, float] = {}
    for size in (1000, 5000):
        gt = house_graph(size, np.random.default_rng(size))
        pred, script = perturbed(gt, np.random.default_rng(size + 1), 0.03)
        times[f"house_{size}_s"] = row(f"house {size}", pred, gt, script)
    pred, gt = unique_labels(1000, 10)
    times["unique_1000_s"] = row("unique 1000", pred, gt, 10)
    gt = chain(5000, lambda i: f"object_{i}", broken=False)
    pred = chain(5000, lambda i: f"object_{i}", broken=True)
    times["chain_5000_s"] = row("chain 5000", pred, gt, 1)
    gt = chain(5000, lambda i: "box", broken=False)
    pred = chain(5000, lambda i: "box", broken=True)
    times["box_chain_5000_s"] = row("box chain 5000", pred, gt, 1)
    gt, pred = lattice(40, 40, missed=False), lattice(40, 40, missed=True)
    times["lattice_40x40_s"] = row("lattice 40x40", pred, gt, 1)
    print(
        f"house_1000_s={times['house_1000_s']:.2f} house_5000_s={times['house_5000_s']:.2f}"
        f" max_s={max(times.values()):.2f}"
    )


if __name__ == "__main__":
    main()
