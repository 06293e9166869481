"""Gripper frames for top-down grasps and the rigid motions the grasp skills make with them.

Gripper frame (the `Robot` protocol's): z is the approach direction, y the closing axis of
the fingers, x = y cross z. A top-down grasp has z pointing down; its closing axis lies in
the floor plane and is given by its yaw. A parallel gripper is symmetric under a half turn
about its approach axis, so every grasp has a twin (`flipped_closing`) that holds the same
way; an arm may reach one and not the other.

All poses are 4x4 world_T_gripper matrices (metres) in the frame of the graph.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

Pose = NDArray[np.float64]

WORLD_UP = np.array([0.0, 0.0, 1.0])


def top_down_grasp(position_m: ArrayLike, closing_yaw_rad: float) -> Pose:
    """world_T_gripper with the approach straight down and the fingers closing along the
    horizontal direction at `closing_yaw_rad`, centered on `position_m` (x, y, z)."""
    closing = np.array([math.cos(closing_yaw_rad), math.sin(closing_yaw_rad), 0.0])
    return gripper_frame(-WORLD_UP, closing, position_m)


def gripper_frame(approach: ArrayLike, closing: ArrayLike, position_m: ArrayLike) -> Pose:
    """world_T_gripper from the approach direction (gripper z), the closing axis (gripper
    y, orthogonal to it) and the TCP position; x completes the right-handed frame."""
    approach_v = np.asarray(approach, dtype=np.float64).reshape(3)
    closing_v = np.asarray(closing, dtype=np.float64).reshape(3)
    pose = np.eye(4)
    pose[:3, 0] = np.cross(closing_v, approach_v)
    pose[:3, 1] = closing_v
    pose[:3, 2] = approach_v
    pose[:3, 3] = np.asarray(position_m, dtype=np.float64).reshape(3)
    return pose


def flipped_closing(pose: Pose) -> Pose:
    """The same grasp turned half a turn about its approach axis (x and y negated)."""
    out = np.array(pose, dtype=np.float64, copy=True)
    out[:3, 0] *= -1.0
    out[:3, 1] *= -1.0
    return out


def translated(pose: Pose, offset_m: ArrayLike) -> Pose:
    """`pose` moved by a world-frame offset (x, y, z)."""
    out = np.array(pose, dtype=np.float64, copy=True)
    out[:3, 3] += np.asarray(offset_m, dtype=np.float64).reshape(3)
    return out


def raised(pose: Pose, dz_m: float) -> Pose:
    """`pose` moved up by `dz_m` (down for negative values)."""
    return translated(pose, (0.0, 0.0, dz_m))


def along_approach(pose: Pose, distance_m: float) -> Pose:
    """`pose` moved `distance_m` along its own approach axis (negative: backwards)."""
    return translated(pose, distance_m * np.asarray(pose[:3, 2]))


def axis_rotation(axis: ArrayLike, angle_rad: float) -> NDArray[np.float64]:
    """The 3x3 rotation by `angle_rad` about a unit `axis` (Rodrigues)."""
    k = np.asarray(axis, dtype=np.float64).reshape(3)
    k = k / np.linalg.norm(k)
    skew = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle_rad) * skew + (1.0 - math.cos(angle_rad)) * skew @ skew


def rotated_about(pose: Pose, pivot_m: ArrayLike, axis: ArrayLike, angle_rad: float) -> Pose:
    """`pose` carried rigidly by a rotation of `angle_rad` about the world line through
    `pivot_m` along `axis` (right-handed)."""
    rotation = axis_rotation(axis, angle_rad)
    pivot = np.asarray(pivot_m, dtype=np.float64).reshape(3)
    out = np.eye(4)
    out[:3, :3] = rotation @ np.asarray(pose[:3, :3])
    out[:3, 3] = pivot + rotation @ (np.asarray(pose[:3, 3]) - pivot)
    return out


def natural_closing_yaw(closing_yaw_rad: float, base_yaw_rad: float) -> float:
    """The closing yaw of the two twins (`flipped_closing`) nearer to the arm's unrolled
    wrist, fingers across the robot's heading: less wrist roll, a shorter arm motion."""
    across = base_yaw_rad + math.pi / 2.0
    return across + math.remainder(closing_yaw_rad - across, math.pi)
