"""Time Object Recovery + GED on scene-like graphs of growing size; prints a table.

Each case: a ground truth of K drawer units (3 drawers, each with a handle and a hidden
object) and a prediction that lists the nodes in another order with a few errors (a
missing object, a wrong container, an extra node). Usage: python benchmarks/graph_metrics.py
"""

from __future__ import annotations

import time

import numpy as np

from curiousbot.graph import ObjectGraph, ObjectNode
from curiousbot.graph.metrics import compare_graphs

SMALL = ["toy", "cup", "ball", "shoe"]


def scene_graph(units: int, rng: np.random.Generator, noisy: bool) -> ObjectGraph:
    g = ObjectGraph()
    entries = []
    for u in range(units):
        for d in range(3):
            entries.append((u, d, SMALL[int(rng.integers(len(SMALL)))]))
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


def main() -> None:
    print(f"{'drawer units':>12} {'nodes':>6} {'ged':>5} {'exact':>6} {'ms':>9}")
    for units in (1, 2, 4, 8):
        gt = scene_graph(units, np.random.default_rng(units), noisy=False)
        pred = scene_graph(units, np.random.default_rng(units), noisy=True)
        start = time.perf_counter()
        result = compare_graphs(pred, gt)
        ms = (time.perf_counter() - start) * 1000
        print(f"{units:>12} {len(gt) - 1:>6} {result.ged:>5.0f} {result.exact!s:>6} {ms:>9.1f}")


if __name__ == "__main__":
    main()
