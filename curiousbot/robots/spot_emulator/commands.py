"""Robot commands: what each Spot command does on the sim robot, and its feedback.

A `RobotCommand` becomes one `MotionJob` per part it commands (mobility, arm, gripper;
a full-body command is its own part and stops the others). Each part keeps its
request kind, so feedback can be written the way the SDK's helpers read it
(`blocking_stand`, `block_for_trajectory_cmd`, `block_until_arm_arrives`): the part's
`status` stays `STATUS_PROCESSING` while the command is current, and the kind's own
status says where it is.

The sim robot runs one motion at a time, so the parts of one command run one after the
other (mobility, arm, gripper) where Spot would run them together, and a command for
one part waits for a running motion of another part to end. A newer command for the
same part cancels the older one (`STATUS_COMMAND_OVERRIDDEN`), as on Spot.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from bosdyn.api import (
    arm_command_pb2,
    basic_command_pb2,
    gripper_command_pb2,
    robot_command_pb2,
    synchronized_command_pb2,
)
from bosdyn.client.frame_helpers import (
    BODY_FRAME_NAME,
    GRAV_ALIGNED_BODY_FRAME_NAME,
    ODOM_FRAME_NAME,
    VISION_FRAME_NAME,
)

from curiousbot.robots.base import GraspResult, Matrix4, MotionResult, SE2Pose
from curiousbot.robots.sim import SimRobot
from curiousbot.robots.spot.frames import hand_T_gripper, matrix_from_proto
from curiousbot.robots.spot_emulator.sim_worker import JobState, MotionJob
from curiousbot.sim.robot_model import SIT_DROP_M

MOBILITY, ARM, GRIPPER, FULL_BODY = "mobility", "arm", "gripper", "full_body"
SYNCHRONIZED_PARTS = (MOBILITY, ARM, GRIPPER)
FRAMES = (ODOM_FRAME_NAME, VISION_FRAME_NAME, BODY_FRAME_NAME, GRAV_ALIGNED_BODY_FRAME_NAME)
CLAW_OPEN_RAD = -1.5708  # the SDK's claw angle when fully open (0 = closed)
CLOSED_FRACTION = 0.05  # open fractions below this close the gripper (grasp)
ARM_TIMEOUT_S = 10.0
STATUS = basic_command_pb2.RobotCommandFeedbackStatus
SE2 = basic_command_pb2.SE2TrajectoryCommand.Feedback
CARTESIAN = arm_command_pb2.ArmCartesianCommand.Feedback
NAMED = arm_command_pb2.NamedArmPositionsCommand
CLAW = gripper_command_pb2.ClawGripperCommand.Feedback


class CommandRejected(Exception):
    """A command the robot refuses; `status` is a `RobotCommandResponse.Status`."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status
        self.message = message


@dataclass
class PartCommand:
    """One part of a command: its request kind (e.g. "se2_trajectory") and its job."""

    part: str
    kind: str
    job: MotionJob


@dataclass
class CommandRecord:
    command_id: int
    parts: list[PartCommand] = field(default_factory=list)


def sitting(robot: SimRobot) -> bool:
    return robot.body_height_m < -SIT_DROP_M / 2.0


def _stand_if_sitting(robot: SimRobot) -> None:
    if sitting(robot):
        robot.stand()


def _frame_in_odom(frame_name: str, odom_T_body: Matrix4) -> Matrix4:
    if frame_name in (ODOM_FRAME_NAME, VISION_FRAME_NAME):
        return np.eye(4)
    if frame_name == BODY_FRAME_NAME:
        return odom_T_body
    if frame_name == GRAV_ALIGNED_BODY_FRAME_NAME:
        yaw = math.atan2(odom_T_body[1, 0], odom_T_body[0, 0])
        flat = SE2Pose(float(odom_T_body[0, 3]), float(odom_T_body[1, 3]), yaw).matrix()
        flat[2, 3] = odom_T_body[2, 3]
        return flat
    raise CommandRejected(
        robot_command_pb2.RobotCommandResponse.STATUS_UNKNOWN_FRAME,
        f"unknown frame {frame_name!r}; valid: {', '.join(FRAMES)}",
    )


def _seconds(duration: Any) -> float:
    return float(duration.seconds) + float(duration.nanos) * 1e-9


def _timestamp_s(stamp: Any) -> float:
    return float(stamp.seconds) + float(stamp.nanos) * 1e-9


# -- building jobs from requests -----------------------------------------------------------
def mobility_job(
    request: Any, odom_T_body: Matrix4, now_s: float
) -> tuple[str, Callable[[SimRobot], Any], float | None]:
    """(kind, run, end time) for a `MobilityCommand.Request`."""
    which = request.WhichOneof("command")
    if which == "se2_trajectory_request":
        trajectory = request.se2_trajectory_request
        if not trajectory.HasField("end_time"):
            raise CommandRejected(
                robot_command_pb2.RobotCommandResponse.STATUS_INVALID_REQUEST,
                "an SE2 trajectory needs an end_time (robot_command(..., end_time_secs=...))",
            )
        end_s = _timestamp_s(trajectory.end_time)
        if end_s <= now_s:
            raise CommandRejected(
                robot_command_pb2.RobotCommandResponse.STATUS_EXPIRED,
                f"the trajectory's end time is {now_s - end_s:.2f} s in the past",
            )
        if not trajectory.trajectory.points:
            raise CommandRejected(
                robot_command_pb2.RobotCommandResponse.STATUS_INVALID_REQUEST,
                "the SE2 trajectory has no points",
            )
        frame = _frame_in_odom(trajectory.se2_frame_name, odom_T_body)
        last = trajectory.trajectory.points[-1].pose
        goal_in_frame = SE2Pose(last.position.x, last.position.y, last.angle).matrix()
        goal = SE2Pose.from_matrix(frame @ goal_in_frame)

        def walk(robot: SimRobot) -> MotionResult:
            _stand_if_sitting(robot)
            return robot.move_base(goal, timeout_s=max(0.1, end_s - time.time()))

        return "se2_trajectory", walk, end_s
    if which == "stand_request":

        def stand(robot: SimRobot) -> MotionResult:
            return robot.stand() if sitting(robot) else MotionResult(True, "standing")

        return "stand", stand, None
    if which == "sit_request":
        return "sit", lambda robot: robot.sit(), None
    if which == "stop_request":
        return "stop", lambda robot: MotionResult(True, "stopped"), None
    raise CommandRejected(
        robot_command_pb2.RobotCommandResponse.STATUS_UNSUPPORTED,
        f"the emulator does not support mobility {which}; it supports se2_trajectory_request, "
        "stand_request, sit_request, stop_request",
    )


def arm_job(request: Any, odom_T_body: Matrix4) -> tuple[str, Callable[[SimRobot], Any]]:
    """(kind, run) for an `ArmCommand.Request`."""
    which = request.WhichOneof("command")
    if which == "arm_cartesian_command":
        cartesian = request.arm_cartesian_command
        points = cartesian.pose_trajectory_in_task.points
        if not points:
            raise CommandRejected(
                robot_command_pb2.RobotCommandResponse.STATUS_INVALID_REQUEST,
                "the arm Cartesian command has no trajectory points",
            )
        odom_T_root = _frame_in_odom(cartesian.root_frame_name, odom_T_body)
        root_T_task = (
            matrix_from_proto(cartesian.root_tform_task)
            if cartesian.HasField("root_tform_task")
            else np.eye(4)
        )
        hand_T_tool = (
            matrix_from_proto(cartesian.wrist_tform_tool)
            if cartesian.HasField("wrist_tform_tool")
            else np.eye(4)
        )
        task_T_tool = matrix_from_proto(points[-1].pose)
        odom_T_hand = odom_T_root @ root_T_task @ task_T_tool @ np.linalg.inv(hand_T_tool)
        odom_T_gripper = odom_T_hand @ hand_T_gripper()
        timeout_s = max(ARM_TIMEOUT_S, _seconds(points[-1].time_since_reference) + 5.0)

        def reach(robot: SimRobot) -> MotionResult:
            return robot.move_arm(odom_T_gripper, timeout_s=timeout_s)

        return "arm_cartesian", reach
    if which == "named_arm_position_command":
        position = request.named_arm_position_command.position
        if position == NAMED.POSITIONS_STOW:
            return "named_arm_position", lambda robot: robot.stow_arm()
        if position in (NAMED.POSITIONS_READY, NAMED.POSITIONS_CARRY):
            return "named_arm_position", lambda robot: robot.ready_arm()
        raise CommandRejected(
            robot_command_pb2.RobotCommandResponse.STATUS_UNSUPPORTED,
            f"named arm position {NAMED.Positions.Name(position)} is not supported",
        )
    if which == "arm_stop_command":
        return "arm_stop", lambda robot: MotionResult(True, "stopped")
    raise CommandRejected(
        robot_command_pb2.RobotCommandResponse.STATUS_UNSUPPORTED,
        f"the emulator does not support arm {which}; it supports arm_cartesian_command, "
        "named_arm_position_command, arm_stop_command",
    )


def stows(request: Any) -> bool:
    """Whether an `ArmCommand.Request` folds the arm to its stow pose."""
    return (
        request.WhichOneof("command") == "named_arm_position_command"
        and request.named_arm_position_command.position == NAMED.POSITIONS_STOW
    )


def gripper_job(request: Any) -> tuple[str, Callable[[SimRobot], Any]]:
    """(kind, run) for a `GripperCommand.Request` (claw: 0 closed, -1.5708 rad open)."""
    if request.WhichOneof("command") != "claw_gripper_command":
        raise CommandRejected(
            robot_command_pb2.RobotCommandResponse.STATUS_UNSUPPORTED,
            "the emulator supports claw_gripper_command only",
        )
    points = request.claw_gripper_command.trajectory.points
    if not points:
        raise CommandRejected(
            robot_command_pb2.RobotCommandResponse.STATUS_INVALID_REQUEST,
            "the claw gripper command has no trajectory points",
        )
    fraction = min(1.0, max(0.0, points[-1].point / CLAW_OPEN_RAD))
    if fraction < CLOSED_FRACTION:
        return "claw_gripper", lambda robot: robot.close_gripper()
    return "claw_gripper", lambda robot: robot.open_gripper()


# -- feedback ----------------------------------------------------------------------------
def _part_status(job: MotionJob) -> int:
    if job.state is JobState.CANCELED:
        return STATUS.STATUS_COMMAND_OVERRIDDEN
    if job.state is JobState.TIMED_OUT:
        return STATUS.STATUS_COMMAND_TIMED_OUT
    if job.state is JobState.FAILED:
        return STATUS.STATUS_COMMAND_OVERRIDDEN
    return STATUS.STATUS_PROCESSING


def _succeeded(job: MotionJob) -> bool:
    outcome = job.outcome
    return job.state is JobState.DONE and isinstance(outcome, MotionResult) and outcome.success


def _mobility_feedback(part: PartCommand, out: Any) -> None:
    job = part.job
    out.status = _part_status(job)
    done = job.state is JobState.DONE
    if part.kind == "se2_trajectory":
        feedback = out.se2_trajectory_feedback
        if not done:
            feedback.status = SE2.STATUS_IN_PROGRESS
            feedback.body_movement_status = SE2.BODY_STATUS_MOVING
            feedback.final_goal_status = SE2.FINAL_GOAL_STATUS_IN_PROGRESS
        else:
            feedback.status = SE2.STATUS_STOPPED
            feedback.body_movement_status = SE2.BODY_STATUS_SETTLED
            feedback.final_goal_status = (
                SE2.FINAL_GOAL_STATUS_ACHIEVABLE
                if _succeeded(job)
                else SE2.FINAL_GOAL_STATUS_BLOCKED
            )
    elif part.kind == "stand":
        stand = basic_command_pb2.StandCommand.Feedback
        out.stand_feedback.status = stand.STATUS_IS_STANDING if done else stand.STATUS_IN_PROGRESS
        out.stand_feedback.standing_state = stand.STANDING_CONTROLLED
    elif part.kind == "sit":
        sit = basic_command_pb2.SitCommand.Feedback
        out.sit_feedback.status = sit.STATUS_IS_SITTING if done else sit.STATUS_IN_PROGRESS
    elif part.kind == "stop":
        out.stop_feedback.SetInParent()


def _arm_feedback(part: PartCommand, out: Any) -> None:
    job = part.job
    out.status = _part_status(job)
    done = job.state is JobState.DONE
    if part.kind == "arm_cartesian":
        feedback = out.arm_cartesian_feedback
        if job.state in (JobState.CANCELED, JobState.TIMED_OUT, JobState.FAILED):
            feedback.status = CARTESIAN.STATUS_TRAJECTORY_CANCELLED
        elif not done:
            feedback.status = CARTESIAN.STATUS_IN_PROGRESS
        else:
            feedback.status = (
                CARTESIAN.STATUS_TRAJECTORY_COMPLETE
                if _succeeded(job)
                else CARTESIAN.STATUS_TRAJECTORY_STALLED
            )
            if isinstance(job.outcome, MotionResult):
                feedback.measured_pos_distance_to_goal = job.outcome.position_error_m
    elif part.kind == "named_arm_position":
        feedback = out.named_arm_position_feedback
        if not done:
            feedback.status = NAMED.Feedback.STATUS_IN_PROGRESS
        else:
            feedback.status = (
                NAMED.Feedback.STATUS_COMPLETE
                if _succeeded(job)
                else NAMED.Feedback.STATUS_STALLED_HOLDING_ITEM
            )
    elif part.kind == "arm_stop":
        out.arm_stop_feedback.SetInParent()


def _gripper_feedback(part: PartCommand, out: Any) -> None:
    job = part.job
    out.status = _part_status(job)
    feedback = out.claw_gripper_feedback
    if job.state is not JobState.DONE:
        feedback.status = CLAW.STATUS_IN_PROGRESS
    elif isinstance(job.outcome, GraspResult) and job.outcome.holding:
        feedback.status = CLAW.STATUS_APPLYING_FORCE
    else:
        feedback.status = CLAW.STATUS_AT_GOAL


def _full_body_feedback(part: PartCommand, out: Any) -> None:
    job = part.job
    out.status = _part_status(job)
    if part.kind == "safe_power_off":
        off = basic_command_pb2.SafePowerOffCommand.Feedback
        done = job.state is JobState.DONE
        out.safe_power_off_feedback.status = (
            off.STATUS_POWERED_OFF if done else (off.STATUS_IN_PROGRESS)
        )
    elif part.kind == "stop":
        out.stop_feedback.SetInParent()


def feedback(record: CommandRecord) -> robot_command_pb2.RobotCommandFeedback:
    """The feedback message of a command, from the state of its jobs."""
    message = robot_command_pb2.RobotCommandFeedback()
    synchronized: synchronized_command_pb2.SynchronizedCommand.Feedback | None = None
    for part in record.parts:
        if part.part == FULL_BODY:
            _full_body_feedback(part, message.full_body_feedback)
            continue
        synchronized = message.synchronized_feedback
        if part.part == MOBILITY:
            _mobility_feedback(part, synchronized.mobility_command_feedback)
        elif part.part == ARM:
            _arm_feedback(part, synchronized.arm_command_feedback)
        else:
            _gripper_feedback(part, synchronized.gripper_command_feedback)
    return message
