"""Planar-motion constraint: on a flat floor only x, y and yaw of the odometry drift are free.

A ground robot's odometry knows the camera's height, roll and pitch well (leg or wheel
kinematics and the IMU's gravity vector); what drifts is the planar pose of the base. So
every estimate is written as `world_T_camera = C @ odom_T_camera` with `C` a rotation about
the vertical axis plus a horizontal translation, and every registration result is projected
onto that form before it is used: the errors a 6-DoF registration makes in height, roll and
pitch (depth noise tilting a view by a tenth of a degree) are dropped instead of being
chained from keyframe to keyframe. This is what RTAB-Map's `Reg/Force3DoF` does for ground
robots. The odometry frame's z axis must be vertical (true of the sim robot and of Spot's
`odom` and `vision` frames); turn it off (`SlamConfig.planar_motion`) on stairs or ramps.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from curiousbot.slam import se3

Matrix4 = NDArray[np.float64]


def _yaw_of(rotation: NDArray[np.float64]) -> float:
    """The rotation about z nearest (Frobenius) to a 3x3 rotation."""
    return math.atan2(rotation[1, 0] - rotation[0, 1], rotation[0, 0] + rotation[1, 1])


def project_drift(drift: Matrix4, camera_in_odom: NDArray[np.float64]) -> Matrix4:
    """The planar transform nearest `drift` that puts the camera at the same x, y.

    `drift` maps odometry coordinates to corrected ones; `camera_in_odom` is the camera
    center in odometry coordinates. Keeping the corrected camera x, y (rather than the
    drift's own translation) means a tilt error removed here does not move the camera
    sideways by the lever arm between it and the odometry origin.
    """
    yaw = _yaw_of(drift[:3, :3])
    c, s = math.cos(yaw), math.sin(yaw)
    out = np.eye(4)
    out[:2, :2] = [[c, -s], [s, c]]
    corrected = drift[:3, :3] @ camera_in_odom + drift[:3, 3]
    out[:2, 3] = corrected[:2] - out[:2, :2] @ camera_in_odom[:2]
    return out


def project_pose(world_T_camera: Matrix4, world_T_camera_odom: Matrix4) -> Matrix4:
    """`world_T_camera` with the odometry's height, roll and pitch (a planar correction)."""
    drift = world_T_camera @ se3.inverse(world_T_camera_odom)
    return project_drift(drift, world_T_camera_odom[:3, 3]) @ world_T_camera_odom


def project_relative(
    target_T_source: Matrix4, odom_T_target: Matrix4, odom_T_source: Matrix4
) -> Matrix4:
    """A relative pose made consistent with planar drift of both frames' odometry poses.

    Two estimates `C_t @ odom_T_target` and `C_s @ odom_T_source` (C planar) are related by
    `odom_T_target^-1 @ C @ odom_T_source` with `C = C_t^-1 @ C_s` planar too: the
    measurement is written in that form and `C` projected.
    """
    drift = odom_T_target @ target_T_source @ se3.inverse(odom_T_source)
    planar = project_drift(drift, odom_T_source[:3, 3])
    return se3.inverse(odom_T_target) @ planar @ odom_T_source
