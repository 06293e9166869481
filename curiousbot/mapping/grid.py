"""Geometry of a fixed, axis-aligned voxel grid: world metres <-> integer voxel indices."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from curiousbot.mapping.errors import VoxelMapError

MAX_VOXELS = 2_000_000_000
"""The largest grid (one byte a voxel: 2 GB of labels)."""


@dataclass(frozen=True)
class VoxelGrid:
    """A grid of `shape` cubes of side `voxel_size_m` whose minimum corner is `origin_m`.

    Voxel (i, j, k) covers [origin + (i, j, k) * size, origin + (i + 1, j + 1, k + 1) * size)
    and its center is origin + (index + 0.5) * size (world frame, metres).
    """

    origin_m: tuple[float, float, float]
    voxel_size_m: float
    shape: tuple[int, int, int]

    @classmethod
    def from_bounds(cls, min_m: ArrayLike, max_m: ArrayLike, voxel_size_m: float) -> VoxelGrid:
        """The smallest grid of `voxel_size_m` cubes covering the box [min_m, max_m]."""
        lo = np.asarray(min_m, dtype=np.float64).reshape(-1)
        hi = np.asarray(max_m, dtype=np.float64).reshape(-1)
        if lo.shape != (3,) or hi.shape != (3,):
            raise VoxelMapError(f"workspace bounds need 3 values each, got {lo} and {hi}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
            raise VoxelMapError(f"workspace box must have max > min on every axis, got {lo}..{hi}")
        if not (math.isfinite(voxel_size_m) and voxel_size_m > 0):
            raise VoxelMapError(f"voxel_size_m must be > 0, got {voxel_size_m}")
        with np.errstate(over="ignore"):
            counts = np.ceil((hi - lo) / voxel_size_m - 1e-9)  # float: may be inf
        if not np.all(np.isfinite(counts)) or float(np.prod(counts)) > MAX_VOXELS:
            shown = " x ".join(f"{c:.3g}" for c in counts)
            raise VoxelMapError(
                f"grid of {shown} voxels is too large (at most {MAX_VOXELS:.0e});"
                " use a larger voxel_size_m or a smaller workspace"
            )
        shape = (int(counts[0]), int(counts[1]), int(counts[2]))
        return cls((float(lo[0]), float(lo[1]), float(lo[2])), float(voxel_size_m), shape)

    @property
    def origin(self) -> NDArray[np.float64]:
        return np.asarray(self.origin_m, dtype=np.float64)

    @property
    def max_m(self) -> NDArray[np.float64]:
        """The grid's maximum corner (world metres)."""
        return self.origin + np.asarray(self.shape, dtype=np.float64) * self.voxel_size_m

    @property
    def num_voxels(self) -> int:
        return int(math.prod(self.shape))

    @property
    def voxel_volume_m3(self) -> float:
        return self.voxel_size_m**3

    def index_of(self, points_world: ArrayLike) -> NDArray[np.int64]:
        """Voxel index (N x 3) of each point; may lie outside the grid (see `contains`)."""
        points = np.asarray(points_world, dtype=np.float64).reshape(-1, 3)
        return np.floor((points - self.origin) / self.voxel_size_m).astype(np.int64)

    def contains(self, index: NDArray[np.int64]) -> NDArray[np.bool_]:
        """Which rows of an N x 3 index array lie inside the grid."""
        shape = np.asarray(self.shape, dtype=np.int64)
        return np.all((index >= 0) & (index < shape), axis=1)

    def centers(self, index: NDArray[np.int64]) -> NDArray[np.float64]:
        """World coordinates (N x 3) of voxel centers."""
        return self.origin + (np.asarray(index, dtype=np.float64) + 0.5) * self.voxel_size_m

    def index_box(
        self, min_m: ArrayLike, max_m: ArrayLike
    ) -> tuple[tuple[int, int, int], tuple[int, int, int]] | None:
        """Half-open index range [lo, hi) of voxels whose centers lie in the box, clipped.

        None when the box misses the grid.
        """
        lo_m = np.asarray(min_m, dtype=np.float64)
        hi_m = np.asarray(max_m, dtype=np.float64)
        lo = np.ceil((lo_m - self.origin) / self.voxel_size_m - 0.5).astype(np.int64)
        hi = np.floor((hi_m - self.origin) / self.voxel_size_m - 0.5).astype(np.int64) + 1
        lo = np.maximum(lo, 0)
        hi = np.minimum(hi, np.asarray(self.shape, dtype=np.int64))
        if np.any(hi <= lo):
            return None
        return (int(lo[0]), int(lo[1]), int(lo[2])), (int(hi[0]), int(hi[1]), int(hi[2]))
