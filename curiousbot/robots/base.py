"""The contract every robot backend implements (sim, Spot), and the `Frame` it returns.

Everything above the backends (perception, SLAM, planning, skills, the agent) knows only
these types. Poses given to and returned by a `Robot` are in the robot's *odometry* frame
(what Spot calls `odom`): it drifts; SLAM estimates the correction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from curiousbot.errors import FrameError
from curiousbot.geometry import Pinhole

Matrix4 = NDArray[np.float64]


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics in pixels (OpenCV convention: x right, y down, z forward)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @property
    def matrix(self) -> NDArray[np.float64]:
        """The 3x3 matrix K."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def pinhole(self) -> Pinhole:
        """Focal lengths and principal point, for `curiousbot.geometry.project`."""
        return Pinhole(self.fx, self.fy, self.cx, self.cy)

    @classmethod
    def from_fov(cls, width: int, height: int, hfov_rad: float) -> CameraIntrinsics:
        """Square pixels, principal point at the center, horizontal field of view given."""
        fx = (width / 2.0) / math.tan(hfov_rad / 2.0)
        return cls(width, height, fx, fx, (width - 1) / 2.0, (height - 1) / 2.0)


@dataclass(frozen=True)
class SE2Pose:
    """A planar pose: position (m) and heading (rad) in the odometry frame."""

    x: float
    y: float
    yaw: float

    def matrix(self, z: float = 0.0) -> Matrix4:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        out = np.eye(4)
        out[:2, :2] = [[c, -s], [s, c]]
        out[:3, 3] = [self.x, self.y, z]
        return out

    @classmethod
    def from_matrix(cls, pose: Matrix4) -> SE2Pose:
        return cls(float(pose[0, 3]), float(pose[1, 3]), math.atan2(pose[1, 0], pose[0, 0]))


class FrameTruth(Protocol):
    """Ground truth a backend attaches to its frames (the simulator: segmentation, true
    camera pose). Only that backend's own components (its detector, its ground-truth pose
    estimator) and evaluation read it; robot-agnostic code never does."""

    def check(self, frame: Frame) -> None:
        """Raise `FrameError` when the truth does not fit `frame` (shapes, types)."""
        ...


@dataclass(frozen=True)
class Frame:
    """One RGB-D observation.

    `depth_m` holds metres with 0 where invalid. `world_T_camera_odom` is the camera pose
    by the robot's odometry (OpenCV camera axes). `truth` is backend-defined ground truth
    (`FrameTruth`; None on a real robot), for that backend's components and evaluation.
    """

    rgb: NDArray[np.uint8]  # HxWx3
    depth_m: NDArray[np.float32]  # HxW
    intrinsics: CameraIntrinsics
    t: float  # seconds since the robot started
    world_T_camera_odom: Matrix4
    camera: str = "front"
    truth: FrameTruth | None = None

    def __post_init__(self) -> None:
        h, w = self.intrinsics.height, self.intrinsics.width
        if self.rgb.shape != (h, w, 3) or self.rgb.dtype != np.uint8:
            raise FrameError(f"rgb must be uint8 {h}x{w}x3, got {self.rgb.dtype} {self.rgb.shape}")
        if self.depth_m.shape != (h, w) or self.depth_m.dtype != np.float32:
            raise FrameError(
                f"depth_m must be float32 {h}x{w} (metres, 0 invalid), "
                f"got {self.depth_m.dtype} {self.depth_m.shape}"
            )
        check_matrix4("world_T_camera_odom", self.world_T_camera_odom)
        if self.truth is not None:
            self.truth.check(self)

    def sanitized(self) -> Frame:
        """A copy whose depth has NaN, inf and negative values replaced by 0 (invalid)."""
        depth = np.asarray(self.depth_m, dtype=np.float32)
        bad = ~np.isfinite(depth) | (depth < 0)
        if not bad.any() and depth.dtype == self.depth_m.dtype:
            return self
        clean = np.where(bad, np.float32(0.0), depth).astype(np.float32)
        return replace(self, depth_m=clean)

    @property
    def valid_depth_fraction(self) -> float:
        depth = self.depth_m
        return float(np.mean(np.isfinite(depth) & (depth > 0)))


def check_matrix4(name: str, pose: NDArray[np.float64]) -> None:
    """Raise `FrameError` naming `name` unless `pose` is a 4x4 matrix."""
    shape = np.asarray(pose).shape
    if shape != (4, 4):
        raise FrameError(f"{name} must be a 4x4 matrix, got shape {shape}")


@dataclass(frozen=True)
class MotionResult:
    """Outcome of a base, arm or body motion."""

    success: bool
    message: str = ""
    position_error_m: float = 0.0
    duration_s: float = 0.0


@dataclass(frozen=True)
class GraspResult:
    """Outcome of closing the gripper: whether it holds something, and the finger gap."""

    holding: bool
    width_m: float
    message: str = ""


@runtime_checkable
class Robot(Protocol):
    """A mobile manipulator: holonomic base, body height, 6-DoF arm, gripper, RGB-D cameras.

    All poses are in the odometry frame (metres, radians). Motions block until done or
    failed and report the outcome; they raise `RobotError` only when the robot cannot go on.
    """

    def cameras(self) -> list[str]:
        """Names of the cameras `observe` accepts; the first is the main RGB-D camera."""
        ...

    def observe(self, camera: str = "front") -> Frame:
        """Capture one RGB-D frame."""
        ...

    def odometry(self) -> SE2Pose:
        """The base pose by odometry."""
        ...

    def move_base(self, goal: SE2Pose, timeout_s: float = 20.0) -> MotionResult:
        """Drive the base to a planar goal."""
        ...

    def move_arm(self, world_T_gripper: Matrix4, timeout_s: float = 10.0) -> MotionResult:
        """Move the gripper to a pose (gripper z axis = approach direction)."""
        ...

    def stow_arm(self) -> MotionResult:
        """Fold the arm to its travel pose."""
        ...

    def open_gripper(self) -> GraspResult: ...

    def close_gripper(self) -> GraspResult:
        """Close the gripper; `holding` tells whether the fingers closed on something."""
        ...

    def sit(self) -> MotionResult:
        """Lower the body (to look under furniture)."""
        ...

    def stand(self) -> MotionResult: ...

    def gripper_pose(self) -> Matrix4:
        """Current world_T_gripper in the odometry frame."""
        ...


@runtime_checkable
class SupportsCheckpoint(Protocol):
    """A robot whose complete state can be saved and put back (the simulator can; a real
    robot cannot). The exploration loop checkpoints it with its own state when it is one,
    so that `--resume` continues the run exactly; the bytes are opaque to the loop."""

    def checkpoint(self) -> bytes:
        """Everything that decides how the robot and its world go on, as bytes."""
        ...

    def restore(self, checkpoint: bytes) -> None:
        """Continue from `checkpoint()` bytes (taken with the same world and config)."""
        ...
