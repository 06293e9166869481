"""Which handle `open` grasps, and the door or drawer and the unit it belongs to.

A planner may name the handle, the door, the drawer or the unit itself (`cabinet`,
`drawer_unit`). Parts hang `of` their owner in the graph; where perception left a part
unlinked (a handle seen before its door, a cabinet whose carcass was never segmented),
the nearest node of the right kind whose box touches stands in. Labels go through the
planner's affordance table, so a detector's synonyms ("cupboard", "knob") resolve too.

- a handle: that handle;
- a door or a drawer: its handle (the unexplored one nearest the panel's center);
- a unit: one of its handles not yet explored, nearest the robot first (all explored:
  the nearest).

Node ids are not stable across looks (the constructor merges duplicates), so
`follow_node` finds a node again by kind and position after a look.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from curiousbot import categories as cat
from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.object_graph import ObjectGraph, id_sort_key
from curiousbot.graph.relation import Relation
from curiousbot.perception.boxes import box_gap_m
from curiousbot.planning.affordances import Affordances, node_center, part_descendants

PANELS = (cat.DOOR, cat.DRAWER)
UNITS = (cat.CABINET, cat.DRAWER_UNIT)
OPENABLE = (cat.HANDLE, *PANELS, *UNITS)


@dataclass(frozen=True)
class OpenParts:
    """The nodes one `open` acts on: the handle to grasp, its panel, the unit (any may be
    None but not all), and the category of the node the planner named."""

    named: NodeId
    named_category: str
    handle: NodeId | None
    panel: NodeId | None
    unit: NodeId | None

    @property
    def ids(self) -> tuple[NodeId, ...]:
        return tuple(i for i in (self.handle, self.panel, self.unit) if i is not None)


def _gap_m(a: ObjectNode, b: ObjectNode) -> float:
    if not (a.has_bounds and b.has_bounds):
        return math.inf
    assert a.bounds_min is not None and a.bounds_max is not None
    assert b.bounds_min is not None and b.bounds_max is not None
    return box_gap_m(a.bounds_min, a.bounds_max, b.bounds_min, b.bounds_max)


def _distance_m(a: ObjectNode, xyz: NDArray[np.float64] | None) -> float:
    center = node_center(a)
    if center is None or xyz is None:
        return math.inf
    return float(np.linalg.norm(np.asarray(center)[: len(xyz)] - xyz))


class PartResolver:
    """Resolves planner targets to `OpenParts` on one graph (labels via `affordances`)."""

    def __init__(
        self,
        graph: ObjectGraph,
        affordances: Affordances | None = None,
        *,
        touch_gap_m: float = 0.08,
    ) -> None:
        self.graph = graph
        self.affordances = affordances or Affordances()
        self.touch_gap_m = touch_gap_m

    def category(self, node_id: NodeId) -> str | None:
        return self.affordances.category(self.graph.node(node_id).label)

    def _of_parent(
        self, node_id: NodeId, categories: tuple[str, ...], gap_m: float
    ) -> NodeId | None:
        """The `of` parent of these categories, if its box still touches the node's (a
        part the constructor moved onto another detection keeps its old link)."""
        node = self.graph.node(node_id)
        for parent, relation in self.graph.parents(node_id):
            if relation is Relation.OF and self.category(parent) in categories:
                gap = _gap_m(node, self.graph.node(parent))
                if gap <= gap_m or math.isinf(gap):
                    return parent
        return None

    def _touching(
        self, node: ObjectNode, categories: tuple[str, ...], gap_m: float | None = None
    ) -> list[ObjectNode]:
        """Nodes of these categories whose box lies within `gap_m` of `node`'s box,
        nearest box first (center distance breaks ties)."""
        limit = self.touch_gap_m if gap_m is None else gap_m
        center = node_center(node)
        xyz = None if center is None else np.asarray(center)
        found = [
            other
            for other in self.graph.non_root_nodes()
            if other.id != node.id
            and self.affordances.category(other.label) in categories
            and _gap_m(node, other) <= limit
        ]
        return sorted(
            found, key=lambda o: (_gap_m(node, o), _distance_m(o, xyz), id_sort_key(o.id))
        )

    def panel_of(self, handle: NodeId) -> NodeId | None:
        linked = self._of_parent(handle, PANELS, self.touch_gap_m)
        if linked is not None:
            return linked
        near = self._touching(self.graph.node(handle), PANELS)
        return near[0].id if near else None

    def unit_of(self, part: NodeId) -> NodeId | None:
        linked = self._of_parent(part, UNITS, 2 * self.touch_gap_m)
        if linked is not None:
            return linked
        for parent, relation in self.graph.parents(part):  # a handle of a door of a unit
            if relation is Relation.OF and self.category(parent) in PANELS:
                return self.unit_of(parent)
        near = self._touching(self.graph.node(part), UNITS)
        return near[0].id if near else None

    def handles_of(self, node_id: NodeId) -> list[ObjectNode]:
        """Handles that belong to a panel or unit: linked `of` it, else touching its box.
        A panel's handle must sit on it: its center within the panel's box (widened by
        `touch_gap_m` across, 3 cm up and down), so a sibling drawer's handle never counts."""
        node = self.graph.node(node_id)
        linked = [
            part
            for part in part_descendants(self.graph, node_id)
            if self.affordances.category(part.label) == cat.HANDLE
        ]
        found = linked or self._touching(node, (cat.HANDLE,))
        if self.category(node_id) in PANELS and node.has_bounds:
            found = [h for h in found if self._sits_on(h, node)]
        return found

    def _sits_on(self, handle: ObjectNode, panel: ObjectNode) -> bool:
        center = node_center(handle)
        if center is None:
            return False
        assert panel.bounds_min is not None and panel.bounds_max is not None
        widen = np.array([self.touch_gap_m, self.touch_gap_m, 0.03])
        xyz = np.asarray(center)
        return bool(
            np.all(xyz >= panel.bounds_min - widen) and np.all(xyz <= panel.bounds_max + widen)
        )

    def resolve(
        self, node_id: NodeId, robot_xy: tuple[float, float] | None = None
    ) -> OpenParts | None:
        """The parts to act on for the node a planner named; None if it is not openable."""
        if node_id not in self.graph or node_id == self.graph.root_id:
            return None
        category = self.category(node_id)
        if category not in OPENABLE:
            return None
        assert category is not None
        handle: NodeId | None = None
        panel: NodeId | None = None
        unit: NodeId | None = None
        if category == cat.HANDLE:
            handle = node_id
            panel = self.panel_of(node_id)
            unit = self.unit_of(panel if panel is not None else node_id)
        elif category in PANELS:
            panel = node_id
            node = self.graph.node(node_id)
            handle = self._pick(self.handles_of(node_id), node_center(node))
            unit = self.unit_of(node_id)
        else:
            unit = node_id
            origin = None if robot_xy is None else (robot_xy[0], robot_xy[1])
            handle = self._pick(self.handles_of(node_id), origin)
            if handle is not None:
                panel = self.panel_of(handle)
        return OpenParts(node_id, category, handle, panel, unit)

    @staticmethod
    def _pick(handles: list[ObjectNode], origin: tuple[float, ...] | None) -> NodeId | None:
        """The unexplored handle nearest `origin` (xy or xyz); all explored: the nearest."""
        if not handles:
            return None
        xyz = None if origin is None else np.asarray(origin, dtype=np.float64)
        ranked = sorted(handles, key=lambda h: (h.explored, _distance_m(h, xyz), id_sort_key(h.id)))
        return ranked[0].id


def follow_node(
    graph: ObjectGraph,
    node_id: NodeId | None,
    center_world: NDArray[np.float64] | None,
    categories: tuple[str, ...],
    affordances: Affordances,
    *,
    radius_m: float = 0.15,
    max_jump_m: float | None = None,
) -> NodeId | None:
    """The node `node_id` became after a look: itself if still there with a label of
    `categories` (and, given `max_jump_m`, not moved farther than that from `center_world`:
    a constructor may re-place a part onto a sibling's detection), else the nearest node
    of those categories within `radius_m` of where it was (merged, relabelled)."""
    if (
        node_id is not None
        and node_id in graph
        and affordances.category(graph.node(node_id).label) in categories
    ):
        node = graph.node(node_id)
        if max_jump_m is None or center_world is None or node.centroid is None:
            return node_id
        if float(np.linalg.norm(node.centroid - center_world)) <= max_jump_m:
            return node_id
    if center_world is None:
        return None
    best: tuple[float, NodeId] | None = None
    for node in graph.non_root_nodes():
        if affordances.category(node.label) not in categories or node.id == node_id:
            continue
        distance = _distance_m(node, center_world)
        if distance <= radius_m and (best is None or distance < best[0]):
            best = (distance, node.id)
    return None if best is None else best[1]
