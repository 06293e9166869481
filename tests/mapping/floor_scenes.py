"""Synthetic voxel maps and graphs for the floor-grid, path and frontier tests.

A room is a voxel map whose every voxel in the room box is seen free, with the floor's
surface layer unknown; walls and boxes are columns of unknown voxels (a measured surface
and the space behind it), `unexplored` boxes reset voxels to never seen.
"""

from __future__ import annotations

import numpy as np

from curiousbot.graph.node import ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.mapping.labels import VoxelLabel
from curiousbot.mapping.voxel_map import VoxelMap, VoxelMapConfig


def room(size_x: float, size_y: float, *, voxel_m: float = 0.04, height_m: float = 1.0) -> VoxelMap:
    """A `size_x` x `size_y` m room whose air is all seen free (floor layer unknown)."""
    vmap = VoxelMap(
        VoxelMapConfig(voxel_size_m=voxel_m, workspace_max_m=(size_x, size_y, height_m))
    )
    vmap.labels[:] = VoxelLabel.FREE
    vmap.labels[:, :, 0] = VoxelLabel.UNKNOWN
    return vmap


def _index_box(
    vmap: VoxelMap, low: tuple[float, ...], high: tuple[float, ...]
) -> tuple[slice, ...]:
    box = vmap.grid.index_box(np.asarray(low, dtype=float), np.asarray(high, dtype=float))
    assert box is not None, (low, high)
    (a0, a1, a2), (b0, b1, b2) = box
    return slice(a0, b0), slice(a1, b1), slice(a2, b2)


def solid(
    vmap: VoxelMap, low_xy: tuple[float, float], high_xy: tuple[float, float], top_m: float = 0.9
) -> None:
    """An obstacle: unknown voxels from the floor up to `top_m` over the box."""
    vmap.labels[_index_box(vmap, (*low_xy, 0.0), (*high_xy, top_m))] = VoxelLabel.UNKNOWN


def unexplored(vmap: VoxelMap, low_xy: tuple[float, float], high_xy: tuple[float, float]) -> None:
    """Never seen: every voxel over the box back to unexplored."""
    vmap.labels[_index_box(vmap, (*low_xy, 0.0), (*high_xy, 10.0))] = VoxelLabel.UNEXPLORED


def wall_with_door(
    vmap: VoxelMap, x_m: float, door_y: tuple[float, float], thickness_m: float = 0.1
) -> None:
    """A wall across the room at x = `x_m` with a doorway between `door_y`."""
    size_y = float(vmap.grid.max_m[1])
    solid(vmap, (x_m, 0.0), (x_m + thickness_m, door_y[0]))
    solid(vmap, (x_m, door_y[1]), (x_m + thickness_m, size_y))


def graph_with(
    *boxes: tuple[str, tuple[float, float, float], tuple[float, float, float]],
) -> ObjectGraph:
    """A graph of nodes with explicit boxes (label, min, max) hanging on the root."""
    graph = ObjectGraph()
    for index, (label, low, high) in enumerate(boxes, start=1):
        graph.add_node(
            ObjectNode(id=index, label=label, bounds_min=np.array(low), bounds_max=np.array(high))
        )
    return graph
