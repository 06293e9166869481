"""The voxel map: labels by depth testing, fast == reference, bad input, obstruction."""

from __future__ import annotations

import numpy as np
import pytest
from camera_poses import look_at
from hypothesis import given, settings
from hypothesis import strategies as st

from curiousbot.graph import ObjectGraph, ObjectNode
from curiousbot.mapping import VoxelLabel, VoxelMap, VoxelMapConfig, VoxelMapError
from curiousbot.mapping.depth_labeling import depth_test_numba, depth_test_numpy
from curiousbot.robots.base import CameraIntrinsics

K_SMALL = CameraIntrinsics.from_fov(80, 60, np.deg2rad(70))


def small_map(backend: str = "numba", **kwargs) -> VoxelMap:
    config = VoxelMapConfig(
        voxel_size_m=0.05,
        workspace_min_m=(0.0, 0.0, 0.0),
        workspace_max_m=(3.0, 4.0, 2.0),
        backend=backend,
        **kwargs,
    )
    return VoxelMap(config)


def wall_depth(eye_y: float, wall_y: float, intrinsics: CameraIntrinsics) -> np.ndarray:
    """Depth (camera z) of a wall y = wall_y seen by a camera looking along +y."""
    return np.full((intrinsics.height, intrinsics.width), wall_y - eye_y, dtype=np.float32)


def test_wall_seen_head_on_gives_free_then_surface_then_unexplored_behind_camera():
    vmap = small_map()
    pose = look_at([1.5, 0.5, 1.0], [1.5, 3.0, 1.0])
    vmap.integrate(wall_depth(0.5, 2.5, K_SMALL), K_SMALL, pose)
    labels = vmap.labels_at([[1.5, 1.5, 1.0], [1.5, 2.5, 1.0], [1.5, 3.0, 1.0], [1.5, 0.2, 1.0]])
    # Beyond the farthest measured surface the frustum is cut: still unexplored.
    assert labels.tolist() == [
        VoxelLabel.FREE,
        VoxelLabel.UNKNOWN,
        VoxelLabel.UNEXPLORED,
        VoxelLabel.UNEXPLORED,
    ]
    # Far off to the side of the frustum stays unexplored.
    assert vmap.labels_at([[0.05, 1.0, 1.0]])[0] == VoxelLabel.UNEXPLORED


def test_free_space_is_kept_behind_a_new_occluder_but_a_new_surface_replaces_free():
    vmap = small_map()
    pose = look_at([1.5, 0.5, 1.0], [1.5, 3.0, 1.0])
    vmap.integrate(wall_depth(0.5, 3.0, K_SMALL), K_SMALL, pose)
    assert vmap.labels_at([[1.5, 2.0, 1.0]])[0] == VoxelLabel.FREE
    # Something now stands at y = 1.5: its surface is no longer free, the space behind it
    # that was seen free stays free (we know it), the wall stays unknown.
    vmap.integrate(wall_depth(0.5, 1.5, K_SMALL), K_SMALL, pose)
    labels = vmap.labels_at([[1.5, 1.5, 1.0], [1.5, 2.2, 1.0], [1.5, 3.0, 1.0]])
    assert labels.tolist() == [VoxelLabel.UNKNOWN, VoxelLabel.FREE, VoxelLabel.UNKNOWN]


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, 0.0, -1.0, 1e6])
def test_invalid_depth_leaves_the_map_unchanged(bad: float):
    vmap = small_map()
    pose = look_at([1.5, 0.5, 1.0], [1.5, 3.0, 1.0])
    vmap.integrate(wall_depth(0.5, 2.5, K_SMALL), K_SMALL, pose)
    before = vmap.labels.copy()
    other_pose = look_at([1.0, 3.5, 1.2], [2.0, 0.5, 0.5])
    vmap.integrate(np.full((60, 80), bad, dtype=np.float32), K_SMALL, other_pose)
    np.testing.assert_array_equal(vmap.labels, before)


def test_partly_invalid_depth_only_updates_valid_pixels():
    vmap = small_map()
    pose = look_at([1.5, 0.5, 1.0], [1.5, 3.0, 1.0])
    depth = wall_depth(0.5, 2.5, K_SMALL)
    depth[:, :40] = np.nan  # left half of the image (world x < 1.5) invalid
    vmap.integrate(depth, K_SMALL, pose)
    left, right = vmap.labels_at([[1.2, 2.0, 1.0], [1.8, 2.0, 1.0]])
    assert left == VoxelLabel.UNEXPLORED
    assert right == VoxelLabel.FREE


def test_outside_voxels_never_change():
    vmap = small_map(room_min_m=(0.0, 0.0, 0.0), room_max_m=(3.0, 2.0, 2.0))
    outside_before = vmap.labels == VoxelLabel.OUTSIDE
    assert outside_before.any()
    pose = look_at([1.5, 0.5, 1.0], [1.5, 3.0, 1.0])
    vmap.integrate(wall_depth(0.5, 3.5, K_SMALL), K_SMALL, pose)
    np.testing.assert_array_equal(vmap.labels == VoxelLabel.OUTSIDE, outside_before)
    assert vmap.labels_at([[1.5, 1.5, 1.0]])[0] == VoxelLabel.FREE


def test_numba_labels_equal_numpy_reference_on_random_views():
    rng = np.random.default_rng(7)
    intrinsics = CameraIntrinsics.from_fov(64, 48, np.deg2rad(75))
    fast = small_map("numba", room_min_m=(0.2, 0.2, 0.0), room_max_m=(2.8, 3.8, 1.9))
    ref = small_map("numpy", room_min_m=(0.2, 0.2, 0.0), room_max_m=(2.8, 3.8, 1.9))
    for _ in range(8):
        eye = rng.uniform([0.3, 0.3, 0.3], [2.7, 3.7, 1.6])
        target = rng.uniform([0.0, 0.0, 0.0], [3.0, 4.0, 2.0])
        pose = look_at(eye, target)
        depth = rng.uniform(0.1, 4.0, size=(48, 64)).astype(np.float32)
        depth[rng.random(depth.shape) < 0.1] = np.nan
        depth[rng.random(depth.shape) < 0.05] = 0.0
        depth[rng.random(depth.shape) < 0.05] = np.inf
        fast.integrate(depth, intrinsics, pose)
        ref.integrate(depth, intrinsics, pose)
        np.testing.assert_array_equal(fast.labels, ref.labels)
    assert fast.count(VoxelLabel.FREE) > 0 and fast.count(VoxelLabel.UNKNOWN) > 0


def test_kernels_agree_on_a_fine_grid_with_random_labels():
    rng = np.random.default_rng(3)
    intrinsics = CameraIntrinsics.from_fov(40, 30, np.deg2rad(60))
    labels = rng.integers(0, 4, size=(40, 50, 30)).astype(np.uint8)
    origin = np.array([0.0, 0.0, 0.0])
    pose = look_at([0.4, -0.3, 0.5], [0.4, 1.0, 0.2])
    depth = rng.uniform(0.2, 1.5, size=(30, 40)).astype(np.float32)
    box = ((0, 0, 0), (40, 50, 30))
    a, b = labels.copy(), labels.copy()
    args = (
        origin,
        0.02,
        box,
        np.linalg.inv(pose),
        (intrinsics.fx, intrinsics.fy, intrinsics.cx, intrinsics.cy),
        depth,
        6.0,
        0.02,
    )
    depth_test_numpy(a, *args)
    depth_test_numba(b, *args)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, labels)


def test_frustum_box_limits_the_work_to_the_view():
    vmap = small_map()
    pose = look_at([1.5, 0.5, 1.0], [1.5, 3.0, 1.0])
    result = vmap.integrate(wall_depth(0.5, 1.0, K_SMALL), K_SMALL, pose)
    assert result.box is not None
    (i0, _, _), (i1, j1, _) = result.box
    assert j1 * 0.05 <= 1.2  # nothing beyond the wall at y = 1.0 was visited
    assert (i1 - i0) < vmap.grid.shape[0]


def test_bad_configuration_and_input_raise_clear_errors():
    with pytest.raises(VoxelMapError, match="max > min"):
        VoxelMap(VoxelMapConfig(workspace_min_m=(0, 0, 0), workspace_max_m=(1, -1, 1)))
    # A box whose voxel count overflows int64 is refused like any grid too large.
    with pytest.raises(VoxelMapError, match="too large"):
        VoxelMap(VoxelMapConfig(workspace_max_m=(1e300, 1, 1)))
    vmap = small_map()
    with pytest.raises(VoxelMapError, match="depth image"):
        vmap.integrate(np.ones((10, 10), np.float32), K_SMALL, np.eye(4))
    with pytest.raises(VoxelMapError, match="4x4"):
        vmap.integrate(np.ones((60, 80), np.float32), K_SMALL, np.eye(3))


def cabinet_front_depth(
    eye_y: float,
    face_y: float,
    wall_y: float,
    intrinsics: CameraIntrinsics,
    pose: np.ndarray,
    face_x: tuple[float, float],
    face_z: tuple[float, float],
) -> np.ndarray:
    """Depth of a wall with a rectangle (a cabinet's front) standing in front of it."""
    depth = wall_depth(eye_y, wall_y, intrinsics)
    camera_T_world = np.linalg.inv(pose)
    corners = np.array([[face_x[0], face_y, face_z[1]], [face_x[1], face_y, face_z[0]]])
    cam = corners @ camera_T_world[:3, :3].T + camera_T_world[:3, 3]
    u = intrinsics.fx * cam[:, 0] / cam[:, 2] + intrinsics.cx
    v = intrinsics.fy * cam[:, 1] / cam[:, 2] + intrinsics.cy
    u0, u1 = int(np.ceil(u.min())), int(np.floor(u.max()))
    v0, v1 = int(np.ceil(v.min())), int(np.floor(v.max()))
    depth[v0 : v1 + 1, u0 : u1 + 1] = face_y - eye_y
    return depth


def test_closed_cabinet_is_an_obstruction_until_its_inside_is_seen():
    intrinsics = CameraIntrinsics.from_fov(160, 120, np.deg2rad(70))
    vmap = small_map()
    pose = look_at([1.5, 0.3, 1.0], [1.5, 3.0, 1.0])
    face_x, face_z = (1.2, 1.8), (0.4, 1.0)
    depth = cabinet_front_depth(0.3, 1.5, 2.2, intrinsics, pose, face_x, face_z)
    vmap.integrate(depth, intrinsics, pose)
    graph = ObjectGraph()
    grid_x, grid_z = np.meshgrid(np.linspace(*face_x, 10), np.linspace(*face_z, 10))
    front = np.column_stack([grid_x.ravel(), np.full(100, 1.5), grid_z.ravel()])
    graph.add_node(ObjectNode(id=1, label="cabinet", points=front))
    results = vmap.update_obstructions(graph, pose[:3, 3])
    node = graph.node(1)
    assert results[1].obstruction and node.obstruction
    assert node.unknown_volume_m3 > 0.05  # about 0.6 x 0.6 x 0.45 m behind the door
    assert node.attributes["obstruction_region"] == "behind"
    closed_volume = node.unknown_volume_m3
    # Door open: the camera now sees the cabinet's back wall 0.45 m behind the front.
    open_depth = cabinet_front_depth(0.3, 1.95, 2.2, intrinsics, pose, face_x, face_z)
    vmap.integrate(open_depth, intrinsics, pose)
    vmap.update_obstructions(graph, pose[:3, 3])
    assert not node.obstruction
    assert node.unknown_volume_m3 < 0.3 * closed_volume  # only the back wall's own layer


def test_small_objects_are_not_obstructions():
    intrinsics = CameraIntrinsics.from_fov(160, 120, np.deg2rad(70))
    vmap = small_map()
    pose = look_at([1.5, 0.3, 1.0], [1.5, 3.0, 1.0])
    depth = cabinet_front_depth(0.3, 1.5, 2.2, intrinsics, pose, (1.45, 1.55), (0.9, 1.0))
    vmap.integrate(depth, intrinsics, pose)
    graph = ObjectGraph()
    graph.add_node(ObjectNode(id=1, label="cup", points=[[1.45, 1.5, 0.9], [1.55, 1.55, 1.0]]))
    vmap.update_obstructions(graph, pose[:3, 3])
    assert not graph.node(1).obstruction


def test_fast_path_equals_reference_on_structured_views_with_dropouts():
    """Smooth surfaces let the fast path decide whole blocks; labels must still match."""
    rng = np.random.default_rng(11)
    intrinsics = CameraIntrinsics.from_fov(160, 120, np.deg2rad(80))
    maps = [
        VoxelMap(VoxelMapConfig(voxel_size_m=0.02, backend=b, room_max_m=(3.0, 3.9, 2.0)))
        for b in ("numba", "numpy")
    ]
    for eye, target, face_y in (
        ([1.5, 0.3, 1.0], [1.5, 3.0, 1.0], 1.5),
        ([1.0, 0.4, 1.3], [1.8, 3.0, 0.6], 1.9),
        ([2.2, 0.3, 0.6], [1.2, 3.5, 1.0], 2.4),
    ):
        pose = look_at(eye, target)
        depth = cabinet_front_depth(eye[1], face_y, 3.6, intrinsics, pose, (1.2, 1.8), (0.4, 1.0))
        depth[rng.random(depth.shape) < 0.02] = 0.0  # sensor dropouts
        depth[:20] = np.nan  # a band without depth (no ceiling): whole tiles invalid
        for vmap in maps:
            vmap.integrate(depth, intrinsics, pose)
        np.testing.assert_array_equal(maps[0].labels, maps[1].labels)
    assert maps[0].count(VoxelLabel.FREE) > 100_000


def test_isolated_dropouts_take_the_nearest_neighbor_depth():
    from curiousbot.mapping.depth_labeling import fill_dropouts

    depth = np.full((5, 6), 2.0, dtype=np.float32)
    depth[2, 2] = 0.0  # isolated: filled with the nearest of its four neighbors
    depth[1, 2] = 1.5
    depth[4, 5] = np.nan  # on the border: left invalid
    depth[2, 4] = depth[3, 4] = 0.0  # a pair: neither has four valid neighbors
    filled = fill_dropouts(depth, 6.0)
    assert filled[2, 2] == 1.5
    assert np.isnan(filled[4, 5]) and filled[2, 4] == 0.0 and filled[3, 4] == 0.0
    assert depth[2, 2] == 0.0  # the input is not modified


@settings(max_examples=25, deadline=None)
@given(
    eye=st.tuples(st.floats(0.2, 2.8), st.floats(0.2, 3.8), st.floats(0.2, 1.8)),
    target=st.tuples(st.floats(0.0, 3.0), st.floats(0.0, 4.0), st.floats(0.0, 2.0)),
    wall_m=st.floats(0.3, 5.0),
    seed=st.integers(0, 2**16),
)
def test_property_fast_labels_equal_reference(eye, target, wall_m, seed):
    """For any view: a smooth surface with a box and dropouts, both kernels agree."""
    if np.linalg.norm(np.subtract(target, eye)) < 0.2 or abs(target[2] - eye[2]) > 0.95 * (
        np.linalg.norm(np.subtract(target, eye))
    ):
        return  # degenerate look-at (too short or straight up/down)
    rng = np.random.default_rng(seed)
    intrinsics = CameraIntrinsics.from_fov(48, 36, np.deg2rad(75))
    depth = np.full((36, 48), wall_m, dtype=np.float32)
    depth[10:25, 12:30] = wall_m * rng.uniform(0.3, 0.9)
    depth[rng.random(depth.shape) < 0.03] = 0.0
    pose = look_at(eye, target)
    maps = [
        small_map(b, room_min_m=(0.1, 0.1, 0.0), room_max_m=(2.9, 3.9, 1.9))
        for b in ("numba", "numpy")
    ]
    outside = maps[0].labels == VoxelLabel.OUTSIDE
    start = rng.integers(0, 3, size=outside.shape).astype(np.uint8)  # some history
    start[outside] = VoxelLabel.OUTSIDE
    for vmap in maps:
        vmap.labels[:] = start
        vmap.integrate(depth, intrinsics, pose)
    np.testing.assert_array_equal(maps[0].labels, maps[1].labels)
    assert not np.array_equal(maps[0].labels, start)  # the view did change the map


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_nothing_beyond_the_far_cut_changes_though_the_index_box_holds_it(backend: str):
    """An oblique view: the index box (axis-aligned) reaches past the farthest depth."""
    vmap = small_map(backend)
    pose = look_at([0.3, 0.3, 1.0], [2.0, 2.0, 0.8])
    depth = np.full((K_SMALL.height, K_SMALL.width), 1.5, dtype=np.float32)
    result = vmap.integrate(depth, K_SMALL, pose)
    far_m = 1.5 + vmap.grid.voxel_size_m
    assert result.box is not None
    (i0, j0, k0), (i1, j1, k1) = result.box
    index = np.stack(
        np.meshgrid(np.arange(i0, i1), np.arange(j0, j1), np.arange(k0, k1), indexing="ij"), axis=-1
    ).reshape(-1, 3)
    centers = vmap.grid.centers(index)
    camera_T_world = np.linalg.inv(pose)
    cam = centers @ camera_T_world[:3, :3].T + camera_T_world[:3, 3]
    z = cam[:, 2]
    u = K_SMALL.fx * cam[:, 0] / np.maximum(z, 1e-6) + K_SMALL.cx
    v = K_SMALL.fy * cam[:, 1] / np.maximum(z, 1e-6) + K_SMALL.cy
    on_image = (z > 0) & (u >= 0) & (u < K_SMALL.width - 1) & (v >= 0) & (v < K_SMALL.height - 1)
    labels = vmap.labels[index[:, 0], index[:, 1], index[:, 2]]
    beyond = on_image & (z > far_m + 1e-6)
    near_behind = on_image & (z > 1.5 + 2 * vmap.grid.voxel_size_m) & (z < far_m)
    assert beyond.sum() > 100  # the box does hold voxels past the cut
    assert np.all(labels[beyond] == VoxelLabel.UNEXPLORED)
    assert np.all(labels[on_image & (z < 1.5 - 0.1)] == VoxelLabel.FREE)
    assert not near_behind.any() or np.all(labels[near_behind] == VoxelLabel.UNKNOWN)
