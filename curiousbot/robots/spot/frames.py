"""Frame conventions between Spot and curiousbot, and pose conversions.

Spot's `hand` frame has x along the approach (out of the palm), y to the left and z up
through the fixed jaw; the claw closes along z. curiousbot's gripper frame has z along the
approach, y along the closing axis and x = y cross z. So the gripper's axes are Spot's
hand axes permuted (`HAND_R_GRIPPER`), and a tool point ahead of the hand origin is an
offset along hand x. Camera sensor frames (`frame_name_image_sensor`) already have the
OpenCV axes curiousbot uses (x right, y down, z forward).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from bosdyn.api import geometry_pb2
from bosdyn.client import math_helpers
from bosdyn.client.frame_helpers import get_a_tform_b
from numpy.typing import NDArray

from curiousbot.errors import RobotError
from curiousbot.robots.base import Matrix4

# Columns: the gripper's x, y, z axes written in the hand frame.
HAND_R_GRIPPER = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def hand_T_gripper(tool_offset_m: float = 0.0) -> Matrix4:
    """The curiousbot gripper frame in Spot's hand frame, `tool_offset_m` ahead of it."""
    pose = np.eye(4)
    pose[:3, :3] = HAND_R_GRIPPER
    pose[0, 3] = tool_offset_m
    return pose


def matrix_from_proto(pose: geometry_pb2.SE3Pose) -> Matrix4:
    """A 4x4 float64 matrix from an `SE3Pose` message."""
    return np.asarray(math_helpers.SE3Pose.from_proto(pose).to_matrix(), dtype=np.float64)


def proto_from_matrix(pose: NDArray[np.floating[Any]]) -> geometry_pb2.SE3Pose:
    """An `SE3Pose` message from a 4x4 rigid transform."""
    return math_helpers.SE3Pose.from_matrix(np.asarray(pose, dtype=np.float64)).to_proto()


def snapshot_transform(
    snapshot: geometry_pb2.FrameTreeSnapshot, frame_a: str, frame_b: str
) -> Matrix4:
    """a_T_b from a transforms snapshot; `RobotError` naming the frames it has if not."""
    pose = get_a_tform_b(snapshot, frame_a, frame_b)
    if pose is None:
        known = ", ".join(sorted(snapshot.child_to_parent_edge_map))
        raise RobotError(
            f"the robot's transforms snapshot has no path from {frame_a!r} to {frame_b!r}; "
            f"frames: {known}"
        )
    return np.asarray(pose.to_matrix(), dtype=np.float64)
