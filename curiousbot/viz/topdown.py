"""A top-down picture of the voxel map: free, unknown and unexplored floor, and the path.

Each floor cell takes the most telling label of its column between `low_m` and `high_m`
above the floor: unknown (something seen, space behind it) over free over unexplored.
"""

from __future__ import annotations

import itertools

import numpy as np
from numpy.typing import NDArray

from curiousbot.mapping.labels import VoxelLabel

COLORS: dict[str, tuple[int, int, int]] = {
    "unexplored": (60, 60, 70),
    "free": (235, 235, 225),
    "unknown": (214, 120, 60),
    "outside": (25, 25, 30),
    "path": (40, 110, 220),
}


def topdown_rgb(
    labels: NDArray[np.uint8],
    origin_m: NDArray[np.float64],
    voxel_size_m: float,
    path_xy: NDArray[np.float64] | None = None,
    low_m: float = 0.05,
    high_m: float = 1.0,
    scale: int = 2,
) -> NDArray[np.uint8]:
    """An RGB image (north up) of the map's floor, `scale` pixels per voxel."""
    z0 = max(0, int((low_m - origin_m[2]) / voxel_size_m))
    z1 = max(z0 + 1, int((high_m - origin_m[2]) / voxel_size_m))
    band = labels[:, :, z0:z1]
    unknown = (band == VoxelLabel.UNKNOWN).any(axis=2)
    free = (band == VoxelLabel.FREE).any(axis=2)
    outside = (band == VoxelLabel.OUTSIDE).all(axis=2)
    image = np.empty((*labels.shape[:2], 3), dtype=np.uint8)
    image[:] = COLORS["unexplored"]
    image[free] = COLORS["free"]
    image[unknown] = COLORS["unknown"]
    image[outside] = COLORS["outside"]
    if path_xy is not None and len(path_xy):
        cells = np.floor((path_xy - origin_m[:2]) / voxel_size_m).astype(np.int64)
        for a, b in itertools.pairwise(cells):
            steps = int(max(abs(b - a).max(), 1))
            for t in np.linspace(0.0, 1.0, steps + 1):
                i, j = np.round(a + t * (b - a)).astype(np.int64)
                if 0 <= i < image.shape[0] and 0 <= j < image.shape[1]:
                    image[max(i - 1, 0) : i + 2, max(j - 1, 0) : j + 2] = COLORS["path"]
    # x east -> columns, y north -> rows from the top
    picture = np.flipud(np.transpose(image, (1, 0, 2)))
    return np.repeat(np.repeat(picture, scale, axis=0), scale, axis=1)
