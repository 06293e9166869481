"""`SpotRobot`: the `Robot` protocol on a Boston Dynamics Spot with an arm (bosdyn-client).

Every motion is one robot command sent with the session's lease, then its feedback is
polled (as the SDK's blocking helpers do) until the command reports an end; the outcome
is then checked against the robot state (how far the base or the gripper ended from the
goal), so a command that ends blocked reports `success=False` with the distance left.
Poses are in Spot's `odom` frame, which is what the `Robot` protocol calls odometry.

Errors that mean the run cannot go on (lease taken, motors off, robot gone) raise a
`SpotError` (a `RobotError`); a motion that simply did not get there returns a failed
`MotionResult`. Use it as a context manager: leaving the block, Ctrl-C included, stops
the robot, sits it down, powers it off and returns the lease.
"""

from __future__ import annotations

import atexit
import logging
import math
import signal
import threading
import time
from collections.abc import Callable, Mapping
from types import FrameType, TracebackType
from typing import Any

import numpy as np
from bosdyn.api import (
    arm_command_pb2,
    basic_command_pb2,
    gripper_command_pb2,
    image_pb2,
    robot_command_pb2,
)
from bosdyn.client.frame_helpers import BODY_FRAME_NAME, HAND_FRAME_NAME, ODOM_FRAME_NAME
from bosdyn.client.image import build_image_request
from bosdyn.client.robot_command import RobotCommandBuilder

from curiousbot.errors import RobotError
from curiousbot.robots.base import Frame, GraspResult, Matrix4, MotionResult, SE2Pose
from curiousbot.robots.spot.config import SpotConfig
from curiousbot.robots.spot.errors import SpotError, translate
from curiousbot.robots.spot.frames import (
    hand_T_gripper,
    proto_from_matrix,
    snapshot_transform,
)
from curiousbot.robots.spot.images import decode_depth_m, decode_rgb, intrinsics_of
from curiousbot.robots.spot.realsense import RealSenseCamera
from curiousbot.robots.spot.session import SpotSession

log = logging.getLogger(__name__)
IMAGE = image_pb2.Image
STATUS = basic_command_pb2.RobotCommandFeedbackStatus
SE2 = basic_command_pb2.SE2TrajectoryCommand.Feedback
CARTESIAN = arm_command_pb2.ArmCartesianCommand.Feedback
NAMED = arm_command_pb2.NamedArmPositionsCommand.Feedback
CLAW = gripper_command_pb2.ClawGripperCommand.Feedback
STAND = basic_command_pb2.StandCommand.Feedback
SIT = basic_command_pb2.SitCommand.Feedback

# Decides from one feedback message: None = keep polling, else (reached its end, message).
Judge = Callable[[robot_command_pb2.RobotCommandFeedback], tuple[bool, str] | None]
# Adds backend-specific fields to a frame from the extra image responses (the emulator's
# ground truth for the simulated detector); see `SpotRobot.frame_hook`.
FrameHook = Callable[[Frame, Mapping[str, image_pb2.ImageResponse]], Frame]


def _rotation_angle(rotation: np.ndarray) -> float:
    return float(math.acos(min(1.0, max(-1.0, (np.trace(rotation) - 1.0) / 2.0))))


def _wrap(angle: float) -> float:
    return math.remainder(angle, math.tau)


class SpotRobot:
    """The `Robot` protocol on Spot. Build it with `curiousbot.robots.spot.connect`."""

    def __init__(
        self,
        session: SpotSession,
        frame_hook: FrameHook | None = None,
        extra_sources: Mapping[str, tuple[str, ...]] | None = None,
    ) -> None:
        self.session = session
        self.config: SpotConfig = session.config
        self.frame_hook = frame_hook
        self.extra_sources = dict(extra_sources or {})
        self._realsense: dict[str, RealSenseCamera] = {}
        self._previous_sigterm: Any = None
        atexit.register(self.close)  # the last exit path: an interpreter that ends without `with`

    # -- life cycle ------------------------------------------------------------------------
    def close(self) -> None:
        """Stop, sit, power off, return the lease (idempotent). Ctrl-C waits for it."""
        atexit.unregister(self.close)
        if self.session.closed:
            return
        main = threading.current_thread() is threading.main_thread()
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
        try:
            for camera in self._realsense.values():
                camera.close()
            self.session.shutdown()
        finally:
            if main and previous is not None:
                signal.signal(signal.SIGINT, previous)

    def __enter__(self) -> SpotRobot:
        if threading.current_thread() is threading.main_thread():

            def terminate(signum: int, frame: FrameType | None) -> None:
                raise KeyboardInterrupt(f"signal {signum}")

            self._previous_sigterm = signal.signal(signal.SIGTERM, terminate)
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        try:
            self.close()
        finally:
            if self._previous_sigterm is not None:
                signal.signal(signal.SIGTERM, self._previous_sigterm)
                self._previous_sigterm = None

    # -- plumbing ----------------------------------------------------------------------------
    def _state(self) -> Any:
        try:
            return self.session.state_client.get_robot_state(timeout=self.config.rpc_timeout_s)
        except Exception as exc:
            raise translate(exc, "reading the robot state") from None

    def _odom_T(self, frame_name: str) -> Matrix4:
        snapshot = self._state().kinematic_state.transforms_snapshot
        return snapshot_transform(snapshot, ODOM_FRAME_NAME, frame_name)

    def _run(
        self,
        what: str,
        command: robot_command_pb2.RobotCommand,
        judge: Judge,
        timeout_s: float,
        end_time_s: float | None = None,
    ) -> tuple[bool, str, float]:
        """Send `command`, poll its feedback until `judge` decides or `timeout_s` passes.

        Returns (reached its end, message, seconds taken).
        """
        if self.session.closed:
            raise SpotError(f"{what}: the connection to the robot is closed")
        client = self.session.command_client
        started = time.monotonic()
        try:
            command_id = client.robot_command(
                command, end_time_secs=end_time_s, timeout=self.config.rpc_timeout_s
            )
            while True:
                response = client.robot_command_feedback(
                    command_id, timeout=self.config.rpc_timeout_s
                )
                verdict = judge(response.feedback)
                if verdict is not None:
                    return verdict[0], verdict[1], time.monotonic() - started
                if time.monotonic() - started > timeout_s:
                    client.robot_command(
                        RobotCommandBuilder.stop_command(), timeout=self.config.rpc_timeout_s
                    )
                    return False, f"timeout after {timeout_s:.1f} s", time.monotonic() - started
                time.sleep(self.config.feedback_period_s)
        except SpotError:
            raise
        except Exception as exc:
            raise translate(exc, what) from None

    # -- Robot protocol: sensing -------------------------------------------------------------
    def cameras(self) -> list[str]:
        return list(self.config.cameras)

    def observe(self, camera: str = "front") -> Frame:
        settings = self.config.cameras.get(camera)
        if settings is None:
            raise RobotError(f"unknown camera {camera!r}; valid: {', '.join(self.cameras())}")
        if settings.source == "realsense":
            return self._observe_realsense(camera)
        color_format = IMAGE.FORMAT_JPEG if self.config.color_format == "jpeg" else IMAGE.FORMAT_RAW
        requests = [
            build_image_request(
                settings.color_source,
                quality_percent=self.config.jpeg_quality,
                image_format=color_format,
                pixel_format=IMAGE.PIXEL_FORMAT_RGB_U8,
            ),
            build_image_request(
                settings.depth_source,
                image_format=IMAGE.FORMAT_RAW,
                pixel_format=IMAGE.PIXEL_FORMAT_DEPTH_U16,
            ),
        ]
        extras = self.extra_sources.get(camera, ())
        requests += [build_image_request(name, image_format=IMAGE.FORMAT_RAW) for name in extras]
        try:
            responses = self.session.image_client.get_image(
                requests, timeout=self.config.rpc_timeout_s
            )
        except Exception as exc:
            raise translate(exc, f"getting images of camera {camera!r}") from None
        for response in responses:
            if response.status != image_pb2.ImageResponse.STATUS_OK:
                status = image_pb2.ImageResponse.Status.Name(response.status)
                raise RobotError(
                    f"camera {camera!r}: image source {response.source.name!r} answered {status}"
                )
        color, depth = responses[0], responses[1]
        intrinsics = intrinsics_of(color.source)
        rgb = decode_rgb(color.shot.image)
        depth_m = decode_depth_m(depth.shot.image, depth.source.depth_scale)
        if depth_m.shape != rgb.shape[:2]:
            raise RobotError(
                f"camera {camera!r}: depth {depth_m.shape} is not registered to colour "
                f"{rgb.shape[:2]}; use a depth source 'in' the colour frame"
            )
        shot = color.shot
        pose = snapshot_transform(
            shot.transforms_snapshot, ODOM_FRAME_NAME, shot.frame_name_image_sensor
        )
        robot_s = shot.acquisition_time.seconds + shot.acquisition_time.nanos * 1e-9
        t = max(0.0, self.session.robot_seconds_to_local(robot_s) - self.session.started_local_s)
        frame = Frame(
            rgb=rgb,
            depth_m=depth_m,
            intrinsics=intrinsics,
            t=float(t),
            world_T_camera_odom=pose,
            camera=camera,
        )
        if self.frame_hook is not None:
            frame = self.frame_hook(frame, {r.source.name: r for r in responses[2:]})
        return frame

    def _observe_realsense(self, camera: str) -> Frame:
        device = self._realsense.get(camera)
        if device is None:
            device = RealSenseCamera(self.config.cameras[camera], camera)
            self._realsense[camera] = device
        rgb, depth_m = device.capture()
        captured_s = time.time()
        odom_T_body = self._odom_T(BODY_FRAME_NAME)
        return Frame(
            rgb=rgb,
            depth_m=depth_m,
            intrinsics=device.intrinsics,
            t=max(0.0, captured_s - self.session.started_local_s),
            world_T_camera_odom=odom_T_body @ device.body_T_camera,
            camera=camera,
        )

    def odometry(self) -> SE2Pose:
        return SE2Pose.from_matrix(self._odom_T(BODY_FRAME_NAME))

    def gripper_pose(self) -> Matrix4:
        return self._odom_T(HAND_FRAME_NAME) @ hand_T_gripper(self.config.tool_offset_m)

    # -- Robot protocol: base and body --------------------------------------------------------
    def move_base(self, goal: SE2Pose, timeout_s: float = 20.0) -> MotionResult:
        """A synchro SE2 trajectory to `goal` in odom; success if it ends within tolerance."""
        if not all(math.isfinite(v) for v in (goal.x, goal.y, goal.yaw)):
            raise RobotError(f"base goal must be finite, got {goal}")
        command = RobotCommandBuilder.synchro_se2_trajectory_point_command(
            goal.x, goal.y, goal.yaw, ODOM_FRAME_NAME
        )

        def judge(feedback: robot_command_pb2.RobotCommandFeedback) -> tuple[bool, str] | None:
            mobility = feedback.synchronized_feedback.mobility_command_feedback
            if mobility.status != STATUS.STATUS_PROCESSING:
                return False, STATUS.Status.Name(mobility.status)
            trajectory = mobility.se2_trajectory_feedback
            if trajectory.status == SE2.STATUS_STOPPED:
                blocked = trajectory.final_goal_status == SE2.FINAL_GOAL_STATUS_BLOCKED
                return not blocked, "blocked" if blocked else "stopped"
            return None

        ended, message, took = self._run(
            "walking", command, judge, timeout_s + 2.0, end_time_s=time.time() + timeout_s
        )
        here = self.odometry()
        distance = math.hypot(goal.x - here.x, goal.y - here.y)
        turn = abs(_wrap(goal.yaw - here.yaw))
        arrived = (
            distance < self.config.base_tolerance_m and turn < self.config.base_yaw_tolerance_rad
        )
        if ended and arrived:
            return MotionResult(True, "reached", distance, took)
        return MotionResult(
            False, f"{message}: {distance:.3f} m / {turn:.2f} rad from the goal", distance, took
        )

    def _body(
        self, what: str, command: robot_command_pb2.RobotCommand, done: Judge
    ) -> MotionResult:
        ended, message, took = self._run(what, command, done, self.config.body_timeout_s)
        return MotionResult(ended, message, 0.0, took)

    def sit(self) -> MotionResult:
        def judge(feedback: robot_command_pb2.RobotCommandFeedback) -> tuple[bool, str] | None:
            mobility = feedback.synchronized_feedback.mobility_command_feedback
            if mobility.status != STATUS.STATUS_PROCESSING:
                return False, STATUS.Status.Name(mobility.status)
            return (
                (True, "sitting") if mobility.sit_feedback.status == SIT.STATUS_IS_SITTING else None
            )

        return self._body("sitting down", RobotCommandBuilder.synchro_sit_command(), judge)

    def stand(self) -> MotionResult:
        def judge(feedback: robot_command_pb2.RobotCommandFeedback) -> tuple[bool, str] | None:
            mobility = feedback.synchronized_feedback.mobility_command_feedback
            if mobility.status != STATUS.STATUS_PROCESSING:
                return False, STATUS.Status.Name(mobility.status)
            standing = mobility.stand_feedback.status == STAND.STATUS_IS_STANDING
            return (True, "standing") if standing else None

        return self._body("standing up", RobotCommandBuilder.synchro_stand_command(), judge)

    # -- Robot protocol: arm ------------------------------------------------------------------
    def move_arm(self, world_T_gripper: Matrix4, timeout_s: float = 10.0) -> MotionResult:
        """An arm Cartesian command for Spot's hand frame, in odom; checked against the state."""
        target = np.asarray(world_T_gripper, dtype=float)
        if target.shape != (4, 4) or not np.all(np.isfinite(target)):
            raise RobotError(f"gripper pose must be a finite 4x4 matrix, got shape {target.shape}")
        if not np.allclose(target[:3, :3].T @ target[:3, :3], np.eye(3), atol=1e-4):
            raise RobotError("gripper pose rotation is not orthonormal")
        odom_T_hand = target @ np.linalg.inv(hand_T_gripper(self.config.tool_offset_m))
        command = RobotCommandBuilder.arm_pose_command_from_pose(
            proto_from_matrix(odom_T_hand), ODOM_FRAME_NAME, seconds=self.config.arm_move_s
        )

        def judge(feedback: robot_command_pb2.RobotCommandFeedback) -> tuple[bool, str] | None:
            arm = feedback.synchronized_feedback.arm_command_feedback
            if arm.status != STATUS.STATUS_PROCESSING:
                return False, STATUS.Status.Name(arm.status)
            status = arm.arm_cartesian_feedback.status
            if status == CARTESIAN.STATUS_TRAJECTORY_COMPLETE:
                return True, "reached"
            if status in (
                CARTESIAN.STATUS_TRAJECTORY_STALLED,
                CARTESIAN.STATUS_TRAJECTORY_CANCELLED,
            ):
                return False, "blocked" if status == CARTESIAN.STATUS_TRAJECTORY_STALLED else (
                    "cancelled"
                )
            return None

        ended, message, took = self._run("moving the arm", command, judge, timeout_s)
        reached = self.gripper_pose()
        position_error = float(np.linalg.norm(reached[:3, 3] - target[:3, 3]))
        angle_error = _rotation_angle(reached[:3, :3].T @ target[:3, :3])
        close = (
            position_error < self.config.arm_tolerance_m
            and angle_error < self.config.arm_orientation_tolerance_rad
        )
        if ended and close:
            return MotionResult(True, "reached", position_error, took)
        return MotionResult(
            False,
            f"{message}: {position_error:.3f} m / {angle_error:.2f} rad off",
            position_error,
            took,
        )

    def stow_arm(self) -> MotionResult:
        def judge(feedback: robot_command_pb2.RobotCommandFeedback) -> tuple[bool, str] | None:
            arm = feedback.synchronized_feedback.arm_command_feedback
            if arm.status != STATUS.STATUS_PROCESSING:
                return False, STATUS.Status.Name(arm.status)
            status = arm.named_arm_position_feedback.status
            if status == NAMED.STATUS_COMPLETE:
                return True, "stowed"
            if status == NAMED.STATUS_STALLED_HOLDING_ITEM:
                return False, "stalled (holding something?)"
            return None

        return self._body("stowing the arm", RobotCommandBuilder.arm_stow_command(), judge)

    # -- Robot protocol: gripper ----------------------------------------------------------------
    def _gripper(self, what: str, command: robot_command_pb2.RobotCommand) -> GraspResult:
        def judge(feedback: robot_command_pb2.RobotCommandFeedback) -> tuple[bool, str] | None:
            gripper = feedback.synchronized_feedback.gripper_command_feedback
            if gripper.status != STATUS.STATUS_PROCESSING:
                return False, STATUS.Status.Name(gripper.status)
            status = gripper.claw_gripper_feedback.status
            if status in (CLAW.STATUS_AT_GOAL, CLAW.STATUS_APPLYING_FORCE):
                return True, "applying force" if status == CLAW.STATUS_APPLYING_FORCE else "at goal"
            return None

        _ended, message, _ = self._run(what, command, judge, self.config.gripper_timeout_s)
        manipulator = self._state().manipulator_state
        width = self.config.gripper_open_width_m * manipulator.gripper_open_percentage / 100.0
        width = min(self.config.gripper_open_width_m, max(0.0, width))
        holding = bool(manipulator.is_gripper_holding_item)
        return GraspResult(holding, width, "holding" if holding else message)

    def open_gripper(self) -> GraspResult:
        return self._gripper("opening the gripper", RobotCommandBuilder.claw_gripper_open_command())

    def close_gripper(self) -> GraspResult:
        result = self._gripper(
            "closing the gripper", RobotCommandBuilder.claw_gripper_close_command()
        )
        if not result.holding:
            return GraspResult(False, result.width_m, "closed on nothing")
        return result
