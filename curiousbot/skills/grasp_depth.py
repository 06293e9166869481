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


def covered_fraction(
    points: ArrayLike,
    region: Rectangle,
    cell_m: float = 0.03,
    hole: Rectangle | None = None,
) -> float:
    """Share of a rectangle's floor cells (`cell_m` squares) holding at least one point:
    how much of a surface a view saw there (0 when the rectangle is empty). Cells whose
    middle lies in `hole` do not count (a ring: the skirt of a cloth round what it hides)."""
    xy = np.asarray(points, dtype=np.float64).reshape(-1, 3)[:, :2]
    cells_per_axis = np.maximum(1, np.ceil(region.size_m / cell_m).astype(int))
    u = (np.arange(cells_per_axis[0]) + 0.5) / cells_per_axis[0] * region.size_m[0]
    v = (np.arange(cells_per_axis[1]) + 0.5) / cells_per_axis[1] * region.size_m[1]
    grid = np.stack(np.meshgrid(u, v, indexing="ij"), axis=-1).reshape(-1, 2)
    middles = region.center_xy + (grid - region.half_extents) @ region.axes
    counted = np.ones(len(middles), dtype=bool) if hole is None else ~hole.contains(middles)
    total = int(np.count_nonzero(counted))
    local = region.local_xy(xy) + region.half_extents
    inside = np.all((local >= 0.0) & (local < region.size_m), axis=1)
    if not inside.any() or total == 0:
        return 0.0
    index = np.floor(local[inside] / region.size_m * cells_per_axis).astype(int)
    index = np.minimum(index, cells_per_axis - 1)
    flat = np.unique(index[:, 0] * cells_per_axis[1] + index[:, 1])
    return int(np.count_nonzero(counted[flat])) / total


def seen_free_fraction(
    views: Iterable[tuple[Frame, ArrayLike]],
    region: Rectangle,
    heights_m: tuple[float, ...] = (0.1, 0.45),
    spacing_m: float = 0.1,
    margin_m: float = 0.05,
) -> float:
    """Share of sample points over `region` (a grid at `heights_m`) that some view saw
    through: the point projects into the image and the depth there lies beyond it. What no
    view saw through is unknown (behind something, out of view), not free."""
    cells = np.maximum(1, np.round(region.size_m / spacing_m).astype(int))
    u = (np.arange(cells[0]) + 0.5) / cells[0] * region.size_m[0] - region.half_extents[0]
    v = (np.arange(cells[1]) + 0.5) / cells[1] * region.size_m[1] - region.half_extents[1]
    grid = np.stack(np.meshgrid(u, v, indexing="ij"), axis=-1).reshape(-1, 2)
    xy = region.center_xy + grid @ region.axes
    samples = np.concatenate([np.column_stack([xy, np.full(len(xy), h)]) for h in heights_m])
    free = np.zeros(len(samples), dtype=bool)
    for frame, world_T_camera in views:
        pose = np.asarray(world_T_camera, dtype=np.float64)
        camera = (samples - pose[:3, 3]) @ pose[:3, :3]
        z = camera[:, 2]
        k = frame.intrinsics
        with np.errstate(divide="ignore", invalid="ignore"):
            cols = np.round(camera[:, 0] / z * k.fx + k.cx)
            rows = np.round(camera[:, 1] / z * k.fy + k.cy)
        inside = (z > 0.1) & (cols >= 0) & (cols < k.width) & (rows >= 0) & (rows < k.height)
        index = np.flatnonzero(inside)
        depth = np.asarray(frame.depth_m)[rows[index].astype(int), cols[index].astype(int)]
        free[index[(depth > 0.0) & (depth > z[index] + margin_m)]] = True
    return float(np.mean(free))
