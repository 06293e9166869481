"""Association (paper, Sec. III-B): which node, if any, a detection belongs to.

C[i, j] is the IoU of detection i and node j over association voxels if their labels match,
else 0; the best C >= `new_node_iou` fuses into that node. Beyond the paper, a detection
that fails the test is tried, in order, as

1. a partial view touching a part (`of`) of exactly one node of its label (the thin side
   edge of a cabinet next to its door);
2. a node the last skill may have moved: its first same-label detection nearby replaces its
   geometry, later partial views near its new box fuse into it;
3. a label vote: it lies where a node of another label is (IoU >= `relabel_iou`, or inside
   the box of a node of a similar label);

and is a new node otherwise. Association only decides; `fusion` applies the decision.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np
from numpy.typing import NDArray

from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.relation import Relation
from curiousbot.perception.boxes import box_gap_m, share_in_box
from curiousbot.perception.config import GraphConstructorConfig
from curiousbot.perception.interaction import PendingAction
from curiousbot.perception.observation import Observation
from curiousbot.perception.tracks import Tracks


class AssociationKind(Enum):
    """What becomes of a detection."""

    NEW = "new"  # a new node
    FUSE = "fuse"  # fused into an existing node
    REPLACE = "replace"  # replaces the geometry of a node the last skill moved


class AssociationRule(Enum):
    """Which test matched (see the module docstring)."""

    NONE = "none"  # nothing did: a new node
    IOU = "iou"
    PART_OWNER = "part_owner"
    MOVED = "moved"
    LABEL_VOTE = "label_vote"


@dataclass(frozen=True, eq=False)
class Association:
    """The decision for one observation; `keys` are its association-voxel keys."""

    kind: AssociationKind
    node_id: NodeId | None  # None for NEW
    rule: AssociationRule
    keys: NDArray[np.int64]


@dataclass(frozen=True, eq=False)
class Associator:
    """Decides, for one observation at a time, against the current graph."""

    graph: ObjectGraph
    tracks: Tracks
    config: GraphConstructorConfig

    def associate(self, observation: Observation, pending: PendingAction | None) -> Association:
        label = observation.label
        keys = self.tracks.keys_of(observation.points_m)
        lo, hi = observation.bounds_m

        def fuse(node_id: NodeId, rule: AssociationRule) -> Association:
            return Association(AssociationKind.FUSE, node_id, rule, keys)

        best_iou, best_id = max(
            self._iou_row(label, keys, lo, hi),
            key=lambda item: (item[0], -self.tracks.age_rank(item[1])),
            default=(0.0, None),
        )
        if best_id is not None and best_iou >= self.config.new_node_iou:
            return fuse(best_id, AssociationRule.IOU)
        owner_id = self._owner_by_parts(label, lo, hi)
        if owner_id is not None:
            return fuse(owner_id, AssociationRule.PART_OWNER)
        moved = self._moved_candidate(observation, pending)
        if moved is not None:
            moved_id, replace = moved
            if replace:
                return Association(AssociationKind.REPLACE, moved_id, AssociationRule.MOVED, keys)
            return fuse(moved_id, AssociationRule.MOVED)
        # Beyond the paper: a detection lying where a node of another label is (IoU over
        # `relabel_iou`) is a vote on that node's label, not a second object; the label
        # with the most score wins. Detectors confuse similar categories now and then.
        relabel = self.config.relabel_iou
        if relabel is not None:
            other_iou, other_id = max(self._iou_row(None, keys, lo, hi), default=(0.0, None))
            if other_id is None or other_iou < relabel:
                other_id = self._similar_container(label, observation.points_m)
            if other_id is not None:
                return fuse(other_id, AssociationRule.LABEL_VOTE)
        return Association(AssociationKind.NEW, None, AssociationRule.NONE, keys)

    def _iou_row(
        self,
        label: str | None,
        keys: NDArray[np.int64],
        lo: NDArray[np.float64],
        hi: NDArray[np.float64],
    ) -> list[tuple[float, NodeId]]:
        """C[i, :] for one detection: IoU with every node of the same label (any: None)."""
        pad = self.config.association_voxel_m
        row: list[tuple[float, NodeId]] = []
        for node in self.graph.non_root_nodes():
            if (label is not None and node.label != label) or not node.has_bounds:
                continue
            assert node.bounds_min is not None and node.bounds_max is not None
            if np.any(node.bounds_min - pad > hi) or np.any(lo > node.bounds_max + pad):
                continue
            node_keys = self.tracks[node.id].keys
            inter = np.intersect1d(keys, node_keys, assume_unique=True).size
            union = keys.size + node_keys.size - inter
            if inter:
                row.append((inter / union, node.id))
        return row

    def _owner_by_parts(
        self, label: str, lo: NDArray[np.float64], hi: NDArray[np.float64]
    ) -> NodeId | None:
        """The one same-label node owning a part (`of`) that touches the detection's box.

        A partial view (the thin side edge of a cabinet whose door hides the rest) shares
        no voxels with the node, but it touches that cabinet's door.
        """
        reach = self.config.relations.of_max_gap_m
        owners: set[NodeId] = set()
        for node in self.graph.non_root_nodes():
            if node.label != label:
                continue
            for part_id, relation in self.graph.children(node.id):
                part = self.graph.node(part_id)
                if relation != Relation.OF or not part.has_bounds:
                    continue
                assert part.bounds_min is not None and part.bounds_max is not None
                if box_gap_m(lo, hi, part.bounds_min, part.bounds_max) <= reach:
                    owners.add(node.id)
        return owners.pop() if len(owners) == 1 else None

    def _moved_candidate(
        self, observation: Observation, pending: PendingAction | None
    ) -> tuple[NodeId, bool] | None:
        """A node the last skill may have moved that should take this detection.

        (node id, replace): the first sighting after the skill replaces the node's
        geometry (within `moved_search_radius_m` of where it was, anywhere after a skill
        that carries it, `Skill.carries`); later partial views
        within `moved_fuse_gap_m` of its new box fuse into it.
        """
        if pending is None or pending.move_updates_left <= 0:
            return None
        center = observation.center_m
        lo, hi = observation.bounds_m
        best: tuple[float, NodeId, bool] | None = None
        for node_id in pending.moving:
            if node_id not in self.graph:
                continue
            node = self.graph.node(node_id)
            if node.label != observation.label:
                continue
            if node_id in pending.moved:
                if not node.has_bounds:
                    continue
                assert node.bounds_min is not None and node.bounds_max is not None
                distance = box_gap_m(lo, hi, node.bounds_min, node.bounds_max)
                if distance > self.config.moved_fuse_gap_m:
                    continue
                candidate = (distance, node_id, False)
            else:
                reference = node.centroid
                if reference is None:
                    reference = self.tracks[node_id].last_centroid
                if reference is None:
                    continue
                distance = float(np.linalg.norm(np.asarray(reference) - center))
                # A carried object (collect) may be seen anywhere next; a pushed or
                # flipped one near where it was.
                if distance > self.config.moved_search_radius_m and not pending.skill.carries:
                    continue
                if _nearer_other(pending, observation.label, center, distance):
                    continue  # a view of that one (a neighboring box), not of this
                candidate = (distance, node_id, True)
            if best is None or candidate[0] < best[0]:
                best = candidate
        return None if best is None else (best[1], best[2])

    def _similar_container(self, label: str, points: NDArray[np.float32]) -> NodeId | None:
        """The node of a similar label whose box holds the detection's points, if one."""
        similar = {
            other
            for group in self.config.similar_labels
            if label in group
            for other in group
            if other != label
        }
        if not similar:
            return None
        pad = self.config.association_voxel_m
        found: list[NodeId] = []
        for node in self.graph.non_root_nodes():
            if node.label not in similar or not node.has_bounds:
                continue
            assert node.bounds_min is not None and node.bounds_max is not None
            inside = share_in_box(points, node.bounds_min, node.bounds_max, pad)
            if inside >= self.config.similar_containment:
                found.append(node.id)
        return found[0] if len(found) == 1 else None


def _nearer_other(
    pending: PendingAction, label: str, center: NDArray[np.floating], distance_m: float
) -> bool:
    """Whether another node of `label` stood nearer `center` than `distance_m` when the
    skill began. After a flip in the loop, a view of the next box (its IoU with that box's
    node below the threshold) took the flipped box's place as "moved", and the next box
    was never flipped."""
    return any(
        other_label == label and float(np.linalg.norm(centroid - center)) < distance_m
        for other_label, centroid in pending.others
    )
