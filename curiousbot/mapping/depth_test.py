"""Depth testing of voxel centres against one depth image: the voxel map's label update.

Each voxel in an index box is transformed into the camera, projected to its nearest pixel
and its camera-z compared with the depth measured there:

    z < d - band           -> FREE     (the ray passed through it)
    d - band <= z <= d + band -> UNKNOWN (the surface itself: occupied, not free)
    z > d + band           -> UNKNOWN if it was UNEXPLORED (occluded), else unchanged
Voxels behind the camera, off the image, at pixels with invalid depth (0, NaN, inf, beyond
`max_depth_m`) and OUTSIDE voxels are left as they are.

Why our own kernel: OctoMap and Open3D ray-cast every pixel (OctoMap took 2.7 s per frame
here, see NOTES.md) and have no "unknown behind the surface" label; projecting voxels is
one pass over the frustum's voxels. `depth_test_numpy` is the readable reference;
`depth_test_numba` is the fast path with the same arithmetic in the same order, so the
two give identical labels (tested).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from curiousbot.mapping.labels import VoxelLabel

_UNEXPLORED = np.uint8(VoxelLabel.UNEXPLORED)
_FREE = np.uint8(VoxelLabel.FREE)
_UNKNOWN = np.uint8(VoxelLabel.UNKNOWN)
_OUTSIDE = np.uint8(VoxelLabel.OUTSIDE)
_MIN_Z_M = 1e-6

IndexBox = tuple[tuple[int, int, int], tuple[int, int, int]]


def depth_test_numpy(
    labels: NDArray[np.uint8],
    origin_m: NDArray[np.float64],
    voxel_size_m: float,
    box: IndexBox,
    camera_T_world: NDArray[np.float64],
    intrinsics: tuple[float, float, float, float],
    depth_m: NDArray[np.float32],
    max_depth_m: float,
    band_m: float,
) -> None:
    """Update `labels` in place for the voxels of `box` (reference implementation)."""
    (i0, j0, k0), (i1, j1, k1) = box
    fx, fy, cx, cy = intrinsics
    height, width = depth_m.shape
    r = camera_T_world
    x = (origin_m[0] + (np.arange(i0, i1, dtype=np.float64) + 0.5) * voxel_size_m)[:, None, None]
    y = (origin_m[1] + (np.arange(j0, j1, dtype=np.float64) + 0.5) * voxel_size_m)[None, :, None]
    z = (origin_m[2] + (np.arange(k0, k1, dtype=np.float64) + 0.5) * voxel_size_m)[None, None, :]
    xc = r[0, 0] * x + r[0, 1] * y + r[0, 2] * z + r[0, 3]
    yc = r[1, 0] * x + r[1, 1] * y + r[1, 2] * z + r[1, 3]
    zc = r[2, 0] * x + r[2, 1] * y + r[2, 2] * z + r[2, 3]
    in_front = zc > _MIN_Z_M
    safe_z = np.where(in_front, zc, 1.0)
    u = np.floor(fx * xc / safe_z + cx + 0.5)
    v = np.floor(fy * yc / safe_z + cy + 0.5)
    on_image = in_front & (u >= 0) & (u < width) & (v >= 0) & (v < height)
    ui = np.where(on_image, u, 0).astype(np.int64)
    vi = np.where(on_image, v, 0).astype(np.int64)
    d = depth_m[vi, ui].astype(np.float64)
    with np.errstate(invalid="ignore"):
        valid = on_image & (d > 0.0) & (d <= max_depth_m)
    block = labels[i0:i1, j0:j1, k0:k1]
    valid &= block != _OUTSIDE
    free = valid & (zc < d - band_m)
    surface = valid & ~free & (zc <= d + band_m)
    behind = valid & ~free & ~surface & (block == _UNEXPLORED)
    block[free] = _FREE
    block[surface | behind] = _UNKNOWN


@numba.njit(cache=True, inline="always")
def _clip_interval(lo: float, hi: float, a: float, b: float) -> tuple[float, float]:
    """Intersect [lo, hi] with {z : a + b * z >= 0}."""
    if b > 0.0:
        lo = max(lo, -a / b)
    elif b < 0.0:
        hi = min(hi, -a / b)
    elif a < 0.0:
        hi = lo - 1.0
    return lo, hi


@numba.njit(parallel=True, cache=True, nogil=True)
def _depth_test_kernel(
    labels: NDArray[np.uint8],
    ox: float,
    oy: float,
    oz: float,
    voxel_size_m: float,
    i0: int,
    i1: int,
    j0: int,
    j1: int,
    k0: int,
    k1: int,
    r: NDArray[np.float64],
    fx: float,
    fy: float,
    cx: float,
    cy: float,
    depth_m: NDArray[np.float32],
    max_depth_m: float,
    band_m: float,
) -> None:  # pragma: no cover - compiled
    height, width = depth_m.shape
    for i in numba.prange(i0, i1):
        x = ox + (i + 0.5) * voxel_size_m
        for j in range(j0, j1):
            y = oy + (j + 0.5) * voxel_size_m
            ax = r[0, 0] * x + r[0, 1] * y
            ay = r[1, 0] * x + r[1, 1] * y
            az = r[2, 0] * x + r[2, 1] * y
            # Speed only: the z range where this column can be in the frustum (camera
            # coordinates are affine in z), widened by two voxels; every voxel in it is
            # still tested exactly as in the reference.
            ex, ey, ez = ax + r[0, 3], ay + r[1, 3], az + r[2, 3]
            lo, hi = _clip_interval(-1e30, 1e30, ez, r[2, 2])
            lo, hi = _clip_interval(lo, hi, fx * ex + (cx + 0.5) * ez,
                                    fx * r[0, 2] + (cx + 0.5) * r[2, 2])
            lo, hi = _clip_interval(lo, hi, -(fx * ex + (cx + 0.5 - width) * ez),
                                    -(fx * r[0, 2] + (cx + 0.5 - width) * r[2, 2]))
            lo, hi = _clip_interval(lo, hi, fy * ey + (cy + 0.5) * ez,
                                    fy * r[1, 2] + (cy + 0.5) * r[2, 2])
            lo, hi = _clip_interval(lo, hi, -(fy * ey + (cy + 0.5 - height) * ez),
                                    -(fy * r[1, 2] + (cy + 0.5 - height) * r[2, 2]))
            if hi < lo:
                continue
            ka = k0
            kb = k1
            if lo > -1e29:
                ka = max(k0, int(math.floor((lo - oz) / voxel_size_m - 0.5)) - 2)
            if hi < 1e29:
                kb = min(k1, int(math.floor((hi - oz) / voxel_size_m - 0.5)) + 3)
            for k in range(ka, kb):
                z = oz + (k + 0.5) * voxel_size_m
                zc = az + r[2, 2] * z + r[2, 3]
                if zc <= _MIN_Z_M:
                    continue
                xc = ax + r[0, 2] * z + r[0, 3]
                u = math.floor(fx * xc / zc + cx + 0.5)
                if u < 0 or u >= width:
                    continue
                yc = ay + r[1, 2] * z + r[1, 3]
                v = math.floor(fy * yc / zc + cy + 0.5)
                if v < 0 or v >= height:
                    continue
                d = np.float64(depth_m[int(v), int(u)])
                if not (d > 0.0 and d <= max_depth_m):
                    continue
                label = labels[i, j, k]
                if label == 3:  # OUTSIDE
                    continue
                if zc < d - band_m:
                    labels[i, j, k] = 1  # FREE
                elif zc <= d + band_m or label == 0:
                    labels[i, j, k] = 2  # UNKNOWN: the surface, or occluded and never seen


def depth_test_numba(
    labels: NDArray[np.uint8],
    origin_m: NDArray[np.float64],
    voxel_size_m: float,
    box: IndexBox,
    camera_T_world: NDArray[np.float64],
    intrinsics: tuple[float, float, float, float],
    depth_m: NDArray[np.float32],
    max_depth_m: float,
    band_m: float,
) -> None:
    """Update `labels` in place for the voxels of `box` (compiled, parallel over x)."""
    (i0, j0, k0), (i1, j1, k1) = box
    fx, fy, cx, cy = intrinsics
    _depth_test_kernel(
        labels,
        float(origin_m[0]),
        float(origin_m[1]),
        float(origin_m[2]),
        float(voxel_size_m),
        i0,
        i1,
        j0,
        j1,
        k0,
        k1,
        np.ascontiguousarray(camera_T_world, dtype=np.float64),
        float(fx),
        float(fy),
        float(cx),
        float(cy),
        np.ascontiguousarray(depth_m, dtype=np.float32),
        float(max_depth_m),
        float(band_m),
    )
