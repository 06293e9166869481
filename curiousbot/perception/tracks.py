"""What the constructor remembers of each node besides the graph: its association voxels,
when it was made and last seen, and where it was before its points were carved."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from curiousbot.geometry import voxel_keys
from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph


@dataclass
class Track:
    """One node's association state."""

    keys: NDArray[np.int64]  # sorted unique association-voxel keys of the node's points
    created_update: int
    last_seen_update: int
    last_centroid: NDArray[np.float64] | None = None  # before its points were carved


class Tracks:
    """The tracks of a graph's nodes, by id; made on first use for nodes added from outside
    (a graph passed in, or nodes another program added)."""

    def __init__(self, graph: ObjectGraph, voxel_size_m: float) -> None:
        self._graph = graph
        self.voxel_size_m = voxel_size_m
        self._tracks: dict[NodeId, Track] = {
            node.id: Track(self.keys_of(node.points), 0, 0) for node in graph.non_root_nodes()
        }

    def keys_of(self, points: NDArray[np.floating]) -> NDArray[np.int64]:
        """Sorted unique association-voxel keys of some points."""
        if len(points) == 0:
            return np.zeros(0, dtype=np.int64)
        return np.unique(voxel_keys(points, self.voxel_size_m))

    def __getitem__(self, node_id: NodeId) -> Track:
        track = self._tracks.get(node_id)
        if track is None:
            track = Track(self.keys_of(self._graph.node(node_id).points), 0, 0)
            self._tracks[node_id] = track
        return track

    def age_rank(self, node_id: NodeId) -> int:
        """Sorts nodes oldest first: the update that made the node."""
        return self[node_id].created_update

    def start(self, node_id: NodeId, keys: NDArray[np.int64], update: int) -> None:
        """A new node, made and seen in `update`."""
        self._tracks[node_id] = Track(keys, update, update)

    def seen(self, node_id: NodeId, keys: NDArray[np.int64], update: int) -> None:
        """The node's points changed in `update`: new keys, seen now."""
        track = self._tracks.get(node_id)
        if track is None:
            self.start(node_id, keys, update)
        else:
            track.keys = keys
            track.last_seen_update = update

    def drop(self, node_id: NodeId) -> None:
        self._tracks.pop(node_id, None)
