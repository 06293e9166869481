"""A hand-made household example: a ground-truth graph and an imperfect prediction.

Used by `curiousbot demo` and the docs until the simulator drives the demo, and handy as
a fixture: it has every relation, a part chain (handle of door of cabinet), obstructions
and a duplicate label.
"""

from __future__ import annotations

import numpy as np

from curiousbot.graph.node import ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.relation import Relation


def _box(
    node_id: str,
    label: str,
    center: tuple[float, float, float],
    size: tuple[float, float, float],
    **kw,
) -> ObjectNode:
    half = np.asarray(size) / 2.0
    c = np.asarray(center)
    return ObjectNode(node_id, label, bounds_min=c - half, bounds_max=c + half, centroid=c, **kw)


def household_ground_truth() -> ObjectGraph:
    """A living-room corner: a cabinet hiding a cup, a table hiding a shoe, a toy behind a chair."""
    g = ObjectGraph()
    g.add_node(_box("cabinet", "cabinet", (2.5, 0.3, 0.4), (0.6, 0.4, 0.8)))
    g.add_node(
        _box("cabinet/door", "door", (2.5, 0.52, 0.4), (0.58, 0.02, 0.76)), "cabinet", Relation.OF
    )
    g.add_node(
        _box("cabinet/handle", "handle", (2.7, 0.55, 0.45), (0.02, 0.03, 0.12)),
        "cabinet/door",
        Relation.OF,
    )
    g.add_node(_box("cup", "cup", (2.5, 0.3, 0.1), (0.08, 0.08, 0.1)), "cabinet", Relation.INSIDE)
    g.add_node(_box("table", "table", (1.2, 1.5, 0.35), (1.0, 0.6, 0.7)))
    g.add_node(_box("book", "book", (1.1, 1.5, 0.72), (0.2, 0.15, 0.04)), "table", Relation.ON)
    g.add_node(_box("shoe", "shoe", (1.3, 1.5, 0.05), (0.28, 0.1, 0.1)), "table", Relation.UNDER)
    g.add_node(_box("chair", "chair", (0.5, 2.6, 0.45), (0.45, 0.45, 0.9)))
    g.add_node(_box("toy", "toy", (0.3, 2.9, 0.05), (0.1, 0.1, 0.1)), "chair", Relation.BEHIND)
    g.add_node(_box("toy_2", "toy", (1.0, 0.6, 0.05), (0.1, 0.1, 0.1)))
    return g


def household_prediction() -> ObjectGraph:
    """What an exploration might end with: the shoe missed, the toy hung on the wrong parent."""
    g = ObjectGraph()
    g.add_node(ObjectNode(1, "cabinet", explored=True))
    g.add_node(ObjectNode(2, "door", explored=True), 1, Relation.OF)
    g.add_node(ObjectNode(3, "handle", explored=True), 2, Relation.OF)
    g.add_node(ObjectNode(4, "cup"), 1, Relation.INSIDE)
    g.add_node(ObjectNode(5, "table", obstruction=True, obstruction_score=0.8))
    g.add_node(ObjectNode(6, "book"), 5, Relation.ON)
    g.add_node(ObjectNode(7, "chair", explored=True))
    g.add_node(ObjectNode(8, "toy"))  # should be behind the chair
    g.add_node(ObjectNode(9, "toy"))
    return g
