"""Geometric relation rules on hand-made boxes."""

from __future__ import annotations

import numpy as np

from curiousbot.graph import ObjectNode
from curiousbot.perception.relations import BoxTable, RelationConfig, find_part_owner, find_support

CONFIG = RelationConfig()


def box(node_id, label, lo, hi) -> ObjectNode:
    return ObjectNode(id=node_id, label=label, bounds_min=np.array(lo), bounds_max=np.array(hi))


def test_support_is_the_highest_top_under_the_footprint():
    nodes = [
        box(1, "table", (0.0, 0.0, 0.0), (1.2, 0.8, 0.75)),
        box(2, "book", (0.2, 0.2, 0.75), (0.4, 0.4, 0.79)),
        box(3, "cup", (0.25, 0.25, 0.79), (0.3, 0.3, 0.9)),  # on the book
        box(4, "toy", (1.5, 0.2, 0.0), (1.6, 0.3, 0.1)),  # on the floor
    ]
    table = BoxTable(nodes)
    assert find_support(table, table.index[2], CONFIG) == 1
    assert find_support(table, table.index[3], CONFIG) == 2
    assert find_support(table, table.index[4], CONFIG) is None


def test_a_partly_seen_support_still_carries_an_elevated_object():
    nodes = [
        box(1, "table", (0.0, 0.0, 0.0), (0.5, 0.8, 0.45)),  # only its near half was seen
        box(2, "book", (0.45, 0.3, 0.45), (0.65, 0.5, 0.49)),  # 25 % over the seen half
        box(3, "ball", (0.55, 0.3, 0.0), (0.65, 0.4, 0.1)),  # on the floor next to it
    ]
    table = BoxTable(nodes)
    assert find_support(table, table.index[2], CONFIG) == 1
    assert find_support(table, table.index[3], CONFIG) is None


def test_handles_prefer_the_door_they_sit_on():
    nodes = [
        box(1, "cabinet", (0.0, 0.0, 0.0), (0.5, 0.8, 0.9)),
        box(2, "door", (-0.02, 0.0, 0.0), (0.0, 0.8, 0.9)),
        box(3, "handle", (-0.05, 0.7, 0.4), (-0.02, 0.72, 0.55)),
        box(4, "handle", (-0.05, 2.0, 0.4), (-0.02, 2.02, 0.55)),  # far from everything
    ]
    table = BoxTable(nodes)
    assert find_part_owner(table, table.index[3], CONFIG) == 2
    assert find_part_owner(table, table.index[2], CONFIG) == 1
    assert find_part_owner(table, table.index[4], CONFIG) is None
    assert find_part_owner(table, table.index[1], CONFIG) is None  # not a part
