"""Depth testing of voxel centers against one depth image: the voxel map's label update.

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

Why our own kernel: OctoMap and Open3D ray-cast every pixel and have no "unknown behind
the surface" label; projecting voxels is one pass over the frustum's voxels (the
comparison is in docs/mapping.md). `depth_test_numpy` is the readable reference;
`depth_test_numba` is the fast path with the same arithmetic in the same order (the
projection is `curiousbot.geometry.project` in both), so the two give identical labels
(tested). The compiled kernels take their settings as named tuples: `DepthBands` (the
thresholds above), the grid's placement, the pixel tiles and the camera's `Pinhole`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import NamedTuple, cast

import numba
import numpy as np
from numpy.typing import NDArray

from curiousbot.geometry import Pinhole, project
from curiousbot.mapping.labels import VoxelLabel

if "NUMBA_THREADING_LAYER" not in os.environ:
    # OpenMP workers spin while they wait: on a 2-core laptop that also renders and steps
    # physics, the 2-thread kernel ran several times slower than 1 thread (docs/mapping.md).
    # The workqueue layer sleeps instead. It is not meant for parallel kernels launched
    # from several Python threads at once; set NUMBA_THREADING_LAYER to choose another.
    numba.config.THREADING_LAYER = "workqueue"  # type: ignore[attr-defined]

_UNEXPLORED = np.uint8(VoxelLabel.UNEXPLORED)
_FREE = np.uint8(VoxelLabel.FREE)
_UNKNOWN = np.uint8(VoxelLabel.UNKNOWN)
_OUTSIDE = np.uint8(VoxelLabel.OUTSIDE)
_MIN_Z_M = 1e-6

IndexBox = tuple[tuple[int, int, int], tuple[int, int, int]]

# The one projection formula, compiled for the kernels below.
_project = cast(
    Callable[[Pinhole, float, float, float], tuple[float, float]],
    numba.njit(cache=True, nogil=True, inline="always")(project),
)


class DepthBands(NamedTuple):
    """The depth test's thresholds, metres (see the module docstring)."""

    max_depth_m: float  # deeper pixels are invalid
    band_m: float  # half-thickness of the measured surface
    unknown_depth_m: float  # how far behind the surface occluded voxels become UNKNOWN
    far_m: float  # the frustum's far cut


class _GridPlacement(NamedTuple):
    """Where the grid lies: voxel (i, j, k) has its center at origin + (index + 0.5) * size."""

    x_m: float
    y_m: float
    z_m: float
    voxel_size_m: float


class _Tiles(NamedTuple):
    """Depth bounds per `size_px` x `size_px` pixel tile (see `_tile_bounds`)."""

    min_m: NDArray[np.float64]
    max_m: NDArray[np.float64]
    any_valid: NDArray[np.bool_]
    size_px: int
    height_px: int
    width_px: int


def fill_dropouts(depth_m: NDArray[np.float32], max_depth_m: float) -> NDArray[np.float32]:
    """Depth with isolated dropouts filled: an invalid pixel whose four neighbors are all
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
    for neighbor in (valid[:-2, 1:-1], valid[2:, 1:-1], valid[1:-1, :-2], valid[1:-1, 2:]):
        inner &= neighbor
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
    """Update `labels` in place for the voxels of `box` (reference implementation).

    `intrinsics` is (fx, fy, cx, cy), e.g. a `Pinhole`.
    """
    (i0, j0, k0), (i1, j1, k1) = box
    pinhole = Pinhole(*intrinsics)
    height, width = depth_m.shape
    r = camera_T_world
    x = (origin_m[0] + (np.arange(i0, i1, dtype=np.float64) + 0.5) * voxel_size_m)[:, None, None]
    y = (origin_m[1] + (np.arange(j0, j1, dtype=np.float64) + 0.5) * voxel_size_m)[None, :, None]
    z = (origin_m[2] + (np.arange(k0, k1, dtype=np.float64) + 0.5) * voxel_size_m)[None, None, :]
    xc = r[0, 0] * x + r[0, 1] * y + r[0, 2] * z + r[0, 3]
    yc = r[1, 0] * x + r[1, 1] * y + r[1, 2] * z + r[1, 3]
    zc = r[2, 0] * x + r[2, 1] * y + r[2, 2] * z + r[2, 3]
    in_front = zc > _MIN_Z_M
    u, v = project(pinhole, xc, yc, np.where(in_front, zc, 1.0))
    u = np.floor(u + 0.5)
    v = np.floor(v + 0.5)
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
    camera_m: tuple[float, float, float],
    pinhole: Pinhole,
    depth_m: NDArray[np.float32],
    bands: DepthBands,
) -> None:  # pragma: no cover - compiled
    """The depth test of voxel (i, j, k), whose center is at `camera_m` in the camera."""
    xc, yc, zc = camera_m
    height, width = depth_m.shape
    if zc <= _MIN_Z_M:
        return
    u, v = _project(pinhole, xc, yc, zc)
    col = math.floor(u + 0.5)
    if col < 0 or col >= width:
        return
    row = math.floor(v + 0.5)
    if row < 0 or row >= height:
        return
    d = np.float64(depth_m[int(row), int(col)])
    if not (d > 0.0 and d <= bands.max_depth_m):
        return
    label = labels[i, j, k]
    if label == _OUTSIDE:
        return
    if zc < d - bands.band_m:
        labels[i, j, k] = _FREE
    elif zc <= d + bands.band_m or (
        label == _UNEXPLORED and zc <= d + bands.unknown_depth_m and zc <= bands.far_m
    ):
        labels[i, j, k] = _UNKNOWN  # the surface, or occluded and never seen


_UNDECIDED, _SKIP, _ALL_FREE, _ALL_BEHIND = 0, 1, 2, 3


@numba.njit(cache=True, nogil=True)
def _classify_block(
    block: IndexBox,
    grid: _GridPlacement,
    r: NDArray[np.float64],
    pinhole: Pinhole,
    bands: DepthBands,
    tiles: _Tiles,
) -> int:  # pragma: no cover - compiled
    """How every voxel of the block [a0, a1) x [b0, b1) x [c0, c1) would be tested.

    Speed only: the voxel centers form a box, so their camera z and projections stay
    within those of the 8 corner centers. A block wholly off the image (or behind the
    camera) is skipped; one whose centers all project onto valid pixels and lie wholly in
    front of (behind) every depth in the 8 x 8 pixel tiles they cover is all FREE (all
    behind); the per-voxel test would decide each voxel the same way.
    """
    (a0, b0, c0), (a1, b1, c1) = block
    size = grid.voxel_size_m
    width, height, tile = tiles.width_px, tiles.height_px, tiles.size_px
    behind_camera = 0
    zmin, zmax = np.inf, -np.inf
    umin, umax, vmin, vmax = np.inf, -np.inf, np.inf, -np.inf
    for ci in (a0, a1 - 1):
        x = grid.x_m + (ci + 0.5) * size
        for cj in (b0, b1 - 1):
            y = grid.y_m + (cj + 0.5) * size
            for ck in (c0, c1 - 1):
                z = grid.z_m + (ck + 0.5) * size
                zc = r[2, 0] * x + r[2, 1] * y + r[2, 2] * z + r[2, 3]
                if zc <= _MIN_Z_M:
                    behind_camera += 1
                    continue
                xc = r[0, 0] * x + r[0, 1] * y + r[0, 2] * z + r[0, 3]
                yc = r[1, 0] * x + r[1, 1] * y + r[1, 2] * z + r[1, 3]
                u, v = _project(pinhole, xc, yc, zc)
                zmin, zmax = min(zmin, zc), max(zmax, zc)
                umin, umax = min(umin, u), max(umax, u)
                vmin, vmax = min(vmin, v), max(vmax, v)
    if behind_camera == 8:
        return _SKIP
    if behind_camera:
        return _UNDECIDED
    if zmin - 1e-6 > bands.far_m:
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
            some_valid |= tiles.any_valid[tv, tu]
    if not some_valid:
        return _SKIP  # every pixel it can reach has no depth: nothing to update
    if pu0 < 0 or pv0 < 0 or pu1 >= width or pv1 >= height:
        return _UNDECIDED
    dmin, dmax = np.inf, -np.inf
    for tv in range(int(pv0) // tile, int(pv1) // tile + 1):
        for tu in range(int(pu0) // tile, int(pu1) // tile + 1):
            dmin = min(dmin, tiles.min_m[tv, tu])
            dmax = max(dmax, tiles.max_m[tv, tu])
    if zmax + 1e-6 < dmin - bands.band_m:
        return _ALL_FREE
    if zmin - 1e-6 > dmax + bands.unknown_depth_m:
        return _SKIP  # too far behind every surface it can meet
    if (
        zmin - 1e-6 > dmax + bands.band_m
        and zmax + 1e-6 < dmin + bands.unknown_depth_m
        and zmax + 1e-6 < bands.far_m
    ):
        return _ALL_BEHIND
    return _UNDECIDED


@numba.njit(cache=True, nogil=True)
def _fill_block(labels: NDArray[np.uint8], block: IndexBox, kind: int) -> None:  # pragma: no cover
    (a0, b0, c0), (a1, b1, c1) = block
    if kind == _ALL_FREE:  # everything but OUTSIDE becomes FREE
        for i in range(a0, a1):
            for j in range(b0, b1):
                row = labels[i, j]
                for k in range(c0, c1):
                    row[k] = _OUTSIDE if row[k] == _OUTSIDE else _FREE
    else:  # UNEXPLORED becomes UNKNOWN, the rest stays
        for i in range(a0, a1):
            for j in range(b0, b1):
                row = labels[i, j]
                for k in range(c0, c1):
                    row[k] = _UNKNOWN if row[k] == _UNEXPLORED else row[k]


@numba.njit(cache=True, nogil=True)
def _test_block_voxels(
    labels: NDArray[np.uint8],
    block: IndexBox,
    grid: _GridPlacement,
    r: NDArray[np.float64],
    pinhole: Pinhole,
    depth_m: NDArray[np.float32],
    bands: DepthBands,
) -> None:  # pragma: no cover - compiled
    (a0, b0, c0), (a1, b1, c1) = block
    size = grid.voxel_size_m
    for i in range(a0, a1):
        x = grid.x_m + (i + 0.5) * size
        for j in range(b0, b1):
            y = grid.y_m + (j + 0.5) * size
            ax = r[0, 0] * x + r[0, 1] * y
            ay = r[1, 0] * x + r[1, 1] * y
            az = r[2, 0] * x + r[2, 1] * y
            for k in range(c0, c1):
                z = grid.z_m + (k + 0.5) * size
                zc = az + r[2, 2] * z + r[2, 3]
                xc = ax + r[0, 2] * z + r[0, 3]
                yc = ay + r[1, 2] * z + r[1, 3]
                _test_voxel(labels, i, j, k, (xc, yc, zc), pinhole, depth_m, bands)


@numba.njit(parallel=True, cache=True, nogil=True)
def _depth_test_kernel(
    labels: NDArray[np.uint8],
    box: IndexBox,
    grid: _GridPlacement,
    r: NDArray[np.float64],
    pinhole: Pinhole,
    depth_m: NDArray[np.float32],
    bands: DepthBands,
    tiles: _Tiles,
    block: int,
    levels: int,
) -> None:  # pragma: no cover - compiled
    """Two levels of blocks: super-blocks of (block * levels)^3, then blocks, then voxels."""
    (i0, j0, k0), (i1, j1, k1) = box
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
            outer = ((a0, b0, c0), (a1, b1, c1))
            kind = _classify_block(outer, grid, r, pinhole, bands, tiles)
            if kind == _SKIP:
                continue
            if kind != _UNDECIDED:
                _fill_block(labels, outer, kind)
                continue
            for sa in range(a0, a1, block):
                sa1 = min(sa + block, a1)
                for sb in range(b0, b1, block):
                    sb1 = min(sb + block, b1)
                    for sc in range(c0, c1, block):
                        sc1 = min(sc + block, c1)
                        inner = ((sa, sb, sc), (sa1, sb1, sc1))
                        sub = _classify_block(inner, grid, r, pinhole, bands, tiles)
                        if sub == _SKIP:
                            continue
                        if sub != _UNDECIDED:
                            _fill_block(labels, inner, sub)
                            continue
                        _test_block_voxels(labels, inner, grid, r, pinhole, depth_m, bands)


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
    rest are tested voxel by voxel. Arguments as for `depth_test_numpy`.
    """
    (i0, j0, k0), (i1, j1, k1) = box
    depth = np.ascontiguousarray(depth_m, dtype=np.float32)
    height, width = depth.shape
    tiles = _Tiles(*_tile_bounds(depth, float(max_depth_m), _TILE_PX), _TILE_PX, height, width)
    _depth_test_kernel(
        labels,
        ((int(i0), int(j0), int(k0)), (int(i1), int(j1), int(k1))),
        _GridPlacement(
            float(origin_m[0]), float(origin_m[1]), float(origin_m[2]), float(voxel_size_m)
        ),
        np.ascontiguousarray(camera_T_world, dtype=np.float64),
        Pinhole(*(float(value) for value in intrinsics)),
        depth,
        DepthBands(float(max_depth_m), float(band_m), float(unknown_depth_m), float(far_m)),
        tiles,
        _BLOCK_VOXELS,
        _BLOCK_LEVELS,
    )
