"""One run of a grasp skill: world-frame commands, the robot's clock, a safe ending.

The graph lives in the SLAM world frame and the robot takes commands in its odometry
frame; `GraspSession` converts every arm and base command with the latest correction, keeps
the frames it looked at (with their world camera poses, for the clearance checks), counts
robot time and grasp attempts, and ends every run the same way: a failed run opens the
gripper (unless told it holds what it should), lifts the hand clear, backs the base off
and stows the arm, so the robot is left standing, empty-handed and clear of furniture.
"""

from __future__ import annotations

import itertools
import logging
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from curiousbot.graph.node import NodeId
from curiousbot.graph.skill import Skill
from curiousbot.robots.base import Frame, GraspResult, MotionResult, SE2Pose
from curiousbot.skills.base import FailureReason, SkillContext, SkillResult
from curiousbot.skills.grasp_poses import (
    along_approach,
    raised,
    rotated_about,
)

log = logging.getLogger(__name__)

# Bearings (from the target, relative to the robot's) of the look poses `walk_up` tries.
LOOK_OFFSETS_RAD = (0.0, 0.6, -0.6, 1.2, -1.2, 1.9, -1.9, math.pi)


@dataclass(frozen=True)
class View:
    """A frame a skill looked at and the camera's world pose when it was taken."""

    frame: Frame
    world_T_camera: NDArray[np.float64]


def facing_pose(target_xy: ArrayLike, from_xy: ArrayLike, distance_m: float) -> SE2Pose:
    """A base pose `distance_m` from `target_xy`, on the side of `from_xy`, facing it."""
    target = np.asarray(target_xy, dtype=np.float64).reshape(2)
    offset = np.asarray(from_xy, dtype=np.float64).reshape(2) - target
    norm = float(np.linalg.norm(offset))
    away = offset / norm if norm > 1e-6 else np.array([-1.0, 0.0])
    base = target + distance_m * away
    return SE2Pose(float(base[0]), float(base[1]), math.atan2(-away[1], -away[0]))


def pose_along(pose: SE2Pose, forward_m: float, left_m: float = 0.0) -> SE2Pose:
    """`pose` moved in its own frame (forward along its heading, left across it)."""
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    return SE2Pose(
        pose.x + c * forward_m - s * left_m, pose.y + s * forward_m + c * left_m, pose.yaw
    )


def route_around(
    start_xy: ArrayLike,
    goal: SE2Pose,
    center_xy: ArrayLike,
    radius_m: float,
    step_rad: float = 0.5,
    way: int = 0,
) -> list[SE2Pose]:
    """Base poses from `start_xy` to `goal` that keep `radius_m` from `center_xy`.

    The straight line when it stays clear; else along the circle, counter-clockwise for
    `way` = 1, clockwise for -1, the shorter way round for 0, facing the way of travel,
    then to the goal. A detour around the acted-on object that a
    path planner would find as well; it keeps a straight-driving base off the object too.
    """
    start = np.asarray(start_xy, dtype=np.float64).reshape(2)
    center = np.asarray(center_xy, dtype=np.float64).reshape(2)
    end = np.array([goal.x, goal.y])
    delta = end - start
    length_sq = float(delta @ delta)
    t = 0.0 if length_sq < 1e-12 else float(np.clip((center - start) @ delta / length_sq, 0, 1))
    if float(np.linalg.norm(start + t * delta - center)) >= radius_m:
        return [goal]
    a0 = math.atan2(*(start - center)[::-1])
    a1 = math.atan2(*(end - center)[::-1])
    turn = math.remainder(a1 - a0, math.tau)
    if way > 0 and turn < 0.0:
        turn += math.tau
    elif way < 0 and turn > 0.0:
        turn -= math.tau
    steps = max(1, math.ceil(abs(turn) / step_rad))
    out = []
    for k in range(steps + 1):
        angle = a0 + turn * k / steps
        point = center + radius_m * np.array([math.cos(angle), math.sin(angle)])
        tangent = math.copysign(1.0, turn) * np.array([-math.sin(angle), math.cos(angle)])
        out.append(SE2Pose(float(point[0]), float(point[1]), math.atan2(tangent[1], tangent[0])))
    out.append(goal)
    return out


def same_place(a: SE2Pose, b: SE2Pose, within_m: float = 0.15, within_rad: float = 0.4) -> bool:
    """Two base poses a navigator treats alike (a walk to one failed: so would the other)."""
    near = math.hypot(a.x - b.x, a.y - b.y) <= within_m
    return near and abs(math.remainder(a.yaw - b.yaw, math.tau)) <= within_rad


def route_length_m(start_xy: ArrayLike, route: list[SE2Pose]) -> float:
    """Length of the polyline from `start_xy` through the route's poses."""
    points = [np.asarray(start_xy, dtype=np.float64).reshape(2)]
    points += [np.array([p.x, p.y]) for p in route]
    return float(sum(np.linalg.norm(b - a) for a, b in itertools.pairwise(points)))


@dataclass
class GraspSession:
    """The bookkeeping of one skill run on `node_id` (see module docstring)."""

    context: SkillContext
    skill: Skill
    node_id: NodeId
    attempts: int = 0
    measures: dict[str, float] = field(default_factory=dict)
    views: list[View] = field(default_factory=list)
    holding: bool = False
    arm_out: bool = False  # the arm left its stowed pose
    _motion_s: float = 0.0  # motion time not covered by two frames' timestamps
    _first_t: float | None = None
    _last_t: float | None = None
    _motion_since_frame_s: float = 0.0

    # -- time --------------------------------------------------------------------------------
    @property
    def elapsed_s(self) -> float:
        """Robot time since the run started: frame clocks where two frames bracket it,
        motion durations elsewhere."""
        if self._first_t is None or self._last_t is None:
            return self._motion_s + self._motion_since_frame_s
        return self._motion_s + (self._last_t - self._first_t) + self._motion_since_frame_s

    def _count(self, result: MotionResult) -> MotionResult:
        self._motion_since_frame_s += result.duration_s
        return result

    # -- perception ----------------------------------------------------------------------------
    def look(self) -> Frame:
        """Perceive once (the graph is updated) and keep the view.

        For after the action: the loop tells the graph constructor which skill acted on
        which node before the skill runs, and for a few updates from then on it takes new
        objects near the node as revealed by it and a same-label detection near it as the
        node moved; a look before acting would feed it the wrong ones.
        """
        return self._keep(self.context.look())

    def observe(self) -> Frame:
        """Take a frame without perceiving (the graph is left alone) and keep the view.

        For before the action: the geometry of the target is refined from its depth. The
        world pose comes from the current odometry correction, the same one the commands
        that follow are converted with, so what is measured and what is commanded agree.
        """
        return self._keep(self.context.robot.observe())

    def _keep(self, frame: Frame) -> Frame:
        if self._first_t is None:
            self._motion_s += self._motion_since_frame_s
            self._first_t = frame.t
        self._last_t = frame.t
        self._motion_since_frame_s = 0.0
        world_T_camera = self.context.to_world(frame.world_T_camera_odom)
        self.views.append(View(frame, world_T_camera))
        return frame

    def view_pairs(self) -> list[tuple[Frame, NDArray[np.float64]]]:
        return [(v.frame, v.world_T_camera) for v in self.views]

    # -- base ----------------------------------------------------------------------------------
    def base_pose(self) -> SE2Pose:
        """The base pose in the world frame."""
        return self.context.base_pose_world()

    def go_to(
        self, goal: SE2Pose, *, ignore: tuple[NodeId, ...] = (), timeout_s: float | None = None
    ) -> MotionResult:
        """Walk to a world-frame base pose through the navigator (by default with a timeout
        of a few times the straight walk: a detour fits, pressing on something does not)."""
        if timeout_s is None:
            here = self.base_pose()
            timeout_s = 10.0 + 6.0 * math.hypot(goal.x - here.x, goal.y - here.y)
        result = self._count(self.context.navigator.go_to(goal, ignore=ignore, timeout_s=timeout_s))
        if not result.success:
            log.info(
                "%s %r: base did not reach %s: %s", self.skill, self.node_id, goal, result.message
            )
        return result

    def walk(self, route: Sequence[SE2Pose], *, ignore: tuple[NodeId, ...] = ()) -> MotionResult:
        """Walk through the poses of a route (see `route_around`) with the navigator."""
        result = MotionResult(True, "already there")
        for waypoint in route:
            result = self.go_to(waypoint, ignore=ignore)
            if not result.success:
                return result
        return result

    def walk_up(
        self,
        target_xy: ArrayLike,
        distance_m: float,
        offsets_rad: Sequence[float] = LOOK_OFFSETS_RAD,
    ) -> tuple[MotionResult, SE2Pose]:
        """Walk to a pose facing `target_xy` from `distance_m`, on the robot's side first,
        then further round (`offsets_rad`, bearings from the target) and a quarter further
        out: a pose the navigator refuses without moving (no room there for the body, no
        way to it from here: a box just flipped beside the robot) costs a plan query. The
        first that is reached, or that the robot walked towards and stopped short of, ends
        it; returns the motion and the pose."""
        target = np.asarray(target_xy, dtype=np.float64).reshape(2)
        here = self.base_pose()
        bearing = math.atan2(here.y - target[1], here.x - target[0])
        moved = MotionResult(False, "no look pose tried")
        first: SE2Pose | None = None
        for scale in (1.0, 1.25):
            for offset in offsets_rad:
                away = target + np.array([math.cos(bearing + offset), math.sin(bearing + offset)])
                pose = facing_pose(target, away, distance_m * scale)
                first = first or pose
                moved = self.go_to(pose)
                if moved.success or moved.duration_s > 0.0:
                    return moved, pose
        assert first is not None
        return moved, first

    def walk_round(self, goal: SE2Pose, center_xy: ArrayLike, radius_m: float) -> MotionResult:
        """Walk to `goal` near the target at `center_xy`: the navigator plans round the
        target (a node of the graph) and whatever else it knows; the detour that keeps
        `radius_m` from `center_xy` (`route_around`) is the fallback. The detour alone
        failed in the loop: its waypoints face along the circle, and between boxes 0.3 m
        apart the body cannot turn to them ("no path for the footprint")."""
        moved = self.go_to(goal)
        if moved.success:
            return moved
        here = self.base_pose()
        route = route_around((here.x, here.y), goal, center_xy, radius_m)
        if len(route) < 2:
            return moved  # the detour is the straight walk the navigator refused
        log.info("%s %r: round the target instead (%s)", self.skill, self.node_id, moved.message)
        return self.walk(route)

    def drive(self, goal: SE2Pose, timeout_s: float | None = None) -> MotionResult:
        """Drive the base straight to a world-frame pose (short moves next to the target,
        where the navigator's clearance would refuse: backing off, carrying a grasp).

        The timeout defaults to a few times what the move should take, so that a base
        pressing against something gives up soon.
        """
        odom_goal = SE2Pose.from_matrix(self.context.to_odom(goal.matrix()))
        if timeout_s is None:
            here = self.base_pose()
            distance = math.hypot(goal.x - here.x, goal.y - here.y)
            turn = abs(math.remainder(goal.yaw - here.yaw, math.tau))
            timeout_s = 3.0 + 5.0 * distance + 2.0 * turn
        return self._count(self.context.robot.move_base(odom_goal, timeout_s))

    def close_in(self, goal: SE2Pose, within_m: float = 0.04) -> MotionResult:
        """After a walk through the navigator, drive straight ahead the rest of the way
        when the base stopped more than `within_m` short of `goal` along its heading.

        The navigator parks within its goal tolerance where its map has room for the
        body, which may leave the target out of the arm's reach: 0.95 m from a cloth's
        crest for 0.8 m planned (lift_cloth seed 10, a node at the cloth's edge). Only
        the forward part of the miss is made up, towards the target and over floor the
        front camera saw: driven back or sideways to the planned pose, the base's rear
        pressed against a wall the navigator had kept it from (flip_boxes seed 9)."""
        here = self.base_pose()
        heading = np.array([math.cos(goal.yaw), math.sin(goal.yaw)])
        short_m = float(np.array([goal.x - here.x, goal.y - here.y]) @ heading)
        if short_m <= within_m:
            return MotionResult(True, "not short of the goal", max(0.0, short_m), 0.0)
        log.info(
            "%s %r: the walk stopped %.2f m short; driving on", self.skill, self.node_id, short_m
        )
        self.measures["closed_in_m"] = round(short_m, 3)
        ahead = SE2Pose(here.x + short_m * heading[0], here.y + short_m * heading[1], goal.yaw)
        return self.drive(ahead)

    def sit(self) -> MotionResult:
        """Lower the body (its time counted)."""
        return self._count(self.context.robot.sit())

    def stand(self) -> MotionResult:
        """Raise the body back (its time counted)."""
        return self._count(self.context.robot.stand())

    def back_off(self, distance_m: float) -> MotionResult:
        """Drive straight back along the current heading."""
        return self.drive(pose_along(self.base_pose(), -distance_m))

    # -- arm and gripper -----------------------------------------------------------------------
    def move_arm(
        self, world_T_gripper: NDArray[np.float64], timeout_s: float = 10.0
    ) -> MotionResult:
        """Move the gripper to a world-frame pose."""
        result = self._count(
            self.context.robot.move_arm(self.context.to_odom(world_T_gripper), timeout_s)
        )
        if arm_failure(result) is not FailureReason.UNREACHABLE or result.success:
            self.arm_out = True  # an unreachable pose is refused before the arm moves
        log.debug(
            "%s %r: arm to %s: %s",
            self.skill,
            self.node_id,
            np.round(np.asarray(world_T_gripper)[:3, 3], 3),
            result.message,
        )
        return result

    def reach(self, world_T_gripper: NDArray[np.float64], timeout_s: float = 10.0) -> MotionResult:
        """`move_arm`, but out of the stowed pose the hand first goes to the same place with
        its fingers across the robot's heading (the unrolled wrist) and turns there: the
        arm gets there in half the time (measured: 3.8 s instead of 6.9 s for a half-radian
        turn, the direct path swings the wrist roll round)."""
        if not self.arm_out:
            closing = np.asarray(world_T_gripper)[:3, 1]
            if math.hypot(closing[0], closing[1]) > 0.5:  # a closing axis near horizontal
                yaw = math.atan2(closing[1], closing[0])
                across = self.base_pose().yaw + math.pi / 2.0
                turn = -math.remainder(yaw - across, math.pi)
                if abs(turn) > 0.2:
                    pose = np.asarray(world_T_gripper, dtype=np.float64)
                    unrolled = rotated_about(pose, pose[:3, 3], (0.0, 0.0, 1.0), turn)
                    first = self.move_arm(unrolled, timeout_s)
                    if not first.success:
                        log.debug("%s: unrolled approach: %s", self.skill, first.message)
        return self.move_arm(world_T_gripper, timeout_s)

    def gripper_pose(self) -> NDArray[np.float64]:
        """world_T_gripper now."""
        return self.context.to_world(self.context.robot.gripper_pose())

    def open_gripper(self) -> GraspResult:
        self.holding = False
        return self.context.robot.open_gripper()

    def close_gripper(self) -> GraspResult:
        self.attempts += 1
        result = self.context.robot.close_gripper()
        self.holding = result.holding
        return result

    def stow(self) -> MotionResult:
        result = self._count(self.context.robot.stow_arm())
        self.arm_out = not result.success
        return result

    def retract_hand(self, up_m: float = 0.08, back_m: float = 0.12) -> None:
        """Lift the hand and pull it back along its approach: clear of what it let go."""
        here = self.gripper_pose()
        if not self.move_arm(raised(here, up_m)).success:
            log.debug("%s: hand could not rise %.2f m", self.skill, up_m)
        self.move_arm(along_approach(self.gripper_pose(), -back_m))

    def make_safe(self, *, keep_grasp: bool = False, back_off_m: float = 0.3) -> None:
        """Leave the robot safe: gripper open (unless `keep_grasp`), hand clear, base backed
        off, arm stowed."""
        if not keep_grasp:
            self.open_gripper()
        if self.arm_out:
            self.retract_hand()
        if back_off_m > 0.0:
            self.back_off(back_off_m)
        if self.arm_out:
            self.stow()

    # -- results -------------------------------------------------------------------------------
    def succeeded(
        self,
        message: str,
        moved: tuple[NodeId, ...] = (),
        measures: Mapping[str, float] | None = None,
    ) -> SkillResult:
        return SkillResult(
            self.skill,
            self.node_id,
            True,
            None,
            message,
            moved=moved,
            duration_s=round(self.elapsed_s, 3),
            attempts=max(1, self.attempts),
            measures={**self.measures, **(measures or {})},
        )

    def failed(
        self, reason: FailureReason, message: str, moved: tuple[NodeId, ...] = ()
    ) -> SkillResult:
        log.info("%s on %r failed (%s): %s", self.skill, self.node_id, reason, message)
        return SkillResult.failed(
            self.skill,
            self.node_id,
            reason,
            message,
            moved=moved,
            duration_s=round(self.elapsed_s, 3),
            attempts=max(1, self.attempts),
            measures=dict(self.measures),
        )


def arm_failure(result: MotionResult) -> FailureReason:
    """The failure reason a failed arm motion stands for."""
    message = result.message.lower()
    if message.startswith("unreachable"):
        return FailureReason.UNREACHABLE
    if "timeout" in message:
        return FailureReason.TIMEOUT
    return FailureReason.BLOCKED


def base_failure(result: MotionResult) -> FailureReason:
    """The failure reason a failed base motion stands for."""
    message = result.message.lower()
    if "timeout" in message:
        return FailureReason.TIMEOUT
    if "collision" in message or "blocked" in message:
        return FailureReason.BLOCKED
    return FailureReason.UNREACHABLE
