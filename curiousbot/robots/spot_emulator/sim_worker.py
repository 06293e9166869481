"""The simulator thread: one thread owns the MuJoCo world and the `SimRobot`.

MuJoCo's data and its GL context must not be touched from two threads at once, and the
gRPC server answers from a pool of threads. So every use of the simulator is a job run by
this worker: motions (long: base, arm, gripper, body) one after another, and quick jobs
(render an image) in between. The world calls back after every control tick; there the
worker publishes a `SimSnapshot` of the robot's state (read by the state service without
waiting), runs the quick jobs that are waiting, keeps to the speed limit, and stops a
motion that was cancelled (a newer command, a stop, the E-stop) or ran past its end time
by raising out of the `SimRobot` call.
"""

from __future__ import annotations

import enum
import logging
import math
import queue
import threading
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np

from curiousbot.errors import RobotError
from curiousbot.robots.base import Matrix4
from curiousbot.robots.sim import SimRobot
from curiousbot.sim.robot_model import BODY_BODY as BODY
from curiousbot.sim.robot_model import FINGER_JOINTS
from curiousbot.sim.world import SimWorld

log = logging.getLogger(__name__)

T = TypeVar("T")


class MotionInterrupted(Exception):
    """Raised inside a `SimRobot` call to stop it (not an error of the robot)."""


class JobState(enum.Enum):
    QUEUED = "queued"
    RUNNING = "running"
    DONE = "done"  # ran to its end; `outcome` says how it went
    CANCELED = "canceled"  # overridden or stopped before its end
    TIMED_OUT = "timed_out"  # its end time passed
    FAILED = "failed"  # raised an error; `message` says which


@dataclass
class MotionJob:
    """One part of a command (mobility, arm or gripper) for the worker to run.

    `run` gets the robot and returns an outcome the command service reads (a
    `MotionResult`, a `GraspResult`, ...). `end_time_s` is wall-clock time.
    """

    part: str
    run: Callable[[SimRobot], Any]
    end_time_s: float | None = None
    state: JobState = JobState.QUEUED
    outcome: Any = None
    message: str = ""
    cancel: threading.Event = field(default_factory=threading.Event)
    finished: threading.Event = field(default_factory=threading.Event)

    @property
    def active(self) -> bool:
        return self.state in (JobState.QUEUED, JobState.RUNNING)


@dataclass(frozen=True)
class SimSnapshot:
    """The robot's state after a control tick, in the odometry frame (metres, seconds)."""

    wall_time_s: float
    sim_time_s: float
    odom_T_body: Matrix4
    odom_T_gripper: Matrix4
    body_velocity_odom: tuple[float, float, float]  # vx, vy (m/s), yaw rate (rad/s)
    body_height_m: float  # 0 standing, negative when lowered
    gripper_width_m: float


class _HookedWorld(SimWorld):
    """A `SimWorld` that calls `on_step` after every `step` (the control tick)."""

    on_step: Callable[[], None] | None = None

    def step(self, n: int = 1) -> None:
        super().step(n)
        if self.on_step is not None:
            self.on_step()


class SimWorker:
    """Runs the simulator in its own thread; see the module docstring.

    `build(world_factory)` is called in the worker thread and returns the robot; the
    factory makes the world (so the GL context belongs to the worker). `max_speed` caps
    simulated seconds per wall second (None: as fast as the machine allows).
    """

    def __init__(
        self,
        build: Callable[[Callable[..., SimWorld]], SimRobot],
        max_speed: float | None = None,
    ) -> None:
        self._build = build
        self._max_speed = max_speed
        self._quick: queue.Queue[tuple[Callable[[SimRobot], Any], Future[Any]]] = queue.Queue()
        self._motions: deque[MotionJob] = deque()
        self._lock = threading.Lock()
        self._wake = threading.Condition(self._lock)
        self._current: MotionJob | None = None
        self._snapshot: SimSnapshot | None = None
        self._stopping = False
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self._robot: SimRobot | None = None
        self._world: _HookedWorld | None = None
        self._pace_origin: tuple[float, float] | None = None
        self._last_pose: tuple[float, float, float, float] | None = None
        self._thread = threading.Thread(target=self._main, name="spot-emulator-sim", daemon=True)

    # -- life cycle -------------------------------------------------------------------
    def start(self, timeout_s: float = 120.0) -> None:
        """Start the thread and wait until the world is built (errors come through)."""
        self._thread.start()
        if not self._ready.wait(timeout_s):
            raise RobotError(f"the simulator did not start within {timeout_s:.0f} s")
        if self._error is not None:
            raise self._error

    def stop(self) -> None:
        with self._lock:
            self._stopping = True
            for job in self._motions:
                job.state = JobState.CANCELED
                job.finished.set()
            self._motions.clear()
            if self._current is not None:
                self._current.cancel.set()
            self._wake.notify_all()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout=30.0)

    # -- what other threads call ------------------------------------------------------
    def call(self, fn: Callable[[SimRobot], T], timeout_s: float = 60.0) -> T:
        """Run a quick job (no stepping) in the worker and return its result."""
        future: Future[T] = Future()
        with self._lock:
            if self._stopping:
                raise RobotError("the simulator is shutting down")
            self._quick.put((fn, future))
            self._wake.notify_all()
        return future.result(timeout=timeout_s)

    def submit(self, job: MotionJob, *, override_parts: tuple[str, ...] = ()) -> MotionJob:
        """Queue a motion; queued or running motions of `override_parts` are cancelled."""
        with self._lock:
            if self._stopping:
                raise RobotError("the simulator is shutting down")
            self._cancel_locked(override_parts)
            self._motions.append(job)
            self._wake.notify_all()
        return job

    def cancel(self, parts: tuple[str, ...] | None = None) -> None:
        """Cancel queued and running motions of `parts` (all parts if None)."""
        with self._lock:
            self._cancel_locked(parts)

    def idle(self) -> bool:
        with self._lock:
            return self._current is None and not self._motions

    def snapshot(self) -> SimSnapshot:
        with self._lock:
            if self._snapshot is None:
                raise RobotError("the simulator has not started")
            return self._snapshot

    # -- inside the worker --------------------------------------------------------------
    def _cancel_locked(self, parts: tuple[str, ...] | None) -> None:
        keep: deque[MotionJob] = deque()
        for job in self._motions:
            if parts is None or job.part in parts:
                job.state = JobState.CANCELED
                job.finished.set()
            else:
                keep.append(job)
        self._motions = keep
        current = self._current
        if current is not None and (parts is None or current.part in parts):
            current.cancel.set()

    def _main(self) -> None:
        try:

            def world_factory(*args: Any, **kwargs: Any) -> SimWorld:
                world = _HookedWorld.from_scene(*args, **kwargs)
                assert isinstance(world, _HookedWorld)
                self._world = world
                return world

            self._robot = self._build(world_factory)
            if self._world is None:
                raise RobotError("the emulator's robot factory must build its world")
            self._publish()
            self._world.on_step = self._on_tick
        except BaseException as exc:  # reported to start()
            self._error = exc
            self._ready.set()
            return
        self._ready.set()
        try:
            while True:
                with self._lock:
                    while not self._stopping and self._quick.empty() and not self._motions:
                        self._wake.wait(timeout=0.5)
                    if self._stopping:
                        break
                    job = self._motions.popleft() if self._motions else None
                    if job is not None:
                        self._current = job
                        job.state = JobState.RUNNING
                self._run_quick_jobs()
                if job is not None:
                    self._run_motion(job)
        finally:
            self._fail_waiting_quick_jobs()
            if self._world is not None:
                self._world.on_step = None
                self._world.close()

    def _run_motion(self, job: MotionJob) -> None:
        assert self._robot is not None
        self._pace_origin = None
        try:
            if job.cancel.is_set():
                raise MotionInterrupted
            job.outcome = job.run(self._robot)
            state, message = JobState.DONE, ""
        except MotionInterrupted:
            timed_out = job.end_time_s is not None and time.time() > job.end_time_s
            state = (
                JobState.TIMED_OUT if timed_out and not job.cancel.is_set() else (JobState.CANCELED)
            )
            message = "end time passed" if state is JobState.TIMED_OUT else "cancelled"
        except Exception as exc:
            log.exception("emulated %s command failed", job.part)
            state, message = JobState.FAILED, f"{type(exc).__name__}: {exc}"
        self._publish()
        with self._lock:
            job.state, job.message = state, message
            self._current = None
            job.finished.set()

    def _on_tick(self) -> None:
        """After each control tick: publish, serve quick jobs, pace, honour cancels."""
        self._publish()
        self._run_quick_jobs()
        self._pace()
        job = self._current
        if job is None:
            return
        if job.cancel.is_set() or self._stopping:
            raise MotionInterrupted
        if job.end_time_s is not None and time.time() > job.end_time_s:
            raise MotionInterrupted

    def _pace(self) -> None:
        if not self._max_speed or self._world is None:
            return
        now, sim = time.monotonic(), self._world.time_s
        if self._pace_origin is None:
            self._pace_origin = (now, sim)
            return
        wall0, sim0 = self._pace_origin
        ahead_s = (sim - sim0) / self._max_speed - (now - wall0)
        if ahead_s > 0:
            time.sleep(ahead_s)

    def _run_quick_jobs(self) -> None:
        assert self._robot is not None
        while True:
            try:
                fn, future = self._quick.get_nowait()
            except queue.Empty:
                return
            if not future.set_running_or_notify_cancel():
                continue
            try:
                future.set_result(fn(self._robot))
            except BaseException as exc:  # handed to the caller
                future.set_exception(exc)

    def _fail_waiting_quick_jobs(self) -> None:
        while True:
            try:
                _, future = self._quick.get_nowait()
            except queue.Empty:
                return
            if future.set_running_or_notify_cancel():
                future.set_exception(RobotError("the simulator is shutting down"))

    def _publish(self) -> None:
        robot, world = self._robot, self._world
        if robot is None or world is None:
            return
        odom = robot.odometry()
        odom_T_body = body_in_odom(robot)
        sim_time = world.time_s
        velocity = (0.0, 0.0, 0.0)
        if self._last_pose is not None:
            t0, x0, y0, yaw0 = self._last_pose
            dt = sim_time - t0
            if dt > 0:
                dyaw = math.remainder(odom.yaw - yaw0, math.tau)
                velocity = ((odom.x - x0) / dt, (odom.y - y0) / dt, dyaw / dt)
        self._last_pose = (sim_time, odom.x, odom.y, odom.yaw)
        snapshot = SimSnapshot(
            wall_time_s=time.time(),
            sim_time_s=sim_time,
            odom_T_body=odom_T_body,
            odom_T_gripper=robot.gripper_pose(),
            body_velocity_odom=velocity,
            body_height_m=robot.body_height_m,
            gripper_width_m=_gripper_width(robot),
        )
        with self._lock:
            self._snapshot = snapshot


def body_in_odom(robot: SimRobot) -> Matrix4:
    """odom_T_body: the body's true pose seen through the robot's drifting odometry."""
    world_T_odom = robot.true_base_pose().matrix() @ np.linalg.inv(robot.odometry().matrix())
    return np.linalg.inv(world_T_odom) @ robot.world.body_pose(BODY)


def _gripper_width(robot: SimRobot) -> float:
    """The finger gap (the sim robot reports it only with grasp results)."""
    data, model = robot.world.data, robot.world.model
    return 2.0 * float(data.qpos[model.joint(FINGER_JOINTS[0]).qposadr[0]])
