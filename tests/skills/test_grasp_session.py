"""GraspSession's walks: look poses the navigator refuses pass to the next one."""

from __future__ import annotations

import math

from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.skill import Skill
from curiousbot.robots.base import MotionResult, SE2Pose
from curiousbot.skills.grasp_session import GraspSession, same_place

from .harness import ScriptedNavigator, ScriptedRobot, scripted_context


class Refusing(ScriptedNavigator):
    """Refuses (without moving) the first `refusals` goals; `stops` makes a walk that
    moves and stops short instead."""

    def __init__(self, robot: ScriptedRobot, refusals: int, stops: bool = False) -> None:
        super().__init__(robot)
        self.refusals, self.stops, self.goals = refusals, stops, []

    def go_to(self, goal, *, ignore=(), timeout_s=60.0):  # type: ignore[no-untyped-def]
        self.goals.append(goal)
        if len(self.goals) <= self.refusals:
            if self.stops:
                return MotionResult(False, "blocked: stopped short", 0.5, 3.0)
            return MotionResult(False, "unreachable: no pose fits the footprint", 1.0, 0.0)
        return super().go_to(goal, ignore=ignore, timeout_s=timeout_s)


def _session(refusals: int, stops: bool) -> tuple[GraspSession, Refusing]:
    robot = ScriptedRobot()
    context = scripted_context(ObjectGraph(), robot)
    navigator = Refusing(robot, refusals, stops)
    context.navigator = navigator
    return GraspSession(context, Skill.FLIP, 1), navigator


def test_refused_look_poses_pass_to_the_next_bearing() -> None:
    session, navigator = _session(2, stops=False)
    moved, pose = session.walk_up((2.0, 0.0), 1.3)
    assert moved.success and len(navigator.goals) == 3
    first, _, third = navigator.goals
    assert same_place(pose, third) and not same_place(first, third)
    for goal in navigator.goals:  # all face the target from 1.3 m
        assert abs(math.hypot(goal.x - 2.0, goal.y) - 1.3) < 1e-9
        facing = math.atan2(-goal.y, 2.0 - goal.x)
        assert abs(math.remainder(goal.yaw - facing, math.tau)) < 1e-9
    assert first.x < 2.0 and abs(first.y) < 1e-9  # the robot's side first


def test_a_walk_that_moved_and_stopped_ends_the_search() -> None:
    session, navigator = _session(1, stops=True)
    moved, pose = session.walk_up((2.0, 0.0), 1.3)
    assert not moved.success and len(navigator.goals) == 1
    assert same_place(pose, navigator.goals[0])


def test_same_place_tells_poses_apart() -> None:
    a = SE2Pose(1.0, 1.0, 0.0)
    assert same_place(a, SE2Pose(1.1, 1.0, 0.2))
    assert not same_place(a, SE2Pose(1.3, 1.0, 0.0))
    assert not same_place(a, SE2Pose(1.0, 1.0, 1.0))


class ParksOff(ScriptedNavigator):
    """Parks `back_m` behind and `left_m` left of every goal (in the goal's frame: a
    navigator that moved the goal to where its map had room for the body)."""

    def __init__(self, robot: ScriptedRobot, back_m: float, left_m: float = 0.0) -> None:
        super().__init__(robot)
        self.back_m, self.left_m = back_m, left_m

    def go_to(self, goal, *, ignore=(), timeout_s=60.0):  # type: ignore[no-untyped-def]
        c, s = math.cos(goal.yaw), math.sin(goal.yaw)
        off = SE2Pose(
            goal.x - self.back_m * c - self.left_m * s,
            goal.y - self.back_m * s + self.left_m * c,
            goal.yaw,
        )
        return super().go_to(off, ignore=ignore, timeout_s=timeout_s)


def _parked(back_m: float, left_m: float) -> tuple[GraspSession, ScriptedRobot, SE2Pose]:
    robot = ScriptedRobot()
    context = scripted_context(ObjectGraph(), robot)
    context.navigator = ParksOff(robot, back_m, left_m)
    session = GraspSession(context, Skill.LIFT, 1)
    goal = SE2Pose(2.0, 1.0, 0.5)
    assert session.go_to(goal).success
    return session, robot, goal


def test_close_in_makes_up_a_walk_that_stopped_short() -> None:
    session, robot, goal = _parked(back_m=0.15, left_m=0.0)
    assert math.hypot(robot.base.x - goal.x, robot.base.y - goal.y) > 0.14
    assert session.close_in(goal).success
    assert math.hypot(robot.base.x - goal.x, robot.base.y - goal.y) < 1e-9
    assert session.measures["closed_in_m"] > 0.14


def test_close_in_drives_only_ahead_never_back_or_aside() -> None:
    session, robot, goal = _parked(back_m=0.1, left_m=0.12)  # short and beside it
    session.close_in(goal)
    c, s = math.cos(goal.yaw), math.sin(goal.yaw)
    ahead = (robot.base.x - goal.x) * c + (robot.base.y - goal.y) * s
    aside = -(robot.base.x - goal.x) * s + (robot.base.y - goal.y) * c
    assert abs(ahead) < 1e-9 and abs(aside - 0.12) < 1e-9  # the side miss stays
    for back_m, left_m in ((-0.15, 0.0), (0.0, 0.2)):  # beyond it, beside it: no drive
        session, robot, goal = _parked(back_m, left_m)
        drives = robot.commands.count("move_base")
        session.close_in(goal)
        assert robot.commands.count("move_base") == drives
