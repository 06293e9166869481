"""`SimRobot`: the `Robot` protocol on the MuJoCo world, physics all the way.

Every command becomes actuator setpoints that move at bounded speed while the world steps:
the base and body-height servos track a rate-limited setpoint, the arm follows a Cartesian
path solved by mink IK into joint setpoints, the gripper closes until its pads stop. So
motions push, get blocked and take time as a real robot's would.

Frames. Commands and reports are in the odometry frame, which equals the world frame at
the start and then drifts (`OdometryConfig`). The robot converts a commanded pose to the
true world with its current drift (world_T_odom = world_T_base_true * inv(odom_T_base)),
just as a real robot servoes in its own odometry frame.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field
from scipy.spatial.transform import Rotation, Slerp

from curiousbot.errors import RobotError
from curiousbot.geometry import finite_pose
from curiousbot.robots.base import Frame, GraspResult, Matrix4, MotionResult, SE2Pose
from curiousbot.robots.sim.arm_ik import ArmIK, ArmIKConfig
from curiousbot.robots.sim.depth_noise import DepthNoiseConfig, apply_depth_noise
from curiousbot.robots.sim.grasp import GraspWelds
from curiousbot.robots.sim.odometry import (
    OdometryConfig,
    OdometryDrift,
    compose,
    inverse,
    wrap_angle,
)
from curiousbot.robots.sim.truth import SimTruth
from curiousbot.sim.contacts import ContactClass, ContactMonitor, RobotPart
from curiousbot.sim.reveal_state import RevealTracker
from curiousbot.sim.robot_model import (
    ARM_JOINTS,
    ARM_READY_Q,
    ARM_STOW_Q,
    BASE_BODY,
    BASE_JOINTS,
    BODY_BODY,
    BODY_HEIGHT_JOINT,
    FINGER_JOINTS,
    FINGER_MAX_M,
    FRONT_CAMERA,
    HAND_CAMERA,
    SIT_DROP_M,
    TCP_SITE,
    actuator_name,
)
from curiousbot.sim.world import SimWorld

log = logging.getLogger(__name__)

CAMERAS = {"front": FRONT_CAMERA, "hand": HAND_CAMERA}


class ControlConfig(BaseModel):
    """Speeds, tolerances and timing of the simulated controllers (SI units)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    control_dt_s: float = Field(0.01, gt=0.0)  # one control tick (several physics steps)
    # Spot walks up to 1.6 m/s and turns about 1.5 rad/s. The base servo's damping against
    # its force limit leaves about 0.65 m/s (docs/robot.md): 0.5 keeps headroom for pushes.
    base_speed_mps: float = Field(0.5, gt=0.0)
    base_yaw_rate_rps: float = Field(1.5, gt=0.0)
    base_tolerance_m: float = Field(0.03, gt=0.0)
    base_yaw_tolerance_rad: float = Field(0.04, gt=0.0)
    # A base that trails its setpoint by more than this much travel time (at the speeds
    # above), or has stood still (below the still speeds) this long short of its goal,
    # while the body or legs press on something fixed is blocked: it stops, as a real
    # robot's collision avoidance would. Driving freely it trails by about 0.15 s, and a
    # free base 3 cm from its goal still moves at about 0.2 m/s.
    base_blocked_s: float = Field(0.25, gt=0.0)
    # ... and this long, whatever it presses on (a pushed chair jammed against a wall, an
    # arm holding a door), it has stalled.
    base_stall_s: float = Field(1.0, gt=0.0)
    base_still_mps: float = Field(0.02, gt=0.0)
    base_still_rps: float = Field(0.02, gt=0.0)
    body_speed_mps: float = Field(0.25, gt=0.0)
    arm_speed_mps: float = Field(0.3, gt=0.0)  # gripper speed along Cartesian paths
    arm_joint_speed_rps: float = Field(1.2, gt=0.0)
    arm_waypoint_m: float = Field(0.02, gt=0.0)  # Cartesian path resolution
    arm_waypoint_rad: float = Field(0.1, gt=0.0)
    arm_tolerance_m: float = Field(0.02, gt=0.0)  # reached if the gripper is this close
    arm_orientation_tolerance_rad: float = Field(0.1, gt=0.0)
    settle_s: float = Field(0.4, ge=0.0)  # extra time for servos to converge after a path
    gripper_time_s: float = Field(0.8, gt=0.0)
    grasp_min_width_m: float = Field(0.003, ge=0.0)  # narrower = closed on nothing


class SimRobotConfig(BaseModel):
    """Everything `SimRobot` needs; defaults model Spot with a D455 front camera."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    width: int = Field(640, ge=16, le=1920)
    height: int = Field(480, ge=16, le=1080)
    hand_camera: bool = True
    depth_noise: DepthNoiseConfig = DepthNoiseConfig()
    odometry: OdometryConfig = OdometryConfig()
    control: ControlConfig = ControlConfig()
    ik: ArmIKConfig = ArmIKConfig()

    @classmethod
    def noiseless(cls, **overrides: object) -> SimRobotConfig:
        """Depth noise and odometry drift off (deterministic tests)."""
        return cls(
            depth_noise=DepthNoiseConfig(enabled=False),
            odometry=OdometryConfig(enabled=False),
            **overrides,
        )


def _pose(data_xpos: NDArray[np.float64], data_xmat: NDArray[np.float64]) -> Matrix4:
    pose = np.eye(4)
    pose[:3, :3] = np.asarray(data_xmat).reshape(3, 3)
    pose[:3, 3] = data_xpos
    return pose


def _rotation_angle(rotation: NDArray[np.float64]) -> float:
    cos = (np.trace(rotation) - 1.0) / 2.0
    return float(math.acos(min(1.0, max(-1.0, cos))))


class SimRobot:
    """The simulated mobile manipulator behind the `Robot` protocol.

    Sim-only extras (for tests and evaluation, never for the robot-agnostic code):
    `world`, `true_base_pose()`, `held_body()`, `contacts` (a `ContactMonitor`), `reveals`
    (a `RevealTracker`), `on_observe` (callbacks given the camera name on every `observe`)
    and `checkpoint()` / `restore()`.
    """

    def __init__(
        self,
        world: SimWorld,
        config: SimRobotConfig | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        self.world = world
        self.config = config or SimRobotConfig()
        self._rng = rng if rng is not None else np.random.default_rng(0)
        model = world.model
        self._model = model
        try:
            self._base_id = model.body(BASE_BODY).id
        except KeyError:
            raise RobotError(
                f"the world has no robot (no body {BASE_BODY!r}); build it with add_robot"
            ) from None
        self._body_id = model.body(BODY_BODY).id
        self._tcp_id = model.site(TCP_SITE).id
        self._steps_per_tick = max(1, round(self.config.control.control_dt_s / model.opt.timestep))
        self._dt = self._steps_per_tick * model.opt.timestep

        def qadr(names: tuple[str, ...]) -> NDArray[np.int64]:
            return np.array([model.joint(n).qposadr[0] for n in names])

        def dadr(names: tuple[str, ...]) -> NDArray[np.int64]:
            return np.array([model.joint(n).dofadr[0] for n in names])

        def act(names: tuple[str, ...]) -> NDArray[np.int64]:
            return np.array([model.actuator(actuator_name(n)).id for n in names])

        self._base_q, self._base_v, self._base_act = (
            qadr(BASE_JOINTS),
            dadr(BASE_JOINTS),
            act(BASE_JOINTS),
        )
        self._height_q = qadr((BODY_HEIGHT_JOINT,))[0]
        self._height_v = dadr((BODY_HEIGHT_JOINT,))[0]
        self._height_act = act((BODY_HEIGHT_JOINT,))[0]
        self._arm_q, self._arm_v, self._arm_act = (
            qadr(ARM_JOINTS),
            dadr(ARM_JOINTS),
            act(ARM_JOINTS),
        )
        self._arm_range = model.jnt_range[[model.joint(n).id for n in ARM_JOINTS]]
        self._finger_q = qadr(FINGER_JOINTS[:1])[0]
        self._finger_v = dadr(FINGER_JOINTS[:1])[0]
        self._finger_act = act(FINGER_JOINTS[:1])[0]

        # The base joints move the robot relative to its start frame (baked into the body).
        start_mat = model.body_quat[self._base_id]
        yaw = 2.0 * math.atan2(start_mat[3], start_mat[0])
        pos = model.body_pos[self._base_id]
        self._world_T_start = SE2Pose(float(pos[0]), float(pos[1]), wrap_angle(yaw))

        self._ik = ArmIK(self.config.ik)
        self._welds = GraspWelds(model)
        self._odometry = OdometryDrift(self.true_base_pose(), self.config.odometry, self._rng)
        # Evaluation's records (sim only): contact events, ticked with the physics, and
        # which hosts were revealed when a frame was taken (`observe` calls `on_observe`).
        self.contacts = ContactMonitor(world)
        self.reveals = RevealTracker(world)
        self.on_observe: list[Callable[[str], object]] = [lambda camera: self.reveals.update()]
        self._hold_current_pose()
        mujoco.mj_forward(model, world.data)

    # -- sim-only helpers --------------------------------------------------------------
    def true_base_pose(self) -> SE2Pose:
        """world_T_base from the simulator (ground truth; tests and evaluation only)."""
        q = self.world.data.qpos[self._base_q]
        return compose(self._world_T_start, SE2Pose(float(q[0]), float(q[1]), float(q[2])))

    def held_body(self) -> str | None:
        """Name of the body welded to the gripper (ground truth; tests only)."""
        body = self._welds.active_body(self.world.data)
        return None if body is None else self._model.body(body).name

    def checkpoint(self) -> bytes:
        """The robot's and its world's complete state (see `robots/sim/checkpoint.py`)."""
        from curiousbot.robots.sim.checkpoint import robot_to_bytes

        return robot_to_bytes(self)

    def restore(self, checkpoint: bytes) -> None:
        """Continue from `checkpoint()` bytes taken in a world of the same scene and seed."""
        from curiousbot.robots.sim.checkpoint import robot_from_bytes

        robot_from_bytes(self, checkpoint)

    def save_checkpoint(self, path: str | Path) -> Path:
        """`checkpoint()` written to `path` atomically."""
        from curiousbot.robots.sim.checkpoint import save_checkpoint

        return save_checkpoint(self, path)

    @property
    def body_height_m(self) -> float:
        """How far the body is lowered below standing (0 standing, negative sitting)."""
        return float(self.world.data.qpos[self._height_q])

    # -- internals ---------------------------------------------------------------------
    @property
    def _data(self) -> mujoco.MjData:
        return self.world.data

    def _hold_current_pose(self) -> None:
        data = self._data
        data.ctrl[self._base_act] = data.qpos[self._base_q]
        data.ctrl[self._height_act] = data.qpos[self._height_q]
        data.ctrl[self._arm_act] = data.qpos[self._arm_q]
        data.ctrl[self._finger_act] = data.qpos[self._finger_q]

    def _tick(self) -> None:
        self.world.step(self._steps_per_tick)
        self._odometry.update(self.true_base_pose())
        self.contacts.update()

    def _world_T_odom(self) -> Matrix4:
        """The current drift: maps odometry-frame poses to the true world."""
        drift = compose(self.true_base_pose(), inverse(self._odometry.estimate))
        return drift.matrix()

    def _world_T_body(self) -> Matrix4:
        return _pose(self._data.xpos[self._body_id], self._data.xmat[self._body_id])

    def _world_T_tcp(self) -> Matrix4:
        return _pose(self._data.site_xpos[self._tcp_id], self._data.site_xmat[self._tcp_id])

    # -- Robot protocol: sensing ---------------------------------------------------------
    def cameras(self) -> list[str]:
        return ["front", "hand"] if self.config.hand_camera else ["front"]

    def observe(self, camera: str = "front") -> Frame:
        if camera not in self.cameras():
            raise RobotError(f"unknown camera {camera!r}; valid: {', '.join(self.cameras())}")
        for callback in self.on_observe:  # the physics state the frame will show
            callback(camera)
        name = CAMERAS[camera]
        width, height = self.config.width, self.config.height
        view = self.world.render(name, width, height)
        world_T_camera = self.world.camera_pose(name)
        odom_T_camera = np.linalg.inv(self._world_T_odom()) @ world_T_camera
        depth = apply_depth_noise(view.depth_m, self.config.depth_noise, self._rng)
        return Frame(
            rgb=view.rgb,
            depth_m=depth,
            intrinsics=self.world.intrinsics(name, width, height),
            t=float(self._data.time),
            world_T_camera_odom=odom_T_camera,
            camera=camera,
            truth=SimTruth(view.segmentation, dict(view.segment_labels), world_T_camera),
        )

    def odometry(self) -> SE2Pose:
        return self._odometry.estimate

    def gripper_pose(self) -> Matrix4:
        return np.linalg.inv(self._world_T_odom()) @ self._world_T_tcp()

    # -- Robot protocol: base and body ---------------------------------------------------
    def move_base(self, goal: SE2Pose, timeout_s: float = 20.0) -> MotionResult:
        """Drive in a straight line (turning on the way) until odometry reaches `goal`.

        Movable things in the way (a chair, a carton, a toy) are pushed along. Pressing on
        something fixed (a wall, a cabinet, a table) stops the base soon after contact and
        fails with a message "blocked: ..." naming it; so does a stall against anything.
        """
        if not all(math.isfinite(v) for v in (goal.x, goal.y, goal.yaw)):
            raise RobotError(f"base goal must be finite, got {goal}")
        cfg = self.config.control
        data = self._data
        t0 = float(data.time)
        setpoint = data.ctrl[self._base_act].copy()
        still_since: float | None = None
        while True:
            error = compose(inverse(self._odometry.estimate), goal)  # goal in the base frame
            dist = math.hypot(error.x, error.y)
            speed = float(np.linalg.norm(data.qvel[self._base_v[:2]]))
            if (
                dist < cfg.base_tolerance_m
                and abs(error.yaw) < cfg.base_yaw_tolerance_rad
                and speed < 0.05
            ):
                return MotionResult(True, "reached", dist, float(data.time) - t0)
            rate = abs(float(data.qvel[self._base_v[2]]))
            if speed >= cfg.base_still_mps or rate >= cfg.base_still_rps:
                still_since = None
            elif still_since is None:
                still_since = float(data.time)
            still_s = 0.0 if still_since is None else float(data.time) - still_since
            blocked = self._base_blocked(setpoint, still_s)
            if blocked:
                data.ctrl[self._base_act] = data.qpos[self._base_q]  # stop pushing
                log.debug("move_base %s", blocked)
                return MotionResult(
                    False,
                    f"blocked: {blocked}, {dist:.3f} m from the goal",
                    dist,
                    float(data.time) - t0,
                )
            if float(data.time) - t0 > timeout_s:
                data.ctrl[self._base_act] = data.qpos[self._base_q]  # stop pushing
                return MotionResult(
                    False,
                    f"timeout after {timeout_s:.1f} s, {dist:.3f} m from the goal",
                    dist,
                    float(data.time) - t0,
                )
            # The goal in joint coordinates (relative to the start frame), yaw unwrapped.
            target = compose(inverse(self._world_T_start), compose(self.true_base_pose(), error))
            q_yaw = float(data.qpos[self._base_q[2]])
            target_yaw = q_yaw + wrap_angle(target.yaw - q_yaw)
            step_xy = np.array([target.x, target.y]) - setpoint[:2]
            max_step = cfg.base_speed_mps * self._dt
            norm = float(np.linalg.norm(step_xy))
            if norm > max_step:
                step_xy *= max_step / norm
            setpoint[:2] += step_xy
            max_turn = cfg.base_yaw_rate_rps * self._dt
            setpoint[2] += float(np.clip(target_yaw - setpoint[2], -max_turn, max_turn))
            data.ctrl[self._base_act] = setpoint
            self._tick()

    def _base_blocked(self, setpoint: NDArray[np.float64], still_s: float) -> str:
        """Why the base cannot go on (empty if it can): it trails its setpoint (in travel
        time) or has stood still short of its goal for `still_s`, while pressing on
        something fixed, or for longer whatever it touches (stalled)."""
        cfg = self.config.control
        lag = setpoint - self._data.qpos[self._base_q]
        lag_s = max(
            float(np.hypot(lag[0], lag[1])) / cfg.base_speed_mps,
            abs(float(lag[2])) / cfg.base_yaw_rate_rps,
            still_s,
        )
        if lag_s <= cfg.base_blocked_s:
            return ""
        fixed = tuple(c for c in ContactClass if c.is_fixed)
        pressed = self.contacts.touching(RobotPart.BASE, fixed)
        if pressed:
            name, force = max(pressed.items(), key=lambda item: item[1])
            kind = self.contacts.classes()[name].value
            return f"base pressed against {name!r} ({kind}, {force:.0f} N)"
        if lag_s > cfg.base_stall_s:
            touching = sorted(self.contacts.touching(RobotPart.BASE))
            against = f" against {', '.join(map(repr, touching))}" if touching else ""
            return f"base stalled{against} for {lag_s:.1f} s"
        return ""

    def _move_body(self, height_m: float) -> MotionResult:
        cfg = self.config.control
        data = self._data
        t0 = float(data.time)
        setpoint = float(data.ctrl[self._height_act])
        while abs(setpoint - height_m) > 1e-9:
            max_step = cfg.body_speed_mps * self._dt
            setpoint += float(np.clip(height_m - setpoint, -max_step, max_step))
            data.ctrl[self._height_act] = setpoint
            self._tick()
        deadline = float(data.time) + cfg.settle_s + 1.0
        while float(data.time) < deadline:
            error = abs(float(data.qpos[self._height_q]) - height_m)
            if error < 0.005 and abs(float(data.qvel[self._height_v])) < 0.01:
                break
            self._tick()
        error = abs(float(data.qpos[self._height_q]) - height_m)
        ok = error < 0.02
        return MotionResult(ok, "reached" if ok else "blocked", error, float(data.time) - t0)

    def sit(self) -> MotionResult:
        return self._move_body(-SIT_DROP_M)

    def stand(self) -> MotionResult:
        return self._move_body(0.0)

    # -- Robot protocol: arm ---------------------------------------------------------------
    def move_arm(self, world_T_gripper: Matrix4, timeout_s: float = 10.0) -> MotionResult:
        """Move the gripper along a straight Cartesian path to a pose (odometry frame)."""
        target_odom = finite_pose(world_T_gripper, "gripper pose", RobotError)
        rotation = target_odom[:3, :3]
        if not np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-4):
            raise RobotError("gripper pose rotation is not orthonormal")
        cfg = self.config.control
        data = self._data
        t0 = float(data.time)
        target_world = self._world_T_odom() @ target_odom
        world_T_body = self._world_T_body()
        body_T_target = np.linalg.inv(world_T_body) @ target_world
        body_T_start = np.linalg.inv(world_T_body) @ self._world_T_tcp()

        # Waypoints along the straight line (position) and the geodesic (orientation).
        travel_m = float(np.linalg.norm(body_T_target[:3, 3] - body_T_start[:3, 3]))
        turn_rad = _rotation_angle(body_T_start[:3, :3].T @ body_T_target[:3, :3])
        n = max(
            1, math.ceil(travel_m / cfg.arm_waypoint_m), math.ceil(turn_rad / cfg.arm_waypoint_rad)
        )
        slerp = Slerp(
            [0.0, 1.0], Rotation.from_matrix([body_T_start[:3, :3], body_T_target[:3, :3]])
        )
        q_now = data.qpos[self._arm_q].copy()
        # Seeds: where the arm is, the ready pose, the ready pose turned towards the target.
        toward = np.asarray(ARM_READY_Q, dtype=float).copy()
        toward[0] = math.atan2(body_T_target[1, 3], body_T_target[0, 3])
        final = self._ik.solve(body_T_target, [q_now, np.asarray(ARM_READY_Q), toward])
        if not final.converged:  # checked first: an unreachable pose costs one solve
            return MotionResult(
                False,
                f"unreachable: IK stopped {final.position_error_m:.3f} m / "
                f"{final.orientation_error_rad:.2f} rad from the pose",
                final.position_error_m,
                0.0,
            )
        q_prev = q_now
        path: list[NDArray[np.float64]] = []
        for i in range(1, n):
            s = i / n
            waypoint = np.eye(4)
            waypoint[:3, :3] = slerp([s]).as_matrix()[0]
            waypoint[:3, 3] = (1 - s) * body_T_start[:3, 3] + s * body_T_target[:3, 3]
            q_prev = self._ik.solve(waypoint, [q_prev]).q
            path.append(q_prev)
        # Prefer the end of the tracked path (same IK branch); else jump to the first solve.
        tracked = self._ik.solve(body_T_target, [q_prev])
        path.append(tracked.q if tracked.converged else final.q)
        segment_s = max(travel_m / cfg.arm_speed_mps, turn_rad / cfg.arm_joint_speed_rps) / n
        ok = self._follow_joint_path(path, segment_s, t0 + timeout_s)
        self._settle_arm(path[-1], t0 + timeout_s)
        target_world = self._world_T_odom() @ target_odom
        reached = self._world_T_tcp()
        position_error = float(np.linalg.norm(reached[:3, 3] - target_world[:3, 3]))
        angle_error = _rotation_angle(reached[:3, :3].T @ target_world[:3, :3])
        success = (
            ok
            and position_error < cfg.arm_tolerance_m
            and angle_error < cfg.arm_orientation_tolerance_rad
        )
        if not success:  # hold where the arm got to instead of pressing on
            data.ctrl[self._arm_act] = data.qpos[self._arm_q]
        message = (
            "reached"
            if success
            else (
                "timeout"
                if not ok
                else f"blocked: {position_error:.3f} m / {angle_error:.2f} rad off"
            )
        )
        return MotionResult(success, message, position_error, float(data.time) - t0)

    def _follow_joint_path(
        self, path: list[NDArray[np.float64]], min_segment_s: float, deadline_s: float
    ) -> bool:
        """Ramp the arm setpoints through the joint waypoints at bounded speed."""
        cfg = self.config.control
        data = self._data
        lo, hi = self._arm_range[:, 0], self._arm_range[:, 1]
        setpoint = data.ctrl[self._arm_act].copy()
        for waypoint in path:
            goal = np.clip(waypoint, lo, hi)
            joint_s = float(np.max(np.abs(goal - setpoint))) / cfg.arm_joint_speed_rps
            ticks = max(1, math.ceil(max(min_segment_s, joint_s) / self._dt))
            start = setpoint.copy()
            for k in range(1, ticks + 1):
                setpoint = start + (goal - start) * (k / ticks)
                data.ctrl[self._arm_act] = setpoint
                self._tick()
                if float(data.time) > deadline_s:
                    return False
        return True

    def _settle_arm(self, q_goal: NDArray[np.float64], deadline_s: float) -> None:
        cfg = self.config.control
        data = self._data
        end = min(deadline_s, float(data.time) + cfg.settle_s)
        while float(data.time) < end:
            self._tick()
            if (
                np.max(np.abs(data.qpos[self._arm_q] - q_goal)) < 2e-3
                and np.max(np.abs(data.qvel[self._arm_v])) < 0.02
            ):
                break

    def _move_arm_joints(self, q_goal: NDArray[np.float64], timeout_s: float) -> MotionResult:
        data = self._data
        t0 = float(data.time)
        ok = self._follow_joint_path([q_goal], 0.0, t0 + timeout_s)
        self._settle_arm(q_goal, t0 + timeout_s)
        error = float(np.max(np.abs(data.qpos[self._arm_q] - q_goal)))
        success = ok and error < 0.05
        return MotionResult(
            success,
            "reached" if success else f"joint error {error:.3f} rad",
            error,
            float(data.time) - t0,
        )

    def stow_arm(self) -> MotionResult:
        """Back to the travel pose, through the ready pose (stays clear of the body)."""
        first = self._move_arm_joints(np.asarray(ARM_READY_Q), 10.0)
        second = self._move_arm_joints(np.asarray(ARM_STOW_Q), 10.0)
        return MotionResult(
            first.success and second.success,
            second.message,
            second.position_error_m,
            first.duration_s + second.duration_s,
        )

    def ready_arm(self) -> MotionResult:
        """Unfold the arm to the bent ready pose in front of the body (sim extra)."""
        return self._move_arm_joints(np.asarray(ARM_READY_Q), 10.0)

    # -- Robot protocol: gripper -------------------------------------------------------------
    def _gripper_width_m(self) -> float:
        return 2.0 * float(self._data.qpos[self._finger_q])

    def _drive_fingers(self, target_m: float) -> None:
        data = self._data
        data.ctrl[self._finger_act] = target_m
        end = float(data.time) + self.config.control.gripper_time_s
        still = 0
        while float(data.time) < end:
            self._tick()
            still = still + 1 if abs(float(data.qvel[self._finger_v])) < 1e-3 else 0
            if still >= 5:
                break

    def open_gripper(self) -> GraspResult:
        self._welds.release_all(self._data)
        self._drive_fingers(FINGER_MAX_M)
        return GraspResult(False, self._gripper_width_m(), "open")

    def close_gripper(self) -> GraspResult:
        self._drive_fingers(0.0)
        width = self._gripper_width_m()
        left, right = self._welds.pad_contact_bodies(self._data)
        # Both pads must touch the same thing: the same graspable body (its parts and flex
        # vertices count as it) or, for non-graspable things, the same body.
        holders_left = {self._welds.graspable_ancestor(b) or -b for b in left}
        holders_right = {self._welds.graspable_ancestor(b) or -b for b in right}
        both = holders_left & holders_right
        if not both or width < self.config.control.grasp_min_width_m:
            return GraspResult(False, width, "closed on nothing")
        graspable = sorted(b for b in both if b > 0)
        if graspable:
            self._welds.activate(self._data, graspable[0])
            return GraspResult(True, width, "holding")
        return GraspResult(True, width, "pinching an object (friction only)")
