"""Fusion and merging: apply an association to the graph, and merge duplicate nodes.

A fused detection's points join the node's and are re-voxelized (bounds, centroid, PCA
normal towards the camera, running-mean score, observation count, label votes); a moved
node's geometry is replaced; a new node starts from the detection. Afterwards nodes of one
label that came to overlap are merged into the older: partial views of one object (its
front, later its top, the lower half of a sofa) can share too few voxels for the IoU test,
while two objects cannot share floor space.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from curiousbot.errors import GraphError
from curiousbot.geometry import voxel_downsample
from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.perception.association import Association, AssociationKind
from curiousbot.perception.boxes import share_in_box
from curiousbot.perception.config import GraphConstructorConfig
from curiousbot.perception.label_votes import LabelVotes
from curiousbot.perception.observation import Observation
from curiousbot.perception.tracks import Tracks

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Merge:
    """Node `gone` was fused into node `kept` (the older of two duplicates)."""

    kept: NodeId
    gone: NodeId


@dataclass(frozen=True, eq=False)
class Fusion:
    """Writes observations into the graph's nodes and their tracks."""

    graph: ObjectGraph
    tracks: Tracks
    config: GraphConstructorConfig

    def apply(
        self,
        observation: Observation,
        association: Association,
        world_T_camera: NDArray[np.float64],
        update: int,
    ) -> NodeId:
        """Carry out `association` in update number `update`; the id of the node it made
        or changed."""
        camera_world = world_T_camera[:3, 3]
        if association.kind is AssociationKind.NEW:
            return self._create(observation, association.keys, camera_world, update)
        assert association.node_id is not None
        node = self.graph.node(association.node_id)
        if association.kind is AssociationKind.FUSE:
            self._fuse_into(node, observation, camera_world, update)
        else:  # REPLACE: the first sighting of a moved node
            score = observation.detection.score
            self._refresh(node, camera_world, score, observation.points_m, update)
        return node.id

    def _create(
        self,
        observation: Observation,
        keys: NDArray[np.int64],
        camera_world: NDArray[np.float64],
        update: int,
    ) -> NodeId:
        detection, points = observation.detection, observation.points_m
        node_id = self.graph.next_id()
        node = ObjectNode(
            id=node_id, label=detection.label, score=float(detection.score), points=points
        )
        LabelVotes.start(node, detection.label, detection.score)
        node.normal = _normal(points, camera_world)
        self.graph.add_node(node)
        self.tracks.start(node_id, keys, update)
        return node_id

    def _fuse_into(
        self,
        node: ObjectNode,
        observation: Observation,
        camera_world: NDArray[np.float64],
        update: int,
    ) -> None:
        detection = observation.detection
        points = np.asarray(observation.points_m, dtype=node.points.dtype)
        combined = np.concatenate([node.points, points])
        votes = LabelVotes(node)
        votes.add(detection.label, detection.score)
        node.label = votes.winner()
        node.score = (node.score * node.num_observations + float(detection.score)) / (
            node.num_observations + 1
        )
        node.num_observations += 1
        self._refresh(node, camera_world, None, combined, update)

    def _refresh(
        self,
        node: ObjectNode,
        camera_world: NDArray[np.float64],
        score: float | None,
        raw_points: NDArray[np.floating],
        update: int,
    ) -> None:
        """Set the node's points to `raw_points` re-voxelized; update normal and keys.

        One geometry update per fusion (the node's box, centroid and keys are recomputed
        once, from the downsampled points).
        """
        points = voxel_downsample(raw_points, self.config.backprojection.voxel_size_m)
        if len(points) > self.config.max_points_per_node:
            points = points[:: int(np.ceil(len(points) / self.config.max_points_per_node))]
        node.set_points(points, normal=_normal(points, camera_world))
        if score is not None:
            node.score = float(score)
        self.tracks.seen(node.id, self.tracks.keys_of(points), update)

    # -- merging -------------------------------------------------------------------------
    def merge_duplicates(self, touched: Iterable[NodeId]) -> list[Merge]:
        """Fuse same-label nodes that overlap: shared voxels, one inside the other's box,
        or one standing within the other's footprint at the same height. Touched nodes are
        tried oldest first; the older node of a pair is kept."""
        merges: list[Merge] = []
        gone_ids: set[NodeId] = set()
        config = self.config
        for node_id in sorted(set(touched), key=self.tracks.age_rank):
            if node_id not in self.graph or node_id in gone_ids:
                continue
            for other in self.graph.non_root_nodes():
                node = self.graph.node(node_id)
                if other.id == node_id or other.label != node.label:
                    continue
                if not (node.has_bounds and other.has_bounds):
                    continue
                keys, other_keys = self.tracks[node_id].keys, self.tracks[other.id].keys
                inter = np.intersect1d(keys, other_keys, assume_unique=True).size
                smaller = min(keys.size, other_keys.size)
                overlap = inter / smaller if smaller else 0.0
                small, big = (node, other) if keys.size <= other_keys.size else (other, node)
                if max(overlap, self._containment(small, big)) < config.merge_overlap and (
                    self._footprint_containment(small, big) < config.merge_footprint
                ):
                    continue
                kept, gone = sorted([node_id, other.id], key=self.tracks.age_rank)
                self._fuse_nodes(kept, gone)
                merges.append(Merge(kept, gone))
                gone_ids.add(gone)
                if gone == node_id:
                    break
        return merges

    def _containment(self, small: ObjectNode, big: ObjectNode) -> float:
        """Share of `small`'s points inside `big`'s box padded by one association voxel."""
        assert big.bounds_min is not None and big.bounds_max is not None
        pad = self.config.association_voxel_m
        return share_in_box(small.points, big.bounds_min, big.bounds_max, pad)

    def _footprint_containment(self, small: ObjectNode, big: ObjectNode) -> float:
        """Share of `small`'s points over `big`'s padded xy footprint, 0 unless their
        heights overlap by `merge_min_z_overlap_m` (stacked boxes only touch)."""
        assert small.bounds_min is not None and small.bounds_max is not None
        assert big.bounds_min is not None and big.bounds_max is not None
        z_overlap = min(small.bounds_max[2], big.bounds_max[2]) - max(
            small.bounds_min[2], big.bounds_min[2]
        )
        if z_overlap < self.config.merge_min_z_overlap_m:
            return 0.0
        pad = self.config.association_voxel_m
        return share_in_box(small.points[:, :2], big.bounds_min[:2], big.bounds_max[:2], pad)

    def _fuse_nodes(self, kept: NodeId, gone: NodeId) -> None:
        LabelVotes(self.graph.node(kept)).absorb(self.graph.node(gone))
        try:
            self.graph.fuse(kept, gone)
        except GraphError as exc:  # a cycle through the two: keep the older, drop the other
            log.warning("fusing %r into %r failed (%s); dropping %r", gone, kept, exc, gone)
            self.graph.remove_node(gone)
        node = self.graph.node(kept)
        points = voxel_downsample(node.points, self.config.backprojection.voxel_size_m)
        node.set_points(points)
        self.tracks[kept].keys = self.tracks.keys_of(points)
        self.tracks.drop(gone)


def _normal(
    points: NDArray[np.float32], camera_world: NDArray[np.float64]
) -> NDArray[np.float64] | None:
    """Direction of least spread of the points (a face's normal), towards the camera."""
    if len(points) < 3:
        return None
    centered = points.astype(np.float64) - points.mean(axis=0)
    _, vectors = np.linalg.eigh(centered.T @ centered)
    normal = vectors[:, 0]
    if np.dot(camera_world - points.mean(axis=0), normal) < 0:
        normal = -normal
    return normal
