"""Base poses that face a point, and routes there that stay clear of an object.

`pose_facing` puts the robot so that a point ahead of its base (the front camera, or the
body front) lies a given distance from a target along a given direction. `route_around`
checks the way from where the robot stands to such a pose against the footprints of the
objects the skill is about to act on, and goes round their corners when the straight way
would brush them: the navigator avoids what its map knows, but a skill knows best which
object it must not bump before acting on it. `drive` follows the route through the
navigator.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from curiousbot.graph.node import NodeId
from curiousbot.robots.base import MotionResult, SE2Pose
from curiousbot.skills.approach_shape import Footprint
from curiousbot.skills.approach_space import RobotBody
from curiousbot.skills.base import SkillContext

# How the base moves (`move_base` on Spot and the sim): translation and turning together.
SPEED_MPS = 0.5
YAW_RATE_RPS = 0.8


def pose_facing(
    target_xy: ArrayLike, direction_xy: ArrayLike, distance_m: float, ahead_m: float = 0.0
) -> SE2Pose:
    """The base pose heading along `direction_xy` whose point `ahead_m` in front of the
    base centre lies `distance_m` short of `target_xy`."""
    target = np.asarray(target_xy, dtype=np.float64).reshape(2)
    unit = np.asarray(direction_xy, dtype=np.float64).reshape(2)
    unit = unit / float(np.linalg.norm(unit))
    x, y = target - unit * (distance_m + ahead_m)
    return SE2Pose(float(x), float(y), math.atan2(unit[1], unit[0]))


def _yaw_along(start_yaw: float, goal_yaw: float, travelled_m: float) -> float:
    turn = math.remainder(goal_yaw - start_yaw, math.tau)
    done = min(abs(turn), YAW_RATE_RPS * travelled_m / SPEED_MPS)
    return start_yaw + math.copysign(done, turn)


def leg_is_clear(
    start: SE2Pose,
    goal: SE2Pose,
    avoid: Sequence[Footprint],
    body: RobotBody,
    *,
    margin_m: float = 0.05,
    step_m: float = 0.1,
) -> bool:
    """Whether the robot, driving straight from `start` to `goal` and turning on the way,
    keeps `margin_m` from every footprint in `avoid`."""
    length = math.hypot(goal.x - start.x, goal.y - start.y)
    steps = max(1, math.ceil(length / step_m))
    for i in range(steps + 1):
        s = i / steps
        yaw = _yaw_along(start.yaw, goal.yaw, s * length)
        pose = SE2Pose(start.x + s * (goal.x - start.x), start.y + s * (goal.y - start.y), yaw)
        robot = body.footprint(pose, margin_m)
        for footprint in avoid:
            if _overlap(robot, footprint):
                return False
    return True


def _overlap(a: Footprint, b: Footprint) -> bool:
    """Separating-axis test of two oriented rectangles."""
    ca, cb = a.corners(), b.corners()
    for axes in (a.axes, b.axes):
        for axis in axes:
            pa, pb = ca @ axis, cb @ axis
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True


def route_around(
    start: SE2Pose,
    goal: SE2Pose,
    avoid: Sequence[Footprint],
    body: RobotBody,
    *,
    margin_m: float = 0.05,
    max_corners: int = 12,
) -> list[SE2Pose]:
    """Waypoints ending at `goal`: straight if clear, else round the corners of the
    footprints in `avoid` (one or two waypoints, the shortest clear way; two-waypoint
    ways only through the `max_corners` corners nearest the straight line). Without a
    clear way the straight one is returned: the navigator may still find its own."""
    if leg_is_clear(start, goal, avoid, body, margin_m=margin_m):
        return [goal]
    reach = math.hypot(max(body.front_m, body.rear_m), body.half_width_m) + 2 * margin_m
    signs = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], dtype=np.float64)
    corners: list[SE2Pose] = []
    for footprint in avoid:
        grown = np.asarray(footprint.half_m) + reach
        for point in footprint.centre + (signs * grown) @ footprint.axes:
            corners.append(SE2Pose(float(point[0]), float(point[1]), goal.yaw))

    def detour(pose: SE2Pose) -> float:
        return _length([start, pose, goal])

    corners.sort(key=detour)
    clear_from_start = [
        c for c in corners if leg_is_clear(start, c, avoid, body, margin_m=margin_m)
    ]
    best: tuple[float, list[SE2Pose]] | None = None
    for first in clear_from_start:
        if leg_is_clear(first, goal, avoid, body, margin_m=margin_m):
            return [first, goal]  # sorted by length: the first clear one is the shortest
    for first in clear_from_start[:max_corners]:
        for second in corners[:max_corners]:
            if second is first:
                continue
            length = _length([start, first, second, goal])
            if best is not None and length >= best[0]:
                continue
            if leg_is_clear(first, second, avoid, body, margin_m=margin_m) and leg_is_clear(
                second, goal, avoid, body, margin_m=margin_m
            ):
                best = (length, [first, second, goal])
    return [goal] if best is None else best[1]


def _length(poses: Sequence[SE2Pose]) -> float:
    return sum(math.hypot(b.x - a.x, b.y - a.y) for a, b in itertools.pairwise(poses))


def drive(
    context: SkillContext,
    route: Sequence[SE2Pose],
    *,
    ignore: tuple[NodeId, ...] = (),
    slack_s: float = 8.0,
) -> MotionResult:
    """Follow waypoints (world frame) through the navigator; stops at the first failure.

    Each leg may take its straight-line time plus `slack_s` (a detour, a slow turn), so a
    robot stuck against furniture gives up soon rather than pushing for a minute. The
    result's duration is the sum over the legs, its message the failing leg's."""
    total = 0.0
    last = MotionResult(True, "already there")
    here = context.base_pose_world()
    for waypoint in route:
        timeout_s = 2.0 * travel_time_s(here, [waypoint]) + slack_s
        last = context.navigator.go_to(waypoint, ignore=ignore, timeout_s=timeout_s)
        here = waypoint
        total += last.duration_s
        if not last.success:
            return MotionResult(False, last.message, last.position_error_m, total)
    return MotionResult(True, last.message, last.position_error_m, total)


def travel_time_s(start: SE2Pose, route: Sequence[SE2Pose]) -> float:
    """A rough robot-time estimate of a route (straight legs, turning on the way)."""
    total = 0.0
    for a, b in zip([start, *route], route, strict=False):
        move = math.hypot(b.x - a.x, b.y - a.y) / SPEED_MPS
        turn = abs(math.remainder(b.yaw - a.yaw, math.tau)) / YAW_RATE_RPS
        total += max(move, turn) + 0.5
    return total
