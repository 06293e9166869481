"""Geometry of `open` on synthetic points: front planes, handle bars, hinges, tracks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curiousbot.robots.base import CameraIntrinsics, Frame
from curiousbot.skills.handle_depth import find_handle, points_near, refine_handle
from curiousbot.skills.handle_geometry import (
    FrontPlane,
    estimate_handle,
    estimate_hinge,
    fit_front_plane,
    hinge_from_track,
    line_from_track,
    opening_sign,
    rotate_about_axis_z,
    rotation_z,
    turn_about_z,
)

UP = np.array([0.0, 0.0, 1.0])


def _front(yaw: float) -> tuple[np.ndarray, np.ndarray]:
    """The outward normal of a front facing `yaw`, and its tangent (normal turned left)."""
    normal = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    return normal, np.cross(UP, normal)


def _panel(
    rng: np.random.Generator,
    center: np.ndarray,
    yaw: float,
    width: float,
    height: float,
    noise: float = 0.003,
    count: int = 2000,
) -> np.ndarray:
    normal, tangent = _front(yaw)
    a = rng.uniform(-width / 2, width / 2, count)
    z = rng.uniform(-height / 2, height / 2, count)
    points = center + a[:, None] * tangent + z[:, None] * UP
    return points + rng.normal(0.0, noise, (count, 1)) * normal


def _bar(
    rng: np.random.Generator,
    center: np.ndarray,
    axis: np.ndarray,
    normal: np.ndarray,
    length: float,
    noise: float = 0.003,
    count: int = 120,
) -> np.ndarray:
    """Points on the front face of a 16 mm bar whose center is `center`."""
    s = rng.uniform(-length / 2, length / 2, count)
    across = np.cross(normal, axis)
    w = rng.uniform(-0.008, 0.008, count)
    face = center + 0.008 * normal
    points = face + s[:, None] * axis + w[:, None] * across
    return points + rng.normal(0.0, noise, (count, 1)) * normal


@pytest.mark.parametrize("yaw", [0.0, 1.2, math.pi, -2.4])
def test_front_plane_normal_points_at_the_viewer(yaw: float) -> None:
    rng = np.random.default_rng(1)
    center = np.array([2.0, 1.0, 0.4])
    normal, _ = _front(yaw)
    points = _panel(rng, center, yaw, 0.6, 0.8)
    viewer = center[:2] + 2.0 * normal[:2]
    plane = fit_front_plane(points, viewer)
    assert plane is not None
    assert float(plane.normal @ normal) > math.cos(math.radians(1.0))
    assert abs(float(plane.offsets_m(center[None])[0])) < 0.005
    # Seen from behind, the normal flips.
    behind = fit_front_plane(points, center[:2] - 2.0 * normal[:2])
    assert behind is not None and float(behind.normal @ normal) < -0.99


def test_front_plane_ignores_a_side_panel_seen_at_an_angle() -> None:
    rng = np.random.default_rng(2)
    center = np.array([1.0, 1.0, 0.4])
    front = _panel(rng, center, 0.0, 0.6, 0.8)
    side = _panel(rng, center + np.array([-0.2, 0.3, 0.0]), math.pi / 2, 0.4, 0.8, count=400)
    plane = fit_front_plane(np.vstack([front, side]), (3.0, 1.0))
    assert plane is not None
    assert float(plane.normal @ np.array([1.0, 0.0, 0.0])) > math.cos(math.radians(3.0))


def test_front_plane_needs_points_spread_along_a_line() -> None:
    rng = np.random.default_rng(3)
    assert fit_front_plane(rng.normal(size=(10, 3)), (0, 0)) is None  # too few
    blob = rng.normal(0.0, 0.1, size=(500, 3))
    assert fit_front_plane(blob, (3.0, 0.0)) is None  # no direction of least spread


@pytest.mark.parametrize("vertical", [True, False])
def test_handle_bar_center_and_axis_despite_points_spilt_on_the_panel(vertical: bool) -> None:
    rng = np.random.default_rng(4)
    yaw = 0.7
    normal, tangent = _front(yaw)
    panel_center = np.array([1.0, 2.0, 0.4])
    plane = FrontPlane(normal, panel_center)
    axis = UP if vertical else tangent
    bar_center = panel_center + 0.1 * tangent + 0.035 * normal
    bar = _bar(rng, bar_center, axis, normal, 0.14)
    spill = _panel(rng, panel_center + 0.1 * tangent, yaw, 0.05, 0.1, count=60)
    handle = estimate_handle(np.vstack([bar, spill]), plane)
    assert handle is not None
    assert np.linalg.norm(handle.center - bar_center) < 0.01
    assert abs(float(handle.axis @ axis)) > math.cos(math.radians(5.0))
    assert handle.vertical is vertical
    assert handle.elongation > 3.0
    assert 0.035 < handle.standoff_m < 0.055
    assert 0.1 < handle.length_m < 0.16


def test_handle_without_proud_points_is_none_when_asked() -> None:
    rng = np.random.default_rng(5)
    normal, _ = _front(0.0)
    flat = _panel(rng, np.zeros(3), 0.0, 0.1, 0.1, count=50)
    plane = FrontPlane(normal, np.zeros(3))
    assert estimate_handle(flat, plane, proud_only=True) is None
    assert estimate_handle(flat[:2], plane) is None


@pytest.mark.parametrize("handle_side", [1.0, -1.0])
@pytest.mark.parametrize("yaw", [0.0, math.pi / 2, 2.5])
def test_hinge_is_on_the_edge_far_from_the_handle(handle_side: float, yaw: float) -> None:
    rng = np.random.default_rng(6)
    normal, tangent = _front(yaw)
    door_center = np.array([3.0, 1.0, 0.4])
    door = _panel(rng, door_center, yaw, 0.6, 0.8)
    plane = fit_front_plane(door, door_center[:2] + normal[:2])
    assert plane is not None
    handle_center = door_center + handle_side * 0.24 * tangent + 0.035 * normal
    handle = estimate_handle(_bar(rng, handle_center, UP, normal, 0.14), plane)
    assert handle is not None
    hinge = estimate_hinge(door, handle, plane)
    true_hinge = (door_center - handle_side * 0.3 * tangent)[:2]
    assert np.linalg.norm(hinge.hinge_xy - true_hinge) < 0.03
    assert abs(hinge.radius_m - 0.54) < 0.03
    # Turning the handle the way `sign` says moves it out, towards the viewer.
    moved = hinge.handle_at(handle.center[:2], 0.1)
    assert float((moved - handle.center[:2]) @ normal[:2]) > 0.04


def test_hinge_without_panel_points_defaults_to_a_radius() -> None:
    normal, _ = _front(0.0)
    plane = FrontPlane(normal, np.zeros(3))
    rng = np.random.default_rng(7)
    handle = estimate_handle(_bar(rng, 0.035 * normal, UP, normal, 0.14), plane)
    assert handle is not None
    hinge = estimate_hinge(None, handle, plane, default_radius_m=0.45)
    assert abs(hinge.radius_m - 0.45) < 0.02


def test_opening_sign_matches_the_normal() -> None:
    normal = np.array([1.0, 0.0, 0.0])
    assert opening_sign((0.0, 0.0), (0.0, 0.5), normal) == -1.0  # handle left of the hinge
    assert opening_sign((0.0, 0.5), (0.0, 0.0), normal) == 1.0


def _door_track(hinge: np.ndarray, start: np.ndarray, sign: float, angles: list[float]):
    return [rotate_about_axis_z(start, hinge, sign * a) for a in angles]


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_hinge_from_the_gripper_track(sign: float) -> None:
    hinge = np.array([4.0, 2.0])
    start = np.eye(4)
    start[:3, :3] = rotation_z(0.4)
    start[:3, 3] = [3.5, 1.7, 0.55]
    track = _door_track(hinge, start, sign, [0.05, 0.1, 0.2, 0.3])
    assert hinge_from_track(start, track[:1]) is None  # too small a turn to say
    found = hinge_from_track(start, track)
    assert found is not None and np.linalg.norm(found - hinge) < 1e-6
    assert abs(turn_about_z(start[:3, :3], track[-1][:3, :3]) - sign * 0.3) < 1e-9


def test_hinge_from_a_noisy_track() -> None:
    rng = np.random.default_rng(8)
    hinge = np.array([1.0, -1.0])
    start = np.eye(4)
    start[:3, 3] = [1.5, -1.2, 0.4]
    track = _door_track(hinge, start, 1.0, [0.1 * k for k in range(1, 8)])
    for pose in track:
        pose[:2, 3] += rng.normal(0.0, 0.003, 2)
    found = hinge_from_track(start, track)
    assert found is not None and np.linalg.norm(found - hinge) < 0.03


def test_line_from_a_drawer_track() -> None:
    rng = np.random.default_rng(9)
    direction = np.array([math.cos(2.0), math.sin(2.0), 0.0])
    start = np.array([1.0, 1.0, 0.4])
    positions = [start + 0.05 * k * direction + rng.normal(0, 0.002, 3) for k in range(1, 6)]
    assert line_from_track(start, positions[:0]) is None
    assert line_from_track(start, [start + 0.01 * direction]) is None  # too short
    found = line_from_track(start, positions)
    assert found is not None and float(found @ direction) > math.cos(math.radians(2.0))


def _render_front(
    camera_world: np.ndarray, normal: np.ndarray, plane_point: np.ndarray, bar: dict
) -> Frame:
    """A depth frame of a vertical plane with a bar in front, camera looking along -normal."""
    intrinsics = CameraIntrinsics.from_fov(160, 120, math.radians(87.0))
    forward = -normal
    right = np.cross(forward, UP)
    down = np.cross(forward, right)
    world_T_camera = np.eye(4)
    world_T_camera[:3, :3] = np.column_stack([right, down, forward])
    world_T_camera[:3, 3] = camera_world
    v, u = np.mgrid[0 : intrinsics.height, 0 : intrinsics.width]
    rays_cam = np.stack(
        [(u - intrinsics.cx) / intrinsics.fx, (v - intrinsics.cy) / intrinsics.fy, np.ones_like(u)],
        axis=-1,
    )
    rays = rays_cam @ world_T_camera[:3, :3].T

    # plane: (p - plane_point) . normal = offset; p = camera + t * ray
    def hit(offset: float) -> np.ndarray:
        denominator = rays @ normal
        return ((plane_point + offset * normal - camera_world) @ normal) / denominator

    t_panel = hit(0.0)
    t_bar = hit(bar["front"])
    points = camera_world + t_bar[..., None] * rays
    rel = points - bar["center"]
    on_bar = (np.abs(rel @ bar["axis"]) <= bar["length"] / 2) & (
        np.abs(rel @ np.cross(normal, bar["axis"])) <= 0.008
    )
    t = np.where(on_bar, t_bar, t_panel)
    depth = (t * rays_cam[..., 2]).astype(np.float32)
    rgb = np.zeros((intrinsics.height, intrinsics.width, 3), dtype=np.uint8)
    return Frame(rgb, depth, intrinsics, 0.0, world_T_camera)


def test_points_near_and_refine_handle_from_a_depth_frame() -> None:
    yaw = 2.0
    normal, tangent = _front(yaw)
    plane_point = np.array([2.0, 2.0, 0.4])
    bar_center = plane_point + 0.05 * tangent + 0.035 * normal
    bar = {"center": bar_center, "axis": UP, "length": 0.14, "front": 0.043}
    camera = plane_point + 0.7 * normal + 0.1 * UP
    frame = _render_front(camera, normal, plane_point, bar)
    near = points_near(frame, frame.world_T_camera_odom, bar_center, 0.2)
    assert len(near) > 100
    assert np.all(np.linalg.norm(near - bar_center, axis=1) <= 0.2 + 1e-9)
    # A prior 3 cm off along the normal and 2 cm sideways (points from afar) is corrected.
    prior_plane = FrontPlane(normal, plane_point + 0.02 * normal)
    rng = np.random.default_rng(10)
    prior_bar = _bar(rng, bar_center + 0.03 * normal + 0.02 * tangent, UP, normal, 0.14)
    prior = estimate_handle(prior_bar, prior_plane)
    assert prior is not None
    refined = refine_handle([(frame, frame.world_T_camera_odom)], prior_plane, prior)
    assert refined is not None
    plane, handle = refined
    assert abs(float(plane.offsets_m(plane_point[None])[0])) < 0.003
    assert np.linalg.norm(handle.center - bar_center) < 0.006
    assert handle.vertical


def test_points_near_a_point_behind_the_camera_is_empty() -> None:
    normal, _ = _front(0.0)
    plane_point = np.array([0.0, 0.0, 0.4])
    bar = {"center": plane_point + 0.04 * normal, "axis": UP, "length": 0.1, "front": 0.043}
    frame = _render_front(plane_point + 0.8 * normal, normal, plane_point, bar)
    assert len(points_near(frame, frame.world_T_camera_odom, plane_point + 2 * normal, 0.2)) == 0


def test_find_a_bar_on_a_panel_from_a_depth_frame_alone() -> None:
    """No handle node: the bar is the cluster standing proud of the panel's front."""
    normal, tangent = _front(-0.5)
    plane_point = np.array([1.0, 3.0, 0.5])
    bar_center = plane_point - 0.2 * tangent + 0.035 * normal + np.array([0.0, 0.0, -0.05])
    axis = tangent  # a drawer's horizontal bar
    bar = {"center": bar_center, "axis": axis, "length": 0.16, "front": 0.043}
    frame = _render_front(plane_point + 0.75 * normal, normal, plane_point, bar)
    prior = FrontPlane(normal, plane_point + 0.01 * normal)
    found = find_handle([(frame, frame.world_T_camera_odom)], prior, (-0.3, 0.3), (0.3, 0.7))
    assert found is not None
    _, handle = found
    assert np.linalg.norm(handle.center - bar_center) < 0.01
    assert not handle.vertical
    # The panel's extent bounds the search: a window away from the bar finds nothing.
    assert find_handle([(frame, frame.world_T_camera_odom)], prior, (0.0, 0.3), (0.3, 0.7)) is None
