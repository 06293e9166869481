"""Depth pixels as world points: what the grasp skills read straight from their own frames.

The graph's points of a node are fused over every view since the robot first saw it, with
each view's pose error; a frame taken from near, in the pose the robot is about to act
from, is the better witness of where the object is now. `points_in` cuts the points of
one or more frames to a floor rectangle and a height band.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from curiousbot.robots.base import Frame
from curiousbot.skills.grasp_geometry import Rectangle


def depth_points_world(
    frame: Frame, world_T_camera: ArrayLike, stride: int = 4, max_range_m: float = 3.5
) -> NDArray[np.float64]:
    """All valid depth pixels of a frame (every `stride`-th row and column) as world points."""
    depth = np.asarray(frame.depth_m, dtype=np.float64)[::stride, ::stride]
    rows, cols = np.nonzero((depth > 0.0) & (depth <= max_range_m) & np.isfinite(depth))
    z = depth[rows, cols]
    k = frame.intrinsics
    x = (cols * stride - k.cx) / k.fx * z
    y = (rows * stride - k.cy) / k.fy * z
    pose = np.asarray(world_T_camera, dtype=np.float64)
    camera = np.stack([x, y, z], axis=1)
    return np.asarray(camera @ pose[:3, :3].T + pose[:3, 3])


def points_in(
    views: Iterable[tuple[Frame, ArrayLike]],
    region: Rectangle,
    z_min_m: float,
    z_max_m: float,
    stride: int = 2,
) -> NDArray[np.float64]:
    """World points of the views' depth inside `region` and between the two heights."""
    chunks = []
    for frame, world_T_camera in views:
        points = depth_points_world(frame, world_T_camera, stride)
        keep = (points[:, 2] >= z_min_m) & (points[:, 2] <= z_max_m)
        points = points[keep]
        chunks.append(points[region.contains(points[:, :2])])
    if not chunks:
        return np.zeros((0, 3))
    return np.concatenate(chunks, axis=0)


def covered_fraction(points: ArrayLike, region: Rectangle, cell_m: float = 0.03) -> float:
    """Share of a rectangle's floor cells (`cell_m` squares) holding at least one point:
    how much of a surface a view saw there (0 when the rectangle is empty)."""
    xy = np.asarray(points, dtype=np.float64).reshape(-1, 3)[:, :2]
    cells_per_axis = np.maximum(1, np.ceil(region.size_m / cell_m).astype(int))
    total = int(np.prod(cells_per_axis))
    local = region.local_xy(xy) + region.half_extents
    inside = np.all((local >= 0.0) & (local < region.size_m), axis=1)
    if not inside.any():
        return 0.0
    index = np.floor(local[inside] / region.size_m * cells_per_axis).astype(int)
    index = np.minimum(index, cells_per_axis - 1)
    occupied = np.unique(index[:, 0] * cells_per_axis[1] + index[:, 1]).size
    return occupied / total
