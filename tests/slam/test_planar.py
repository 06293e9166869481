"""Planar-motion projection: estimates keep the odometry's height, roll and pitch."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from curiousbot.slam import se3
from curiousbot.slam.planar import project_drift, project_pose, project_relative


def pose(x: float, y: float, z: float, roll: float, pitch: float, yaw: float) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = Rotation.from_euler("xyz", [roll, pitch, yaw]).as_matrix()
    out[:3, 3] = [x, y, z]
    return out


def planar(x: float, y: float, yaw: float) -> np.ndarray:
    return pose(x, y, 0.0, 0.0, 0.0, yaw)


# a camera 0.55 m up, pitched down 20 degrees (OpenCV axes: z forward), heading 30 degrees
CAMERA = planar(1.0, 2.0, math.radians(30)) @ pose(0.3, 0.0, 0.55, 0, 0, 0)
CAMERA = CAMERA @ pose(0, 0, 0, -math.pi / 2 - math.radians(20), 0, -math.pi / 2)

angles = st.floats(-math.pi, math.pi)
small = st.floats(-0.05, 0.05)
metres = st.floats(-3.0, 3.0)


@given(x=metres, y=metres, yaw=angles)
def test_planar_drift_is_kept_exactly(x: float, y: float, yaw: float) -> None:
    estimate = planar(x, y, yaw) @ CAMERA
    np.testing.assert_allclose(project_pose(estimate, CAMERA), estimate, atol=1e-12)


@given(dz=small, droll=small, dpitch=small, x=metres, yaw=angles)
def test_tilt_and_height_come_from_odometry(
    dz: float, droll: float, dpitch: float, x: float, yaw: float
) -> None:
    """A 6-DoF error in height, roll, pitch is dropped; the camera's x, y stay put."""
    estimate = planar(x, 0.5, yaw) @ CAMERA @ pose(0.0, 0.0, dz, droll, dpitch, 0.0)
    projected = project_pose(estimate, CAMERA)
    drift = projected @ se3.inverse(CAMERA)
    # the drift is a rotation about z plus a horizontal translation
    np.testing.assert_allclose(drift[2, :3], [0.0, 0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(drift[:3, 2], [0.0, 0.0, 1.0], atol=1e-12)
    assert drift[2, 3] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(projected[:2, 3], estimate[:2, 3], atol=1e-12)
    assert projected[2, 3] == pytest.approx(CAMERA[2, 3])
    # the heading error of the estimate survives (within what the tilt changed)
    heading = math.atan2(drift[1, 0], drift[0, 0])
    assert abs(math.remainder(heading - yaw, math.tau)) < 0.1


def test_drift_projection_keeps_the_camera_position_not_the_drift_translation() -> None:
    """A tilt about the odometry origin moves a far camera: its x, y are what is kept."""
    camera = np.array([5.0, 0.0, 0.5])
    tilted = pose(0.0, 0.0, 0.0, 0.0, math.radians(1.0), 0.0)
    projected = project_drift(tilted, camera)
    corrected = tilted[:3, :3] @ camera
    np.testing.assert_allclose((projected[:3, :3] @ camera + projected[:3, 3])[:2], corrected[:2])
    np.testing.assert_allclose(projected[:3, :3], np.eye(3), atol=1e-12)


@settings(max_examples=50)
@given(
    a=st.tuples(metres, metres, angles),
    b=st.tuples(metres, metres, angles),
    dz=small,
    dpitch=small,
)
def test_relative_projection_makes_planar_consistent_measurements(
    a: tuple[float, float, float], b: tuple[float, float, float], dz: float, dpitch: float
) -> None:
    odom_target = planar(*a) @ CAMERA
    odom_source = planar(*b) @ CAMERA @ pose(0.1, 0.0, 0.0, 0.0, 0.0, 0.2)
    # estimates with planar drifts: their relative pose is planar-consistent already
    world_target = planar(0.02, -0.01, 0.01) @ odom_target
    world_source = planar(-0.03, 0.02, -0.02) @ odom_source
    exact = se3.relative(world_target, world_source)
    np.testing.assert_allclose(project_relative(exact, odom_target, odom_source), exact, atol=1e-9)
    # a measurement with a height and pitch error is brought back into that form
    noisy = exact @ pose(0.0, 0.0, dz, 0.0, dpitch, 0.0)
    projected = project_relative(noisy, odom_target, odom_source)
    drift = odom_target @ projected @ se3.inverse(odom_source)
    np.testing.assert_allclose(drift[2, :3], [0.0, 0.0, 1.0], atol=1e-9)
    assert drift[2, 3] == pytest.approx(0.0, abs=1e-9)


@settings(max_examples=50)
@given(kf=st.tuples(metres, metres, angles), cur=st.tuples(metres, metres, angles), dz=small)
def test_relative_projection_composes_with_the_keyframe_pose(
    kf: tuple[float, float, float], cur: tuple[float, float, float], dz: float
) -> None:
    """What the estimator relies on: keyframe pose @ projected relative pose is the
    projected absolute pose, and the current camera keeps the measured x, y."""
    odom_kf, odom_cur = planar(*kf) @ CAMERA, planar(*cur) @ CAMERA
    world_kf = planar(0.05, -0.02, 0.03) @ odom_kf  # a planar-corrected keyframe
    measured = se3.relative(world_kf, planar(0.01, 0.02, -0.01) @ odom_cur)
    measured = measured @ pose(0.0, 0.0, dz, dz, -dz, 0.0)  # with a tilt and height error
    composed = world_kf @ project_relative(measured, odom_kf, odom_cur)
    np.testing.assert_allclose(composed, project_pose(world_kf @ measured, odom_cur), atol=1e-9)
    np.testing.assert_allclose(composed[:2, 3], (world_kf @ measured)[:2, 3], atol=1e-9)
