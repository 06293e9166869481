"""The shared geometry: pinhole projection, voxel keys and down-sampling, pose checks."""

from __future__ import annotations

import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from curiousbot.errors import CuriousbotError
from curiousbot.geometry import (
    Pinhole,
    finite_pose,
    project,
    unproject,
    voxel_downsample,
    voxel_first_points,
    voxel_keys,
)
from curiousbot.mapping import VoxelMapError
from curiousbot.robots.base import CameraIntrinsics

K = CameraIntrinsics.from_fov(64, 48, np.deg2rad(70))


def test_project_is_the_camera_matrix_and_unproject_undoes_it() -> None:
    rng = np.random.default_rng(0)
    points = rng.uniform([-1.0, -1.0, 0.2], [1.0, 1.0, 4.0], size=(200, 3))
    u, v = project(K.pinhole, points[:, 0], points[:, 1], points[:, 2])
    homogeneous = points @ K.matrix.T
    np.testing.assert_allclose(u, homogeneous[:, 0] / homogeneous[:, 2], rtol=1e-12)
    np.testing.assert_allclose(v, homogeneous[:, 1] / homogeneous[:, 2], rtol=1e-12)
    x, y = unproject(K.pinhole, u, v, points[:, 2])
    np.testing.assert_allclose(np.stack([x, y], axis=1), points[:, :2], atol=1e-12)
    assert Pinhole.from_matrix(K.matrix) == K.pinhole


def test_project_takes_floats_and_compiles_with_numba_unchanged() -> None:
    compiled = numba.njit(project)
    for x, y, z in [(0.1, -0.2, 1.5), (-0.7, 0.3, 0.4)]:
        assert compiled(K.pinhole, x, y, z) == project(K.pinhole, x, y, z)


@settings(max_examples=50, deadline=None)
@given(
    indices=st.lists(
        st.tuples(*[st.integers(-(2**20), 2**20 - 1)] * 3), min_size=2, max_size=30, unique=True
    )
)
def test_voxel_keys_sort_like_the_voxel_indices(indices: list[tuple[int, int, int]]) -> None:
    index = np.array(indices, dtype=np.float64)
    keys = voxel_keys((index + 0.5) * 0.02, 0.02)
    assert len(np.unique(keys)) == len(indices)  # one key per voxel
    np.testing.assert_array_equal(np.argsort(keys), np.lexsort(index.T[::-1]))


def test_voxel_downsample_means_and_first_points_agree_on_the_voxels() -> None:
    rng = np.random.default_rng(1)
    points = rng.uniform(-0.3, 0.3, size=(3000, 3))
    means = voxel_downsample(points, 0.1)
    firsts, index = voxel_first_points(points, 0.1)
    assert means.dtype == np.float32 and len(means) == len(firsts) == 6**3
    # the same voxels, in the same (key) order
    np.testing.assert_array_equal(np.floor(means / 0.1), np.floor(firsts / 0.1))
    voxel = np.floor(points / 0.1)
    for row in (0, 77, 215):
        members = np.all(voxel == voxel[index[row]], axis=1)
        assert index[row] == np.flatnonzero(members)[0]  # the first point met
        np.testing.assert_allclose(means[row], points[members].mean(axis=0), atol=1e-6)
    empty_means = voxel_downsample(np.zeros((0, 3)), 0.1)
    empty_firsts, empty_index = voxel_first_points(np.zeros((0, 3)), 0.1)
    assert empty_means.shape == empty_firsts.shape == (0, 3) and empty_index.size == 0


def test_finite_pose_names_the_value_and_raises_the_callers_error() -> None:
    pose = finite_pose(np.eye(4, dtype=np.float32), "world_T_camera")
    assert pose.dtype == np.float64
    with pytest.raises(VoxelMapError, match=r"world_T_camera must be a finite 4x4.*shape \(3, 3\)"):
        finite_pose(np.eye(3), "world_T_camera", VoxelMapError)
    bad = np.eye(4)
    bad[0, 3] = np.nan
    with pytest.raises(CuriousbotError, match=r"odom_T_base .*non-finite"):
        finite_pose(bad, "odom_T_base")
