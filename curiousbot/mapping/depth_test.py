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


def fill_dropouts(depth_m: NDArray[np.float32], max_depth_m: float) -> NDArray[np.float32]:
    """Depth with isolated dropouts filled: an invalid pixel whose four neighbours are all
    valid takes their minimum (the nearest, so no space is called free that might not be).

    RGB-D sensors drop single pixels at random; left as they are, they would stop the fast
    path from deciding whole blocks. Applied before either kernel, so both see the same.
    """
    depth = np.asarray(depth_m, dtype=np.float32)
    with np.errstate(invalid="ignore"):
        valid = (depth > 0) & (depth <= max_depth_m)
    if valid.all() or not valid.any():
        return depth
    inner = ~valid[1:-1, 1:-1]
    for neighbour in (valid[:-2, 1:-1], valid[2:, 1:-1], valid[1:-1, :-2], valid[1:-1, 2:]):
        inner &= neighbour
    if not inner.any():
        return depth
    rows, cols = np.nonzero(inner)
    rows += 1
    cols += 1
    nearest = np.minimum(np.minimum(depth[rows - 1, cols], depth[rows + 1, cols]),
                         np.minimum(depth[rows, cols - 1], depth[rows, cols + 1]))
    filled = depth.copy()
    filled[rows, cols] = nearest
    return filled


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


@numba.njit(parallel=True, cache=True, nogil=True)
def _tile_bounds(
    depth_m: NDArray[np.float32], max_depth_m: float, tile: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:  # pragma: no cover - compiled
    """Per tile of `tile` x `tile` pixels: min and max depth; -1 and +inf if any is invalid."""
    height, width = depth_m.shape
    rows, cols = (height + tile - 1) // tile, (width + tile - 1) // tile
    tile_min = np.empty((rows, cols))
    tile_max = np.empty((rows, cols))
    for tv in numba.prange(rows):
        for tu in range(cols):
            lo, hi = np.inf, -np.inf
            for v in range(tv * tile, min((tv + 1) * tile, height)):
                for u in range(tu * tile, min((tu + 1) * tile, width)):
                    d = np.float64(depth_m[v, u])
                    if d > 0.0 and d <= max_depth_m:
                        lo = min(lo, d)
                        hi = max(hi, d)
                    else:
                        lo, hi = -1.0, np.inf
            tile_min[tv, tu] = lo
            tile_max[tv, tu] = hi
    return tile_min, tile_max


@numba.njit(cache=True, nogil=True, inline="always")
def _test_voxel(
    labels: NDArray[np.uint8], i: int, j: int, k: int, zc: float, xc: float, yc: float,
    fx: float, fy: float, cx: float, cy: float, depth_m: NDArray[np.float32],
    max_depth_m: float, band_m: float,
) -> None:  # pragma: no cover - compiled
    height, width = depth_m.shape
    if zc <= _MIN_Z_M:
        return
    u = math.floor(fx * xc / zc + cx + 0.5)
    if u < 0 or u >= width:
        return
    v = math.floor(fy * yc / zc + cy + 0.5)
    if v < 0 or v >= height:
        return
    d = np.float64(depth_m[int(v), int(u)])
    if not (d > 0.0 and d <= max_depth_m):
        return
    label = labels[i, j, k]
    if label == 3:  # OUTSIDE
        return
    if zc < d - band_m:
        labels[i, j, k] = 1  # FREE
    elif zc <= d + band_m or label == 0:
        labels[i, j, k] = 2  # UNKNOWN: the surface, or occluded and never seen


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
    tile_min: NDArray[np.float64],
    tile_max: NDArray[np.float64],
    tile: int,
    block: int,
) -> None:  # pragma: no cover - compiled
    height, width = depth_m.shape
    nbi = (i1 - i0 + block - 1) // block
    nbj = (j1 - j0 + block - 1) // block
    nbk = (k1 - k0 + block - 1) // block
    for bi in numba.prange(nbi):
        a0 = i0 + bi * block
        a1 = min(a0 + block, i1)
        for bj in range(nbj):
            b0 = j0 + bj * block
            b1 = min(b0 + block, j1)
            for bk in range(nbk):
                c0 = k0 + bk * block
                c1 = min(c0 + block, k1)
                # Speed only: a block whose voxel centres all project onto valid pixels
                # and lie wholly in front of (or behind) every depth they can meet is
                # decided at once, exactly as the per-voxel test would (centres are a
                # box, so their projections and camera z stay within the corners').
                in_front = True
                zmin, zmax = np.inf, -np.inf
                umin, umax, vmin, vmax = np.inf, -np.inf, np.inf, -np.inf
                for ci in (a0, a1 - 1):
                    x = ox + (ci + 0.5) * voxel_size_m
                    for cj in (b0, b1 - 1):
                        y = oy + (cj + 0.5) * voxel_size_m
                        for ck in (c0, c1 - 1):
                            z = oz + (ck + 0.5) * voxel_size_m
                            zc = r[2, 0] * x + r[2, 1] * y + r[2, 2] * z + r[2, 3]
                            if zc <= _MIN_Z_M:
                                in_front = False
                                continue
                            xc = r[0, 0] * x + r[0, 1] * y + r[0, 2] * z + r[0, 3]
                            yc = r[1, 0] * x + r[1, 1] * y + r[1, 2] * z + r[1, 3]
                            u = fx * xc / zc + cx
                            v = fy * yc / zc + cy
                            zmin, zmax = min(zmin, zc), max(zmax, zc)
                            umin, umax = min(umin, u), max(umax, u)
                            vmin, vmax = min(vmin, v), max(vmax, v)
                decided = False
                if in_front:
                    pu0 = math.floor(umin + 0.5) - 1
                    pu1 = math.floor(umax + 0.5) + 1
                    pv0 = math.floor(vmin + 0.5) - 1
                    pv1 = math.floor(vmax + 0.5) + 1
                    if pu1 < 0 or pv1 < 0 or pu0 >= width or pv0 >= height:
                        decided = True  # wholly off the image: nothing to update
                    elif pu0 >= 0 and pv0 >= 0 and pu1 < width and pv1 < height:
                        dmin, dmax = np.inf, -np.inf
                        for tv in range(int(pv0) // tile, int(pv1) // tile + 1):
                            for tu in range(int(pu0) // tile, int(pu1) // tile + 1):
                                dmin = min(dmin, tile_min[tv, tu])
                                dmax = max(dmax, tile_max[tv, tu])
                        if zmax + 1e-6 < dmin - band_m:
                            for i in range(a0, a1):
                                for j in range(b0, b1):
                                    for k in range(c0, c1):
                                        if labels[i, j, k] != 3:
                                            labels[i, j, k] = 1
                            decided = True
                        elif zmin - 1e-6 > dmax + band_m:
                            for i in range(a0, a1):
                                for j in range(b0, b1):
                                    for k in range(c0, c1):
                                        if labels[i, j, k] == 0:
                                            labels[i, j, k] = 2
                            decided = True
                if decided:
                    continue
                for i in range(a0, a1):
                    x = ox + (i + 0.5) * voxel_size_m
                    for j in range(b0, b1):
                        y = oy + (j + 0.5) * voxel_size_m
                        ax = r[0, 0] * x + r[0, 1] * y
                        ay = r[1, 0] * x + r[1, 1] * y
                        az = r[2, 0] * x + r[2, 1] * y
                        for k in range(c0, c1):
                            z = oz + (k + 0.5) * voxel_size_m
                            zc = az + r[2, 2] * z + r[2, 3]
                            xc = ax + r[0, 2] * z + r[0, 3]
                            yc = ay + r[1, 2] * z + r[1, 3]
                            _test_voxel(labels, i, j, k, zc, xc, yc, fx, fy, cx, cy, depth_m,
                                        max_depth_m, band_m)


_TILE_PX = 8
_BLOCK_VOXELS = 4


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
    """Update `labels` in place for the voxels of `box` (compiled, parallel over x).

    Blocks of 4^3 voxels that lie wholly in front of (or behind) the depth in the 8 x 8
    pixel tiles they project to are decided at once; the rest are tested voxel by voxel.
    """
    (i0, j0, k0), (i1, j1, k1) = box
    fx, fy, cx, cy = intrinsics
    depth = np.ascontiguousarray(depth_m, dtype=np.float32)
    tile_min, tile_max = _tile_bounds(depth, float(max_depth_m), _TILE_PX)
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
        depth,
        float(max_depth_m),
        float(band_m),
        tile_min,
        tile_max,
        _TILE_PX,
        _BLOCK_VOXELS,
    )
