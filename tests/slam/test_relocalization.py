"""Relocalization: ICP of a keyframe against the points of older keyframes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from curiousbot.geometry import voxel_first_points
from curiousbot.robots.base import Frame
from curiousbot.slam import SlamConfig, se3
from curiousbot.slam.config import RelocalizationConfig
from curiousbot.slam.registration import prepare
from curiousbot.slam.relocalization import (
    _edge_information,
    build_map,
    camera_points,
    constraint_ratio,
    relocalize,
)

CONFIG = RelocalizationConfig()


def yawed(world_T_camera: np.ndarray, degrees: float, dx_m: float = 0.0) -> np.ndarray:
    """Turned about the vertical through the camera center, and shifted along world x."""
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    out = np.array(world_T_camera)
    out[:3, :3] = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ out[:3, :3]
    out[0, 3] += dx_m
    return out


def test_voxel_first_points_keeps_one_point_per_voxel() -> None:
    rng = np.random.default_rng(0)
    points = rng.uniform(0.0, 0.3, size=(5000, 3))
    kept, index = voxel_first_points(points, 0.1)
    assert len(kept) == 27  # 3 x 3 x 3 voxels, all occupied
    np.testing.assert_array_equal(points[index], kept)
    assert len(np.unique(np.floor(kept / 0.1), axis=0)) == 27


def plane(origin, u, v, n_side: int = 60, size_m: float = 3.0) -> np.ndarray:
    s = np.linspace(0.0, size_m, n_side)
    a, b = np.meshgrid(s, s)
    return np.asarray(origin) + a.reshape(-1, 1) * np.asarray(u) + b.reshape(-1, 1) * np.asarray(v)


FLOOR = plane([-1.5, -1.5, 0.0], [1, 0, 0], [0, 1, 0])
WALL_X = plane([2.0, -1.5, 0.0], [0, 1, 0], [0, 0, 1])  # faces -x: pins x only
WALL_Y = plane([-1.5, 2.0, 0.0], [1, 0, 0], [0, 0, 1])  # faces -y: pins y


def normals_of(*parts: tuple[np.ndarray, list[float]]) -> tuple[np.ndarray, np.ndarray]:
    points = np.vstack([p for p, _ in parts])
    normals = np.vstack([np.tile(n, (len(p), 1)) for p, n in parts])
    return points, normals.astype(float)


def test_constraint_ratio_tells_a_corner_from_a_single_wall() -> None:
    center = np.array([0.0, 0.0, 0.5])
    wall = normals_of((FLOOR, [0, 0, 1]), (WALL_X, [-1, 0, 0]))
    corner = normals_of((FLOOR, [0, 0, 1]), (WALL_X, [-1, 0, 0]), (WALL_Y, [0, -1, 0]))
    assert constraint_ratio(*wall, center, planar=True) < 1e-3  # slides along y freely
    assert constraint_ratio(*corner, center, planar=True) > CONFIG.min_constraint_ratio
    # in 6-DoF the floor pins z, roll, pitch; the slide along the wall stays free
    assert constraint_ratio(*wall, center, planar=False) < 1e-3


def test_a_match_that_can_slide_is_refused() -> None:
    """Floor and one wall: ICP 'succeeds' wherever along the wall it starts; refused."""
    world = np.vstack([FLOOR, WALL_X])
    point_map = build_map([(0, np.eye(4), world)], CONFIG)
    assert point_map is not None
    points = world[::3] + np.array([0.0, 0.04, 0.0])  # off by 4 cm along the wall
    result = relocalize(points, point_map, np.eye(4), CONFIG)
    assert not result.reliable
    assert "degenerate" in result.reason


def test_a_slide_is_also_caught_by_the_restarts() -> None:
    """With the Hessian test off, restarts along the free direction stay where they start."""
    world = np.vstack([FLOOR, WALL_X])
    point_map = build_map([(0, np.eye(4), world)], CONFIG)
    assert point_map is not None
    points = world[::3] + np.array([0.0, 0.04, 0.0])
    no_hessian = CONFIG.model_copy(update={"min_constraint_ratio": 0.0})
    result = relocalize(points, point_map, np.eye(4), no_hessian)
    assert not result.reliable
    assert "restarts" in result.reason


def test_restarts_catch_a_slide_in_planar_mode_too() -> None:
    world = np.vstack([FLOOR, WALL_X])
    point_map = build_map([(0, np.eye(4), world)], CONFIG)
    assert point_map is not None
    no_hessian = CONFIG.model_copy(update={"min_constraint_ratio": 0.0})
    points = world[::3] + np.array([0.0, 0.04, 0.0])
    result = relocalize(points, point_map, np.eye(4), no_hessian, world_T_camera_odom=np.eye(4))
    assert not result.reliable
    assert "restarts" in result.reason


def test_edge_information_is_the_hessian_of_a_motion_in_camera_axes() -> None:
    """J^T J against finite differences of n . (W exp(xi) p - q), xi = (rotation, shift)
    applied to the keyframe's points in its own camera axes (Open3D's edge convention)."""
    rng = np.random.default_rng(3)
    world_T_camera = np.eye(4)
    world_T_camera[:3, :3] = Rotation.from_euler("xyz", [-100, 5, 30], degrees=True).as_matrix()
    world_T_camera[:3, 3] = [1.0, 2.0, 0.5]
    camera = rng.uniform([-1, -1, 1], [1, 1, 3], size=(40, 3))
    world = camera @ world_T_camera[:3, :3].T + world_T_camera[:3, 3]
    normals = rng.normal(size=(40, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)

    def residuals(xi: np.ndarray) -> np.ndarray:
        motion = np.eye(4)
        motion[:3, :3] = Rotation.from_rotvec(xi[:3]).as_matrix()
        motion[:3, 3] = xi[3:]
        moved = camera @ motion[:3, :3].T + motion[:3, 3]
        moved = moved @ world_T_camera[:3, :3].T + world_T_camera[:3, 3]
        return np.sum(normals * (moved - world), axis=1)

    step = 1e-6
    jacobian = np.column_stack(
        [(residuals(step * e) - residuals(-step * e)) / (2 * step) for e in np.eye(6)]
    )
    np.testing.assert_allclose(
        _edge_information(world, normals, world_T_camera),
        jacobian.T @ jacobian,
        rtol=1e-5,
        atol=1e-6,
    )


def test_a_voxel_seen_twice_belongs_to_the_newest_keyframe() -> None:
    both = np.vstack([FLOOR, WALL_X])
    point_map = build_map([(0, np.eye(4), both), (1, np.eye(4), both)], CONFIG)
    assert point_map is not None
    assert set(point_map.owner.tolist()) == {1}


def test_the_map_is_cropped_around_the_camera() -> None:
    point_map = build_map([(0, np.eye(4), np.vstack([FLOOR, WALL_X, WALL_Y]))], CONFIG)
    assert point_map is not None
    near = point_map.near(np.array([-1.5, -1.5, 0.0]), 1.0)
    assert 0 < near.size < point_map.size
    assert np.all(np.linalg.norm(near.points - [-1.5, -1.5, 0.0], axis=1) <= 1.0)
    assert len(near.cloud.points) == near.size == len(near.owner)
    assert near.cloud.has_normals()


@pytest.fixture(scope="module")
def prepared(room_sequence: list[Frame]):
    config = SlamConfig()
    frames = [prepare(f, config.registration) for f in room_sequence]
    return frames, [camera_points(f, CONFIG.voxel_m, CONFIG.max_depth_m) for f in frames]


def pose_of(frame: Frame, which: str) -> np.ndarray:
    pose = getattr(frame.truth if which == "world_T_camera_true" else frame, which)
    assert pose is not None
    return pose


@pytest.mark.sim
@pytest.mark.parametrize("planar", [True, False])
@pytest.mark.parametrize("source", [25, 45, 65])
def test_relocalizes_from_a_different_viewpoint(
    room_sequence: list[Frame], prepared, source: int, planar: bool
) -> None:
    """The map holds no frame within 12 of the source: still found, 2 degrees and 3 cm off."""
    _, points = prepared
    clouds = [
        (i, pose_of(f, "world_T_camera_true"), points[i])
        for i, f in enumerate(room_sequence)
        if abs(i - source) > 12
    ]
    point_map = build_map(clouds, CONFIG)
    assert point_map is not None
    frame = room_sequence[source]
    true = pose_of(frame, "world_T_camera_true")
    odom = pose_of(frame, "world_T_camera_odom") if planar else None
    result = relocalize(points[source], point_map, yawed(true, 2.0, 0.03), CONFIG, odom)
    assert result.reliable, result.reason
    error = se3.relative(true, result.world_T_camera)
    assert se3.translation_m(error) < 0.005
    assert se3.rotation_rad(error) < math.radians(0.2)
    assert abs(result.anchor - source) > 12  # an existing map keyframe supports it
    if planar:  # height, roll and pitch are the odometry's
        np.testing.assert_allclose(result.world_T_camera[2, :], odom[2, :], atol=1e-9)
    eigenvalues = np.linalg.eigvalsh(result.information)
    assert eigenvalues[0] > 0  # the match pins every direction of the edge


@pytest.mark.sim
def test_corrections_beyond_the_bounds_are_refused(room_sequence: list[Frame], prepared) -> None:
    _, points = prepared
    clouds = [
        (i, pose_of(f, "world_T_camera_true"), points[i]) for i, f in enumerate(room_sequence)
    ]
    point_map = build_map(clouds, CONFIG)
    assert point_map is not None
    true = pose_of(room_sequence[40], "world_T_camera_true")
    tight = CONFIG.model_copy(update={"max_correction_rad": math.radians(1.0)})
    result = relocalize(points[40], point_map, yawed(true, 2.0), tight)
    assert not result.reliable
    assert "corrects" in result.reason


@pytest.mark.sim
def test_seen_fraction_tells_whether_the_map_is_in_view(
    room_sequence: list[Frame], prepared
) -> None:
    frames, points = prepared
    first = pose_of(room_sequence[0], "world_T_camera_true")
    point_map = build_map([(0, first, points[0])], CONFIG)
    assert point_map is not None
    n = len(points[0])
    assert point_map.seen_fraction(frames[0], first, n, 0.1, CONFIG.max_depth_m) > 0.9
    assert point_map.seen_fraction(frames[0], yawed(first, 180.0), n, 0.1, 3.0) == 0.0
    # points beyond the depth limit are not counted (the frame's own points are not either)
    assert point_map.seen_fraction(frames[0], first, n, 0.1, 0.3) == 0.0


def test_too_few_points_are_refused() -> None:
    point_map = build_map([(0, np.eye(4), np.vstack([FLOOR, WALL_X, WALL_Y]))], CONFIG)
    assert point_map is not None
    result = relocalize(FLOOR[:100], point_map, np.eye(4), CONFIG)
    assert not result.reliable
    assert "points" in result.reason
