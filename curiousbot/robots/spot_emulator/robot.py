"""`EmulatedSpot`: the robot behind the services (power, E-stop, lease, commands, gripper).

The services are thin translators of messages; what a command may do and what it does
is decided here, with the SDK's own status codes: no valid lease, `LeaseUseResult`
says why; motors off, `STATUS_NOT_POWERED_ON`; E-stop engaged, power-on answers
`STATUS_ESTOPPED`. The E-stop cuts the motors the moment it engages: every motion is
cancelled and the body comes down, as a real Spot collapses onto its belly.
"""

from __future__ import annotations

import enum
import itertools
import logging
import threading
import time
from typing import Any

from bosdyn.api import lease_pb2, power_pb2, robot_command_pb2

from curiousbot.robots.base import GraspResult, MotionResult
from curiousbot.robots.sim import SimRobot
from curiousbot.robots.spot_emulator import commands
from curiousbot.robots.spot_emulator.commands import (
    ARM,
    FULL_BODY,
    GRIPPER,
    MOBILITY,
    CommandRecord,
    CommandRejected,
    PartCommand,
)
from curiousbot.robots.spot_emulator.estop import EstopKeeper
from curiousbot.robots.spot_emulator.lease import LeaseKeeper
from curiousbot.robots.spot_emulator.sim_worker import MotionJob, SimWorker

log = logging.getLogger(__name__)
RESPONSE = robot_command_pb2.RobotCommandResponse


class Power(enum.Enum):
    OFF = "off"
    POWERING_ON = "powering_on"
    ON = "on"


class EmulatedSpot:
    """Power, E-stop, lease and command state around the sim worker; thread-safe."""

    def __init__(
        self, worker: SimWorker, lease_stale_s: float, power_on_s: float, has_arm: bool = True
    ) -> None:
        self.worker = worker
        self.has_arm = has_arm
        self.lease = LeaseKeeper(lease_stale_s)
        self.estop = EstopKeeper(on_engaged=self._estop_engaged)
        self._power_on_s = power_on_s
        self._lock = threading.RLock()
        self._power = Power.OFF
        self._power_ready_s = 0.0
        self._power_commands: dict[int, int] = {}  # id -> PowerCommandStatus
        self._power_ids = itertools.count(1)
        self._command_ids = itertools.count(1)
        self._commands: dict[int, CommandRecord] = {}
        self._holding = False
        self._stowed = True

    def close(self) -> None:
        self.estop.close()

    # -- power ---------------------------------------------------------------------------
    def power_state(self) -> Power:
        with self._lock:
            if self._power is Power.POWERING_ON and time.monotonic() >= self._power_ready_s:
                self._power = Power.ON
            return self._power

    def motors_on(self) -> bool:
        return self.power_state() is Power.ON

    def power_command(self, request: int, lease: lease_pb2.Lease) -> tuple[int, int, Any]:
        """(PowerCommandStatus, command id, LeaseUseResult) for a power request."""
        use = self.lease.use(lease)
        if use.status != lease_pb2.LeaseUseResult.STATUS_OK:
            return power_pb2.STATUS_UNKNOWN, 0, use
        request_type = power_pb2.PowerCommandRequest
        with self._lock:
            command_id = next(self._power_ids)
            if request in (request_type.REQUEST_ON_MOTORS, request_type.REQUEST_ON):
                reason = self.estop.engaged()
                if reason:
                    log.warning("refused power-on: %s", reason)
                    status = power_pb2.STATUS_ESTOPPED
                elif self.power_state() is Power.OFF:
                    self._power = Power.POWERING_ON
                    self._power_ready_s = time.monotonic() + self._power_on_s
                    status = power_pb2.STATUS_IN_PROGRESS
                else:
                    status = power_pb2.STATUS_IN_PROGRESS
            elif request in (request_type.REQUEST_OFF_MOTORS, request_type.REQUEST_OFF):
                self.cut_power("power-off request")
                status = power_pb2.STATUS_SUCCESS
            else:
                status = power_pb2.STATUS_INTERNAL_ERROR
                log.warning("unsupported power request %s", request_type.Request.Name(request))
            self._power_commands[command_id] = status
        return status, command_id, use

    def power_feedback(self, command_id: int) -> int:
        with self._lock:
            status = self._power_commands.get(command_id)
            if status is None:
                return power_pb2.STATUS_INTERNAL_ERROR
            if status == power_pb2.STATUS_IN_PROGRESS:
                if self.estop.engaged():
                    status = power_pb2.STATUS_ESTOPPED
                elif self.power_state() is Power.ON:
                    status = power_pb2.STATUS_SUCCESS
                elif self.power_state() is Power.OFF:
                    status = power_pb2.STATUS_OVERRIDDEN
                self._power_commands[command_id] = status
            return status

    def cut_power(self, reason: str) -> None:
        """Motors off now: every motion stops and the body sinks to the ground."""
        with self._lock:
            was = self._power
            self._power = Power.OFF
        self.worker.cancel()
        if was is not Power.OFF:
            log.info("motors off (%s)", reason)
            self.worker.submit(MotionJob(MOBILITY, lambda robot: robot.sit()))

    def _estop_engaged(self, reason: str) -> None:
        if self.power_state() is not Power.OFF:
            self.cut_power(f"E-stop: {reason}")

    # -- commands ------------------------------------------------------------------------
    def command(
        self, command: robot_command_pb2.RobotCommand, lease: lease_pb2.Lease
    ) -> tuple[int, str, int, Any]:
        """(RobotCommandResponse status, message, command id, LeaseUseResult)."""
        use = self.lease.use(lease)
        if use.status != lease_pb2.LeaseUseResult.STATUS_OK:
            return RESPONSE.STATUS_UNKNOWN, "lease refused", 0, use
        which = command.WhichOneof("command")
        if which is None:
            return RESPONSE.STATUS_INVALID_REQUEST, "empty command", 0, use
        is_safe_power_off = (
            which == "full_body_command"
            and command.full_body_command.WhichOneof("command") == "safe_power_off_request"
        )
        if not self.motors_on() and not is_safe_power_off:
            reason = self.estop.engaged()
            why = f"motors are off (E-stop: {reason})" if reason else "motors are off"
            return RESPONSE.STATUS_NOT_POWERED_ON, why, 0, use
        try:
            with self._lock:
                record = CommandRecord(next(self._command_ids))
                if which == "full_body_command":
                    self._full_body(command.full_body_command, record)
                else:
                    self._synchronized(command.synchronized_command, record)
                self._commands[record.command_id] = record
        except CommandRejected as rejected:
            return rejected.status, rejected.message, 0, use
        return RESPONSE.STATUS_OK, "", record.command_id, use

    def _full_body(self, request: Any, record: CommandRecord) -> None:
        which = request.WhichOneof("command")
        if which == "stop_request":
            self.worker.cancel()
            job = MotionJob(FULL_BODY, lambda robot: MotionResult(True, "stopped"))
            kind = "stop"
        elif which == "safe_power_off_request":
            self.worker.cancel()

            def sit_then_off(robot: SimRobot) -> MotionResult:
                result = robot.sit() if not commands.sitting(robot) else MotionResult(True)
                with self._lock:
                    self._power = Power.OFF
                log.info("motors off (safe power off)")
                return result

            job = MotionJob(FULL_BODY, sit_then_off)
            kind = "safe_power_off"
        else:
            raise CommandRejected(
                RESPONSE.STATUS_UNSUPPORTED,
                f"the emulator does not support full-body {which}; it supports stop_request "
                "and safe_power_off_request",
            )
        self.worker.submit(job)
        record.parts.append(PartCommand(FULL_BODY, kind, job))

    def _synchronized(self, request: Any, record: CommandRecord) -> None:
        snapshot = self.worker.snapshot()
        now_s = time.time()
        planned: list[tuple[str, str, MotionJob]] = []
        if request.HasField("mobility_command"):
            kind, run, end_s = commands.mobility_job(
                request.mobility_command, snapshot.odom_T_body, now_s
            )
            planned.append((MOBILITY, kind, MotionJob(MOBILITY, run, end_s)))
        if not self.has_arm and (
            request.HasField("arm_command") or request.HasField("gripper_command")
        ):
            raise CommandRejected(RESPONSE.STATUS_UNSUPPORTED, "this robot has no arm")
        if request.HasField("arm_command"):
            kind, run = commands.arm_job(request.arm_command, snapshot.odom_T_body)
            stows = commands.stows(request.arm_command)
            planned.append((ARM, kind, MotionJob(ARM, self._track_arm(stows, run))))
        if request.HasField("gripper_command"):
            kind, run = commands.gripper_job(request.gripper_command)
            planned.append((GRIPPER, kind, MotionJob(GRIPPER, self._track_grasp(run))))
        if not planned:
            raise CommandRejected(RESPONSE.STATUS_INVALID_REQUEST, "empty synchronized command")
        for part, kind, job in planned:
            if kind in ("stop", "arm_stop"):
                self.worker.cancel((part,))
            self.worker.submit(job, override_parts=(part, FULL_BODY))
            record.parts.append(PartCommand(part, kind, job))

    def _track_grasp(self, run: Any) -> Any:
        def tracked(robot: SimRobot) -> Any:
            result = run(robot)
            if isinstance(result, GraspResult):
                with self._lock:
                    self._holding = result.holding
            return result

        return tracked

    def _track_arm(self, stows: bool, run: Any) -> Any:
        def tracked(robot: SimRobot) -> Any:
            with self._lock:
                self._stowed = False
            result = run(robot)
            if stows and isinstance(result, MotionResult) and result.success:
                with self._lock:
                    self._stowed = True
            return result

        return tracked

    def feedback(self, command_id: int) -> robot_command_pb2.RobotCommandFeedback | None:
        with self._lock:
            record = self._commands.get(command_id)
        return None if record is None else commands.feedback(record)

    # -- state the robot-state service reports -----------------------------------------
    def holding(self) -> bool:
        with self._lock:
            return self._holding

    def stowed(self) -> bool:
        with self._lock:
            return self._stowed

    def moving(self) -> bool:
        return not self.worker.idle()
