"""Interaction tracking: what the last skill acted on, what may have moved, what it revealed.

`notify_action(skill, node)` opens a window of a few updates. Objects that appear during
it near the acted-on node get the skill's relation to it (`Skill.reveals`: open/flip ->
inside, lift/sit -> under, push -> behind), kept as the node's interaction parent; the
acted-on node and its parts may move meanwhile (association lets them take same-label
detections near them instead of making duplicates, and carving does not remove them).
"""

from __future__ import annotations

import logging
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

from curiousbot.errors import GraphFormatError
from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import Skill
from curiousbot.perception.boxes import box_gap_m
from curiousbot.perception.config import GraphConstructorConfig
from curiousbot.perception.errors import PerceptionError

log = logging.getLogger(__name__)

InteractionParent = tuple[NodeId, Relation]


@dataclass
class PendingAction:
    """The last skill and the window of updates it still affects."""

    skill: Skill
    relation: Relation | None  # what revealed objects get (None: the skill reveals nothing)
    acted: NodeId
    target: NodeId  # what revealed objects relate to (the owner of a handle, say)
    anchor_min: NDArray[np.float64] | None  # the target's box before the skill
    anchor_max: NDArray[np.float64] | None
    moving: set[NodeId] = field(default_factory=set)  # the target and its parts
    moved: set[NodeId] = field(default_factory=set)  # already re-placed once
    # where every other node was when the skill began (label, centroid): a detection nearer
    # one of those than the moving node's old place is that other node, even once carving
    # has removed it
    others: list[tuple[str, NDArray[np.float64]]] = field(default_factory=list)
    edge_updates_left: int = 0
    move_updates_left: int = 0


class InteractionTracker:
    """The pending action and the interaction parents it recorded."""

    def __init__(self, graph: ObjectGraph, config: GraphConstructorConfig) -> None:
        self._graph = graph
        self._config = config
        self.pending: PendingAction | None = None
        self._parents: dict[NodeId, InteractionParent] = {}

    @property
    def parents(self) -> Mapping[NodeId, InteractionParent]:
        """Interaction parent by node id (read-only)."""
        return MappingProxyType(self._parents)

    def parent_of(self, node_id: NodeId) -> InteractionParent | None:
        return self._parents.get(node_id)

    def notify(self, skill: Skill | str, node_id: NodeId) -> None:
        """A skill acted on `node_id`: mark it and its owner explored, open the window."""
        try:
            skill = Skill.parse(skill, where="notify_action")
        except GraphFormatError as exc:
            raise PerceptionError(str(exc)) from None
        graph = self._graph
        if node_id not in graph or node_id == graph.root_id:
            known = ", ".join(repr(n.id) for n in graph.non_root_nodes()[:10])
            raise PerceptionError(f"no node {node_id!r} to act on; known ids: {known}")
        target = _climb_parts(graph, node_id, self._config.relations.climb_part_labels)
        moving = _part_family(graph, target) | {node_id}
        target_node = graph.node(target)
        for explored in {node_id, target}:
            graph.node(explored).explored = True
        self.pending = PendingAction(
            skill=skill,
            relation=skill.reveals,
            acted=node_id,
            target=target,
            anchor_min=None if target_node.bounds_min is None else target_node.bounds_min.copy(),
            anchor_max=None if target_node.bounds_max is None else target_node.bounds_max.copy(),
            moving=moving,
            others=[
                (node.label, np.asarray(node.centroid, dtype=np.float64).copy())
                for node in graph.non_root_nodes()
                if node.id not in moving and node.centroid is not None
            ],
            edge_updates_left=self._config.relations.interaction_window_updates,
            move_updates_left=self._config.moved_window_updates,
        )
        log.info("action %s on %r (target %r, may move: %s)", skill, node_id, target, moving)

    def moving(self) -> set[NodeId]:
        """Nodes the pending action may have moved (none without one)."""
        return self.pending.moving if self.pending is not None else set()

    def mark_moved(self, node_id: NodeId) -> None:
        """A moving node took its first detection after the skill (re-placed once). A
        carried one (`Skill.carries`) loses its interaction parent: the toy revealed under
        the table lies on the blanket now, which the geometric rule finds."""
        assert self.pending is not None
        self.pending.moved.add(node_id)
        if self.pending.skill.carries:
            self._parents.pop(node_id, None)

    def assign_parents(self, created: Iterable[NodeId]) -> None:
        """New nodes near the acted-on node's old box get the skill's relation to it."""
        pending = self.pending
        if pending is None or pending.relation is None or pending.edge_updates_left <= 0:
            return
        if pending.target not in self._graph or pending.anchor_min is None:
            return
        assert pending.anchor_max is not None
        relations = self._config.relations
        anchor = (pending.anchor_min, pending.anchor_max)
        for node_id in created:
            if node_id not in self._graph or node_id in pending.moving:
                continue
            node = self._graph.node(node_id)
            if node.label in relations.part_parents or not node.has_bounds:
                continue
            assert node.bounds_min is not None and node.bounds_max is not None
            gap_m = box_gap_m(node.bounds_min, node.bounds_max, *anchor)
            if gap_m <= relations.interaction_radius_m:
                self._parents[node_id] = (pending.target, pending.relation)
                log.info(
                    "node %r (%s) revealed by %s: %s %r",
                    node_id,
                    node.label,
                    pending.skill,
                    pending.relation.value,
                    pending.target,
                )

    def tick(self) -> None:
        """One update passed; the action is forgotten once both windows closed."""
        pending = self.pending
        if pending is None:
            return
        pending.edge_updates_left -= 1
        pending.move_updates_left -= 1
        if pending.edge_updates_left <= 0 and pending.move_updates_left <= 0:
            self.pending = None

    def forget(self, removed: Iterable[NodeId]) -> None:
        """Nodes removed from the graph lose their interaction parent."""
        for node_id in removed:
            self._parents.pop(node_id, None)

    def merged(self, kept: NodeId, gone: NodeId) -> None:
        """Node `gone` was fused into node `kept`: its record and references follow."""
        record = self._parents.pop(gone, None)
        if record is not None and kept not in self._parents and record[0] != kept:
            self._parents[kept] = record
        for child, (parent, relation) in list(self._parents.items()):
            if parent == gone:
                self._parents[child] = (kept, relation)
        if self.pending is not None:
            if gone in self.pending.moving:
                self.pending.moving.add(kept)
            if self.pending.target == gone:
                self.pending.target = kept


def _climb_parts(graph: ObjectGraph, node_id: NodeId, part_labels: Iterable[str]) -> NodeId:
    """What acting on `node_id` acts on: up `of` edges through parts (a handle's door's
    cabinet)."""
    climb = tuple(part_labels)
    current = node_id
    for _ in range(8):
        node = graph.node(current)
        if node.label not in climb:
            break
        owners = [p for p, rel in graph.parents(current) if rel == Relation.OF]
        if not owners:
            break
        current = owners[0]
    return current


def _part_family(graph: ObjectGraph, node_id: NodeId) -> set[NodeId]:
    """The node and its parts, their parts, and so on (`of` edges down)."""
    family = {node_id}
    stack = [node_id]
    while stack:
        for child, relation in graph.children(stack.pop()):
            if relation == Relation.OF and child not in family:
                family.add(child)
                stack.append(child)
    return family
