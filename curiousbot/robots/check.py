"""`check_robot`: a conformance check that any `Robot` backend must pass (like Gymnasium's
`check_env`).

It calls every protocol method once and checks types, shapes, dtypes and units (metres,
radians, seconds) of what comes back, plus a few semantic laws: `sit` lowers the front
camera and `stand` raises it again, commanding the current pose succeeds without moving,
an unknown camera is refused with `RobotError`. Run it with the robot standing in free
space (nothing within arm's reach): it moves the arm and the body, not the base.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial
from typing import Any

import numpy as np

from curiousbot.errors import RobotError
from curiousbot.robots.base import Frame, GraspResult, MotionResult, Robot, SE2Pose

MAX_DEPTH_M = 20.0  # larger values mean millimetres or garbage
MAX_GRIPPER_WIDTH_M = 0.3


class _Problems:
    def __init__(self) -> None:
        self.items: list[str] = []

    def check(self, ok: bool, message: str) -> bool:
        if not ok:
            self.items.append(message)
        return ok


def _is_rigid(pose: Any) -> bool:
    pose = np.asarray(pose)
    if pose.shape != (4, 4) or not np.all(np.isfinite(pose)):
        return False
    rotation = pose[:3, :3]
    return bool(
        np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-5)
        and abs(np.linalg.det(rotation) - 1.0) < 1e-5
        and np.allclose(pose[3], [0.0, 0.0, 0.0, 1.0])
    )


def _check_frame(p: _Problems, frame: Any, camera: str) -> None:
    where = f"observe({camera!r})"
    if not p.check(isinstance(frame, Frame), f"{where} returned {type(frame).__name__}, not Frame"):
        return
    k = frame.intrinsics
    h, w = k.height, k.width
    p.check(
        frame.rgb.dtype == np.uint8 and frame.rgb.shape == (h, w, 3),
        f"{where}.rgb must be uint8 {h}x{w}x3, got {frame.rgb.dtype} {frame.rgb.shape}",
    )
    depth = frame.depth_m
    p.check(
        depth.dtype == np.float32 and depth.shape == (h, w),
        f"{where}.depth_m must be float32 {h}x{w}, got {depth.dtype} {depth.shape}",
    )
    p.check(
        bool(np.all(np.isfinite(depth)) and np.all(depth >= 0)),
        f"{where}.depth_m must be finite and >= 0 (0 = invalid)",
    )
    valid = depth[depth > 0]
    if p.check(valid.size > 0, f"{where}.depth_m has no valid pixel"):
        p.check(
            float(valid.max()) <= MAX_DEPTH_M,
            f"{where}.depth_m max {float(valid.max()):.1f} > {MAX_DEPTH_M} m: not metres?",
        )
    p.check(
        k.fx > 0 and k.fy > 0 and 0 <= k.cx < w and 0 <= k.cy < h,
        f"{where}.intrinsics implausible: {k}",
    )
    p.check(
        _is_rigid(frame.world_T_camera_odom),
        f"{where}.world_T_camera_odom is not a rigid 4x4 transform",
    )
    p.check(
        isinstance(frame.t, float) and math.isfinite(frame.t) and frame.t >= 0,
        f"{where}.t must be finite seconds >= 0, got {frame.t!r}",
    )
    p.check(frame.camera == camera, f"{where}.camera is {frame.camera!r}")


def _check_motion(p: _Problems, name: str, result: Any, *, must_succeed: bool = True) -> None:
    if not p.check(
        isinstance(result, MotionResult),
        f"{name} returned {type(result).__name__}, not MotionResult",
    ):
        return
    if must_succeed:
        p.check(result.success, f"{name} failed: {result.message}")
    p.check(
        math.isfinite(result.position_error_m) and result.position_error_m >= 0,
        f"{name}.position_error_m must be metres >= 0, got {result.position_error_m}",
    )
    p.check(
        math.isfinite(result.duration_s) and result.duration_s >= 0,
        f"{name}.duration_s must be seconds >= 0, got {result.duration_s}",
    )


def _check_grasp(p: _Problems, name: str, result: Any) -> None:
    if not p.check(
        isinstance(result, GraspResult), f"{name} returned {type(result).__name__}, not GraspResult"
    ):
        return
    p.check(isinstance(result.holding, bool), f"{name}.holding must be a bool")
    p.check(
        0.0 <= result.width_m <= MAX_GRIPPER_WIDTH_M,
        f"{name}.width_m {result.width_m} outside [0, {MAX_GRIPPER_WIDTH_M}] m",
    )


def _call(p: _Problems, name: str, fn: Callable[[], Any]) -> Any:
    try:
        return fn()
    except Exception as exc:  # a conformance check reports, it does not stop at the first
        p.check(False, f"{name} raised {type(exc).__name__}: {exc}")
        return None


def check_robot(robot: Robot) -> list[str]:
    """Check `robot` against the `Robot` contract; raises `RobotError` listing every problem.

    Returns the names of the checks that ran (for logs).
    """
    p = _Problems()
    ran: list[str] = []
    if not isinstance(robot, Robot):
        raise RobotError(f"{type(robot).__name__} does not implement the Robot protocol")

    cameras = _call(p, "cameras()", robot.cameras)
    ran.append("cameras")
    if p.check(
        isinstance(cameras, list) and len(cameras) > 0 and all(isinstance(c, str) for c in cameras),
        "cameras() must list camera names",
    ):
        for camera in cameras:
            observed = _call(p, f"observe({camera!r})", partial(robot.observe, camera))
            _check_frame(p, observed, camera)
        ran.append("observe")
    try:
        robot.observe("no-such-camera")
        p.check(False, "observe('no-such-camera') must raise RobotError")
    except RobotError:
        pass
    except Exception as exc:
        p.check(False, f"observe('no-such-camera') raised {type(exc).__name__}, not RobotError")

    odom = _call(p, "odometry()", robot.odometry)
    ran.append("odometry")
    if p.check(isinstance(odom, SE2Pose), "odometry() must return an SE2Pose"):
        p.check(
            all(math.isfinite(v) for v in (odom.x, odom.y, odom.yaw)), "odometry() must be finite"
        )
        p.check(
            -math.pi - 1e-6 <= odom.yaw <= math.pi + 1e-6,
            f"odometry().yaw {odom.yaw} is not radians in [-pi, pi]",
        )
        _check_motion(
            p, "move_base(current pose)", _call(p, "move_base", lambda: robot.move_base(odom))
        )
        after = robot.odometry()
        p.check(
            math.hypot(after.x - odom.x, after.y - odom.y) < 0.05,
            "move_base(current pose) moved the base by more than 5 cm",
        )
        ran.append("move_base")

    pose = _call(p, "gripper_pose()", robot.gripper_pose)
    ran.append("gripper_pose")
    if p.check(_is_rigid(pose), "gripper_pose() must be a rigid 4x4 transform"):
        _check_motion(
            p, "move_arm(current pose)", _call(p, "move_arm", lambda: robot.move_arm(pose))
        )
        moved = float(np.linalg.norm(np.asarray(robot.gripper_pose())[:3, 3] - pose[:3, 3]))
        p.check(moved < 0.03, f"move_arm(current pose) moved the gripper {moved:.3f} m")
        ran.append("move_arm")

    _check_grasp(p, "open_gripper()", _call(p, "open_gripper", robot.open_gripper))
    closed = _call(p, "close_gripper", robot.close_gripper)
    _check_grasp(p, "close_gripper()", closed)
    if isinstance(closed, GraspResult):
        p.check(not closed.holding, "close_gripper() in free space reports holding something")
    ran.append("gripper")

    def camera_height() -> float:
        return float(robot.observe(cameras[0]).world_T_camera_odom[2, 3])

    if isinstance(cameras, list) and cameras:
        standing = _call(p, "observe", camera_height)
        _check_motion(p, "sit()", _call(p, "sit", robot.sit))
        sitting = _call(p, "observe", camera_height)
        _check_motion(p, "stand()", _call(p, "stand", robot.stand))
        stood = _call(p, "observe", camera_height)
        if None not in (standing, sitting, stood):
            p.check(
                sitting < standing - 0.05,
                f"sit() must lower the main camera (from {standing:.2f} m to {sitting:.2f} m)",
            )
            p.check(abs(stood - standing) < 0.03, "stand() must restore the camera height")
        ran.append("sit_stand")

    _check_motion(p, "stow_arm()", _call(p, "stow_arm", robot.stow_arm))
    ran.append("stow_arm")
    if p.items:
        raise RobotError(
            f"{type(robot).__name__} fails the Robot contract:\n- " + "\n- ".join(p.items)
        )
    return ran
