"""Depth testing of voxel centres against one depth image: the voxel map's label update.

Each voxel in an index box is transformed into the camera, projected to its nearest pixel
and its camera-z compared with the depth measured there:

    z < d - band           -> FREE     (the ray passed through it)
    d - band <= z <= d + band -> UNKNOWN (the surface itself: occupied, not free)
    d + band < z <= min(d + unknown_depth, far) -> UNKNOWN if it was UNEXPLORED (occluded)
    farther behind          -> unchanged (too far behind the surface to say)
`far` is the frustum's far cut (the farthest valid depth in the image plus one band): no
voxel beyond it changes, so the index box may be any box holding the frustum.
Voxels behind the camera, off the image, at pixels with invalid depth (0, NaN, inf, beyond
`max_depth_m`) and OUTSIDE voxels are left as they are.

Why our own kernel: OctoMap and Open3D ray-cast every pixel (OctoMap's insertPointCloud
took 0.9-1.4 s per 640x480 frame at 2 cm here, about 50 x this kernel on the same
frames: docs/mapping.md, benchmarks/perception.py) and have no "unknown behind the
surface" label; projecting voxels is one pass over the frustum's voxels.
`depth_test_numpy` is the readable reference; `depth_test_numba` is the fast path with
the same arithmetic in the same order, so the two give identical labels (tested).
"""

from __future__ import annotations

import math
import os

import numba
import numpy as np
from numpy.typing import NDArray

from curiousbot.mapping.labels import VoxelLabel

if "NUMBA_THREADING_LAYER" not in os.environ:
    # OpenMP workers spin while they wait: on a 2-core laptop that also renders and steps
    # physics, the 2-thread kernel ran 3x slower than 1 thread (benchmarks/perception.py).
    # The workqueue layer sleeps instead. It is not meant for parallel kernels launched
    # from several Python threads at once; set NUMBA_THREADING_LAYER to choose another.
    numba.config.THREADING_LAYER = "workqueue"  # type: ignore[attr-defined]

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
    nearest = np.minimum(
        np.minimum(depth[rows - 1, cols], depth[rows + 1, cols]),
        np.minimum(depth[rows, cols - 1], depth[rows, cols + 1]),
    )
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
    unknown_depth_m: float = math.inf,
    far_m: float = math.inf,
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
    behind = (
        valid
        & ~free
        & ~surface
        & (zc <= d + unknown_depth_m)
        & (zc <= far_m)
        & (block == _UNEXPLORED)
    )
    block[free] = _FREE
    block[surface | behind] = _UNKNOWN


@numba.njit(parallel=True, cache=True, nogil=True)
def _tile_bounds(
    depth_m: NDArray[np.float32], max_depth_m: float, tile: int
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:  # pragma: no cover
    """Per tile of `tile` x `tile` pixels: min and max depth (-1 and +inf if any pixel is
    invalid), and whether any pixel is valid."""
    height, width = depth_m.shape
    rows, cols = (height + tile - 1) // tile, (width + tile - 1) // tile
    tile_min = np.empty((rows, cols))
    tile_max = np.empty((rows, cols))
    tile_any = np.zeros((rows, cols), dtype=np.bool_)
    for tv in numba.prange(rows):
        for tu in range(cols):
            lo, hi = np.inf, -np.inf
            some = False
            for v in range(tv * tile, min((tv + 1) * tile, height)):
                for u in range(tu * tile, min((tu + 1) * tile, width)):
                    d = np.float64(depth_m[v, u])
                    if d > 0.0 and d <= max_depth_m:
                        lo = min(lo, d)
                        hi = max(hi, d)
                        some = True
                    else:
                        lo, hi = -1.0, np.inf
            tile_min[tv, tu] = lo
            tile_max[tv, tu] = hi
            tile_any[tv, tu] = some
    return tile_min, tile_max, tile_any


@numba.njit(cache=True, nogil=True, inline="always")
def _test_voxel(
    labels: NDArray[np.uint8],
    i: int,
    j: int,
    k: int,
    zc: float,
    xc: float,
    yc: float,
    fx: float,
    fy: float,
    cx: float,
    cy: float,
    depth_m: NDArray[np.float32],
    max_depth_m: float,
    band_m: float,
    unknown_depth_m: float,
    far_m: float,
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
    elif zc <= d + band_m or (label == 0 and zc <= d + unknown_depth_m and zc <= far_m):
        labels[i, j, k] = 2  # UNKNOWN: the surface, or occluded and never seen


_UNDECIDED, _SKIP, _ALL_FREE, _ALL_BEHIND = 0, 1, 2, 3


@numba.njit(cache=True, nogil=True)
def _classify_block(
    a0: int,
    a1: int,
    b0: int,
    b1: int,
    c0: int,
    c1: int,
    ox: float,
    oy: float,
    oz: float,
    voxel_size_m: float,
    r: NDArray[np.float64],
    fx: float,
    fy: float,
    cx: float,
    cy: float,
    width: int,
    height: int,
    band_m: float,
    unknown_depth_m: float,
    far_m: float,
    tile_min: NDArray[np.float64],
    tile_max: NDArray[np.float64],
    tile_any: NDArray[np.bool_],
    tile: int,
) -> int:  # pragma: no cover - compiled
    """How every voxel of the block [a0, a1) x [b0, b1) x [c0, c1) would be tested.

    Speed only: the voxel centres form a box, so their camera z and projections stay
    within those of the 8 corner centres. A block wholly off the image (or behind the
    camera) is skipped; one whose centres all project onto valid pixels and lie wholly in
    front of (behind) every depth in the 8 x 8 pixel tiles they cover is all FREE (all
    behind); the per-voxel test would decide each voxel the same way.
    """
    behind_camera = 0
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
                    behind_camera += 1
                    continue
                xc = r[0, 0] * x + r[0, 1] * y + r[0, 2] * z + r[0, 3]
                yc = r[1, 0] * x + r[1, 1] * y + r[1, 2] * z + r[1, 3]
                u = fx * xc / zc + cx
                v = fy * yc / zc + cy
                zmin, zmax = min(zmin, zc), max(zmax, zc)
                umin, umax = min(umin, u), max(umax, u)
                vmin, vmax = min(vmin, v), max(vmax, v)
    if behind_camera == 8:
        return _SKIP
    if behind_camera:
        return _UNDECIDED
    if zmin - 1e-6 > far_m:
        return _SKIP  # beyond the frustum's far cut: no voxel of it is updated
    pu0 = math.floor(umin + 0.5) - 1
    pu1 = math.floor(umax + 0.5) + 1
    pv0 = math.floor(vmin + 0.5) - 1
    pv1 = math.floor(vmax + 0.5) + 1
    if pu1 < 0 or pv1 < 0 or pu0 >= width or pv0 >= height:
        return _SKIP
    some_valid = False
    for tv in range(max(int(pv0), 0) // tile, min(int(pv1), height - 1) // tile + 1):
        for tu in range(max(int(pu0), 0) // tile, min(int(pu1), width - 1) // tile + 1):
            some_valid |= tile_any[tv, tu]
    if not some_valid:
        return _SKIP  # every pixel it can reach has no depth: nothing to update
    if pu0 < 0 or pv0 < 0 or pu1 >= width or pv1 >= height:
        return _UNDECIDED
    dmin, dmax = np.inf, -np.inf
    for tv in range(int(pv0) // tile, int(pv1) // tile + 1):
        for tu in range(int(pu0) // tile, int(pu1) // tile + 1):
            dmin = min(dmin, tile_min[tv, tu])
            dmax = max(dmax, tile_max[tv, tu])
    if zmax + 1e-6 < dmin - band_m:
        return _ALL_FREE
    if zmin - 1e-6 > dmax + unknown_depth_m:
        return _SKIP  # too far behind every surface it can meet
    if zmin - 1e-6 > dmax + band_m and zmax + 1e-6 < dmin + unknown_depth_m and zmax + 1e-6 < far_m:
        return _ALL_BEHIND
    return _UNDECIDED


@numba.njit(cache=True, nogil=True)
def _fill_block(
    labels: NDArray[np.uint8], a0: int, a1: int, b0: int, b1: int, c0: int, c1: int, kind: int
) -> None:  # pragma: no cover - compiled
    if kind == _ALL_FREE:  # everything but OUTSIDE becomes FREE
        for i in range(a0, a1):
            for j in range(b0, b1):
                row = labels[i, j]
                for k in range(c0, c1):
                    row[k] = np.uint8(3) if row[k] == 3 else np.uint8(1)
    else:  # UNEXPLORED becomes UNKNOWN, the rest stays
        for i in range(a0, a1):
            for j in range(b0, b1):
                row = labels[i, j]
                for k in range(c0, c1):
                    row[k] = np.uint8(2) if row[k] == 0 else row[k]


@numba.njit(cache=True, nogil=True)
def _test_block_voxels(
    labels: NDArray[np.uint8],
    a0: int,
    a1: int,
    b0: int,
    b1: int,
    c0: int,
    c1: int,
    ox: float,
    oy: float,
    oz: float,
    voxel_size_m: float,
    r: NDArray[np.float64],
    fx: float,
    fy: float,
    cx: float,
    cy: float,
    depth_m: NDArray[np.float32],
    max_depth_m: float,
    band_m: float,
    unknown_depth_m: float,
    far_m: float,
) -> None:  # pragma: no cover - compiled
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
                _test_voxel(
                    labels,
                    i,
                    j,
                    k,
                    zc,
                    xc,
                    yc,
                    fx,
                    fy,
                    cx,
                    cy,
                    depth_m,
                    max_depth_m,
                    band_m,
                    unknown_depth_m,
                    far_m,
                )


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
    unknown_depth_m: float,
    far_m: float,
    tile_min: NDArray[np.float64],
    tile_max: NDArray[np.float64],
    tile_any: NDArray[np.bool_],
    tile: int,
    block: int,
    levels: int,
) -> None:  # pragma: no cover - compiled
    """Two levels of blocks: super-blocks of (block * levels)^3, then blocks, then voxels."""
    height, width = depth_m.shape
    big = block * levels
    nbi = (i1 - i0 + big - 1) // big
    nbj = (j1 - j0 + big - 1) // big
    nbk = (k1 - k0 + big - 1) // big
    for flat in numba.prange(nbi * nbj):
        bi, bj = flat // nbj, flat % nbj
        a0 = i0 + bi * big
        a1 = min(a0 + big, i1)
        b0 = j0 + bj * big
        b1 = min(b0 + big, j1)
        for bk in range(nbk):
            c0 = k0 + bk * big
            c1 = min(c0 + big, k1)
            kind = _classify_block(
                a0,
                a1,
                b0,
                b1,
                c0,
                c1,
                ox,
                oy,
                oz,
                voxel_size_m,
                r,
                fx,
                fy,
                cx,
                cy,
                width,
                height,
                band_m,
                unknown_depth_m,
                far_m,
                tile_min,
                tile_max,
                tile_any,
                tile,
            )
            if kind == _SKIP:
                continue
            if kind != _UNDECIDED:
                _fill_block(labels, a0, a1, b0, b1, c0, c1, kind)
                continue
            for sa in range(a0, a1, block):
                sa1 = min(sa + block, a1)
                for sb in range(b0, b1, block):
                    sb1 = min(sb + block, b1)
                    for sc in range(c0, c1, block):
                        sc1 = min(sc + block, c1)
                        sub = _classify_block(
                            sa,
                            sa1,
                            sb,
                            sb1,
                            sc,
                            sc1,
                            ox,
                            oy,
                            oz,
                            voxel_size_m,
                            r,
                            fx,
                            fy,
                            cx,
                            cy,
                            width,
                            height,
                            band_m,
                            unknown_depth_m,
                            far_m,
                            tile_min,
                            tile_max,
                            tile_any,
                            tile,
                        )
                        if sub == _SKIP:
                            continue
                        if sub != _UNDECIDED:
                            _fill_block(labels, sa, sa1, sb, sb1, sc, sc1, sub)
                            continue
                        _test_block_voxels(
                            labels,
                            sa,
                            sa1,
                            sb,
                            sb1,
                            sc,
                            sc1,
                            ox,
                            oy,
                            oz,
                            voxel_size_m,
                            r,
                            fx,
                            fy,
                            cx,
                            cy,
                            depth_m,
                            max_depth_m,
                            band_m,
                            unknown_depth_m,
                            far_m,
                        )


_TILE_PX = 8
_BLOCK_VOXELS = 4
_BLOCK_LEVELS = 4  # super-blocks of 16^3 voxels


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
    unknown_depth_m: float = math.inf,
    far_m: float = math.inf,
) -> None:
    """Update `labels` in place for the voxels of `box` (compiled, parallel over x).

    Blocks of 16^3, then 4^3 voxels that are off the image, or wholly in front of (or
    behind) the depth in the 8 x 8 pixel tiles they project to, are decided at once; the
    rest are tested voxel by voxel.
    """
    (i0, j0, k0), (i1, j1, k1) = box
    fx, fy, cx, cy = intrinsics
    depth = np.ascontiguousarray(depth_m, dtype=np.float32)
    tile_min, tile_max, tile_any = _tile_bounds(depth, float(max_depth_m), _TILE_PX)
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
        float(unknown_depth_m),
        float(far_m),
        tile_min,
        tile_max,
        tile_any,
        _TILE_PX,
        _BLOCK_VOXELS,
        _BLOCK_LEVELS,
    )
