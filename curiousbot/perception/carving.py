"""Scene memory (beyond the paper, which leaves it to future work): stale-point carving.

A node's points that the current depth sees *through* (the nearest surface in the 3 x 3
pixels around a point's pixel lies more than a margin behind it) are stale: the object
moved, or was never there. They are removed; a node losing most of its points at once, or
left with too few, is removed (someone took it away), unless the last skill may have
moved it.
"""

from __future__ import annotations

import logging
from collections.abc import Collection
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from curiousbot.geometry import project
from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.perception.config import GraphConstructorConfig
from curiousbot.perception.tracks import Tracks
from curiousbot.robots.base import CameraIntrinsics

log = logging.getLogger(__name__)

_MIN_Z_M = 0.05  # points nearer the camera plane are left alone


@dataclass(frozen=True, eq=False)
class Carver:
    """Removes what the current depth sees through from the graph's nodes."""

    graph: ObjectGraph
    tracks: Tracks
    config: GraphConstructorConfig

    def carve(
        self,
        depth_m: NDArray[np.float32],
        intrinsics: CameraIntrinsics,
        world_T_camera: NDArray[np.float64],
        protected: Collection[NodeId],
    ) -> list[NodeId]:
        """Remove stale points (depth: sanitized, 0 = invalid); the ids of nodes removed.

        Nodes in `protected` lose stale points but are never removed.
        """
        nodes = [n for n in self.graph.non_root_nodes() if len(n.points)]
        if not nodes:
            return []
        config = self.config
        camera_T_world = np.linalg.inv(world_T_camera)
        rotation, translation = camera_T_world[:3, :3], camera_T_world[:3, 3]
        height, width = depth_m.shape
        removed: list[NodeId] = []
        for node in nodes:
            cam = node.points.astype(np.float64) @ rotation.T + translation
            z = cam[:, 2]
            in_front = z > _MIN_Z_M
            if not in_front.any():
                continue
            u, v = project(intrinsics.pinhole, cam[:, 0], cam[:, 1], np.where(in_front, z, 1.0))
            u, v = np.floor(u + 0.5), np.floor(v + 0.5)
            seen = in_front & (u >= 0) & (u < width) & (v >= 0) & (v < height)
            if not seen.any():
                continue
            d = np.zeros_like(z)
            d[seen] = _nearest_depth(depth_m, v[seen].astype(np.int64), u[seen].astype(np.int64))
            margin = config.carve_margin_m + config.carve_margin_fraction * d
            stale = seen & (d > 0) & (z < d - margin)
            if not stale.any():
                continue
            track = self.tracks[node.id]
            if node.centroid is not None:
                track.last_centroid = node.centroid.copy()
            before = len(node.points)
            node.set_points(node.points[~stale])
            track.keys = self.tracks.keys_of(node.points)
            # Points right on the floor or a wall survive carving (the surface behind them
            # is within the margin): losing most points at once also means "gone".
            too_few = len(node.points) < max(
                config.min_node_points, config.min_kept_fraction * before
            )
            if too_few and node.id not in protected:
                log.info("node %r (%s) seen through everywhere: removed", node.id, node.label)
                self.graph.remove_node(node.id)
                self.tracks.drop(node.id)
                removed.append(node.id)
        return removed


def _nearest_depth(
    depth_m: NDArray[np.float32], rows: NDArray[np.int64], cols: NDArray[np.int64]
) -> NDArray[np.float32]:
    """The nearest depth in the 3 x 3 pixels around each pixel (0 where any is invalid).

    A point on an object's silhouette must not be carved because its own pixel sees the
    background. Gathered per point (cheaper than filtering the whole image).
    """
    height, width = depth_m.shape
    near = np.full(len(rows), np.inf, dtype=np.float32)
    for dv in (-1, 0, 1):
        r = np.clip(rows + dv, 0, height - 1)
        for du in (-1, 0, 1):
            near = np.minimum(near, depth_m[r, np.clip(cols + du, 0, width - 1)])
    return near
