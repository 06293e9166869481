"""Base poses that face a point, and the way there through the navigator.

`pose_facing` puts the robot so that a point ahead of its base (the front camera, or the
body front) lies a given distance from a target along a given direction. The skills do
not plan routes of their own: `walk_lengths_m` asks `context.navigator` (the loop's
`PathNavigator`, on the floor grid of the voxel map and the node boxes) how far the way
to each candidate place is, so that a skill never picks a place its navigator cannot
reach, and `drive` sends the robot there with timeouts that scale with the way.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from curiousbot.graph.node import NodeId
from curiousbot.robots.base import MotionResult, SE2Pose
from curiousbot.skills.base import RouteQuery, SkillContext

FloatArray = NDArray[np.float64]

# How the base moves (`move_base` on Spot and the sim): translation and turning together.
SPEED_MPS = 0.5
YAW_RATE_RPS = 0.8


def pose_facing(
    target_xy: ArrayLike, direction_xy: ArrayLike, distance_m: float, ahead_m: float = 0.0
) -> SE2Pose:
    """The base pose heading along `direction_xy` whose point `ahead_m` in front of the
    base center lies `distance_m` short of `target_xy`."""
    target = np.asarray(target_xy, dtype=np.float64).reshape(2)
    unit = np.asarray(direction_xy, dtype=np.float64).reshape(2)
    unit = unit / float(np.linalg.norm(unit))
    x, y = target - unit * (distance_m + ahead_m)
    return SE2Pose(float(x), float(y), math.atan2(unit[1], unit[0]))


def walk_lengths_m(
    context: SkillContext, goals: Sequence[SE2Pose], *, ignore: tuple[NodeId, ...] = ()
) -> list[float | None]:
    """How far the robot would walk to each world-frame goal through `context.navigator`
    (None: the navigator cannot plan a way there). A navigator that cannot answer without
    moving (not a `RouteQuery`) gets the straight-line distance: every goal counts as
    reachable and the motion itself will tell."""
    navigator = context.navigator
    if isinstance(navigator, RouteQuery):
        return navigator.path_lengths_m(goals, ignore=ignore)
    here = context.base_pose_world()
    return [math.hypot(goal.x - here.x, goal.y - here.y) for goal in goals]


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
