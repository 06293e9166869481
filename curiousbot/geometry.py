"""Small geometry shared by perception, mapping and SLAM: pinhole projection, voxel keys and
down-sampling, and the check that a pose is a finite 4x4 matrix.

Camera axes are OpenCV's (x right, y down, z forward); pixels are (u, v) = (column, row)
with the center of pixel (0, 0) at (0, 0); lengths are metres. The projection functions
are plain arithmetic, so they take floats or numpy arrays alike, and numba compiles them
unchanged (`curiousbot.mapping.depth_labeling` does): one formula for every caller.
"""

from __future__ import annotations

from typing import Any, NamedTuple, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from curiousbot.errors import CuriousbotError

Scalars = TypeVar("Scalars", float, NDArray[Any])  # floats, or arrays of one shape

_KEY_OFFSET = 1 << 20  # voxel indices in [-2^20, 2^20) pack into 21 bits each


class Pinhole(NamedTuple):
    """Focal lengths and principal point in pixels: what projection needs of a camera.

    A named tuple, so numba takes it as one argument (`CameraIntrinsics.pinhole` makes one).
    """

    fx: float
    fy: float
    cx: float
    cy: float

    @classmethod
    def from_matrix(cls, k_matrix: NDArray[np.float64]) -> Pinhole:
        """The pinhole of a 3x3 camera matrix K."""
        k = np.asarray(k_matrix, dtype=np.float64)
        return cls(float(k[0, 0]), float(k[1, 1]), float(k[0, 2]), float(k[1, 2]))


def project(pinhole: Pinhole, x: Scalars, y: Scalars, z: Scalars) -> tuple[Scalars, Scalars]:
    """Continuous pixel coordinates (u, v) of camera-frame points; the caller keeps z > 0.

    The nearest pixel of (u, v) is floor(u + 0.5), floor(v + 0.5).
    """
    return pinhole.fx * x / z + pinhole.cx, pinhole.fy * y / z + pinhole.cy


def unproject(pinhole: Pinhole, u: Scalars, v: Scalars, z: Scalars) -> tuple[Scalars, Scalars]:
    """Camera-frame x, y (metres) of pixels (u, v) seen at camera depth z: `project` undone."""
    return (u - pinhole.cx) / pinhole.fx * z, (v - pinhole.cy) / pinhole.fy * z


def voxel_keys(points: ArrayLike, voxel_size_m: float) -> NDArray[np.int64]:
    """One int64 key per point (N x 3): its voxel index packed into 3 x 21 bits.

    Keys sort like the voxel indices (x first, then y, then z) for indices within
    +-2^20 voxels of the origin (20 km at 2 cm).
    """
    index = np.floor(np.asarray(points, dtype=np.float64) / voxel_size_m).astype(np.int64)
    index += _KEY_OFFSET
    return (index[:, 0] << 42) | (index[:, 1] << 21) | index[:, 2]


def voxel_downsample(points: ArrayLike, voxel_size_m: float) -> NDArray[np.float32]:
    """The mean of the points in each occupied voxel (float32, N x 3), in key order."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(points) == 0:
        return np.zeros((0, 3), dtype=np.float32)
    _, inverse, counts = np.unique(
        voxel_keys(points, voxel_size_m), return_inverse=True, return_counts=True
    )
    sums = np.stack(
        [np.bincount(inverse, points[:, axis], len(counts)) for axis in range(3)], axis=1
    )
    return (sums / counts[:, None]).astype(np.float32)


def voxel_first_points(
    points: ArrayLike, voxel_size_m: float
) -> tuple[NDArray[np.float64], NDArray[np.intp]]:
    """The first point met in each occupied voxel (N x 3, key order) and its index.

    Down-sampling that keeps measured points (and lets the caller keep what goes with
    them, such as the keyframe each came from) instead of averaging them.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(points) == 0:
        return points, np.zeros(0, dtype=np.intp)
    _, first = np.unique(voxel_keys(points, voxel_size_m), return_index=True)
    return points[first], first.astype(np.intp)


def finite_pose(
    value: ArrayLike, name: str, error: type[CuriousbotError] = CuriousbotError
) -> NDArray[np.float64]:
    """`value` as a float64 4x4 matrix; `error` naming `name` when it is not finite 4x4."""
    pose = np.asarray(value, dtype=np.float64)
    if pose.shape != (4, 4):
        raise error(f"{name} must be a finite 4x4 matrix, got shape {pose.shape}")
    if not np.all(np.isfinite(pose)):
        raise error(f"{name} must be a finite 4x4 matrix, got non-finite values")
    return pose
