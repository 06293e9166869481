"""Base poses that face a point, and routes there round the objects the robot knows.

`pose_facing` puts the robot so that a point ahead of its base (the front camera, or the
body front) lies a given distance from a target along a given direction. `plan_route`
finds the shortest way there round a set of footprints (a visibility graph over their
grown corners, each leg checked with the body's rectangle and, given the voxel map,
against walls and unseen space): the skills use its length to compare places to stand,
and a navigator stand-in can drive it. `leg_is_clear` checks one straight leg. `drive`
sends the robot through the navigator with timeouts that scale with the way.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import networkx as nx
import numpy as np
from numpy.typing import ArrayLike, NDArray

from curiousbot.graph.node import NodeId
from curiousbot.mapping.labels import VoxelLabel
from curiousbot.robots.base import MotionResult, SE2Pose
from curiousbot.skills.approach_shape import Footprint
from curiousbot.skills.approach_space import RobotBody
from curiousbot.skills.base import SkillContext, SpaceQuery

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


def _yaw_along(start_yaw: float, goal_yaw: float, traveled_m: float) -> float:
    turn = math.remainder(goal_yaw - start_yaw, math.tau)
    done = min(abs(turn), YAW_RATE_RPS * traveled_m / SPEED_MPS)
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
    a, b = np.array([start.x, start.y]), np.array([goal.x, goal.y])
    reach = math.hypot(max(body.front_m, body.rear_m), body.half_width_m) + margin_m
    near = [fp for fp in avoid if _segment_distance(fp.center, a, b) <= reach + fp.radius_m]
    if not near:
        return True
    steps = max(1, math.ceil(length / step_m))
    for i in range(steps + 1):
        s = i / steps
        yaw = _yaw_along(start.yaw, goal.yaw, s * length)
        pose = SE2Pose(start.x + s * (goal.x - start.x), start.y + s * (goal.y - start.y), yaw)
        robot = body.footprint(pose, margin_m)
        for footprint in near:
            if _overlap(robot, footprint):
                return False
    return True


def _segment_distance(point: FloatArray, a: FloatArray, b: FloatArray) -> float:
    """Distance from `point` to the segment a-b (floor plane)."""
    ab = b - a
    t = float(np.clip((point - a) @ ab / max(float(ab @ ab), 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(point - (a + t * ab)))


def _overlap(a: Footprint, b: Footprint) -> bool:
    """Separating-axis test of two oriented rectangles."""
    if float(np.linalg.norm(a.center - b.center)) > a.radius_m + b.radius_m:
        return False
    ca, cb = a.corners, b.corners
    for axes in (a.axes, b.axes):
        for axis in axes:
            pa, pb = ca @ axis, cb @ axis
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True


def _turn_clear(
    where: SE2Pose, to_yaw: float, avoid: Sequence[Footprint], body: RobotBody, margin_m: float
) -> bool:
    """Whether turning in place at `where` from its heading to `to_yaw` stays clear."""
    turn = math.remainder(to_yaw - where.yaw, math.tau)
    steps = max(1, math.ceil(abs(turn) / 0.2))
    for i in range(1, steps + 1):
        pose = SE2Pose(where.x, where.y, where.yaw + turn * i / steps)
        robot = body.footprint(pose, margin_m)
        if any(_overlap(robot, footprint) for footprint in avoid):
            return False
    return True


def _band_clear(
    space: SpaceQuery | None,
    a: SE2Pose,
    b: SE2Pose,
    body: RobotBody,
    *,
    unknown_max: float,
    exempt: Footprint | None = None,
) -> bool:
    """Whether the floor the body sweeps from `a` to `b` (heading along the leg) is inside
    the room and seen free enough: no `OUTSIDE` sample, few `UNKNOWN` ones, at mid height.
    Samples in `exempt` (where the robot stands now: its own camera never sees that
    floor, and it is free) do not count as unknown."""
    if space is None:
        return True
    length = math.hypot(b.x - a.x, b.y - a.y)
    if length < 1e-6:
        return True
    unit = np.array([b.x - a.x, b.y - a.y]) / length
    across = np.array([-unit[1], unit[0]])
    along = np.arange(-body.rear_m, length + body.front_m + 1e-9, 0.1)
    side = np.linspace(-body.half_width_m, body.half_width_m, 5)
    grid = np.array([a.x, a.y]) + along[:, None, None] * unit + side[None, :, None] * across
    points = np.column_stack([grid.reshape(-1, 2), np.full(grid.size // 2, 0.3)])
    labels = np.asarray(space.labels_at(points)).reshape(len(along), len(side))
    if np.any(labels == VoxelLabel.OUTSIDE):
        return False
    unknown = labels == VoxelLabel.UNKNOWN
    if exempt is not None:
        unknown &= (exempt.distance_to(grid.reshape(-1, 2)) > 0.0).reshape(unknown.shape)
    # A wall across the way is a thin row of unknown samples: no slice may be mostly so.
    return float(np.mean(unknown)) <= unknown_max and bool(np.all(unknown.mean(axis=1) < 0.6))


def plan_route(
    start: SE2Pose,
    goal: SE2Pose,
    avoid: Sequence[Footprint],
    body: RobotBody,
    space: SpaceQuery | None = None,
    *,
    margin_m: float = 0.05,
    approach_m: float = 0.6,
    unknown_max: float = 0.05,
) -> list[SE2Pose] | None:
    """The shortest way from `start` to `goal` round the footprints in `avoid`, as
    waypoints (world frame) that end at `goal`; None if there is none.

    A visibility graph: the robot drives straight legs heading along them and turns in
    place at their ends, so waypoints are the corners of the footprints grown by the
    body's turning radius, plus a point `approach_m` short of the goal along its heading
    (to drive into a tight goal instead of turning there). Each leg is checked with the
    body's rectangle against `avoid`, and against the voxel map `space` (walls, unseen
    space) when given. Footprints lower than 5 cm (a cloth, a book) do not count; ones the
    robot already touches at the start or the goal are left out (no way round them).
    """
    avoid = [
        fp
        for fp in avoid
        if fp.z_max_m >= 0.05
        and not _overlap(body.footprint(start, margin_m), fp)
        and not _overlap(body.footprint(goal, margin_m), fp)
    ]
    here = body.footprint(start, 0.1)
    turn_r = math.hypot(max(body.front_m, body.rear_m), body.half_width_m) + margin_m
    heading = np.array([math.cos(goal.yaw), math.sin(goal.yaw)])
    before = np.array([goal.x, goal.y]) - approach_m * heading
    points = [np.array([start.x, start.y]), np.array([goal.x, goal.y]), before]
    signs = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], dtype=np.float64)
    for fp in avoid:
        for corner in fp.center + (signs * (np.asarray(fp.half_m) + turn_r)) @ fp.axes:
            if all(float(other.distance_to(corner)[0]) >= turn_r - 1e-6 for other in avoid):
                points.append(corner)
    START, GOAL = 0, 1

    def yaw_of(i: int, j: int) -> float:
        d = points[j] - points[i]
        return math.atan2(d[1], d[0])

    def leg_ok(i: int, j: int) -> bool:
        yaw = goal.yaw if j == GOAL and i == 2 else yaw_of(i, j)
        a = SE2Pose(float(points[i][0]), float(points[i][1]), yaw)
        b = SE2Pose(float(points[j][0]), float(points[j][1]), yaw)
        if i == START and not _turn_clear(start, yaw, avoid, body, margin_m):
            return False
        if j == GOAL and i != 2 and not _turn_clear(b, goal.yaw, avoid, body, margin_m):
            return False
        if not leg_is_clear(a, b, avoid, body, margin_m=margin_m, step_m=0.15):
            return False
        return _band_clear(space, a, b, body, unknown_max=unknown_max, exempt=here)

    graph = nx.DiGraph()
    for i in range(len(points)):
        for j in range(len(points)):
            if i in (j, GOAL) or j == START:
                continue
            length = float(np.linalg.norm(points[j] - points[i]))
            if length > 1e-6 and leg_ok(i, j):
                graph.add_edge(i, j, weight=length + 0.2)  # a stop and a turn at each end
    if GOAL not in graph or START not in graph:
        return None
    try:
        path = nx.shortest_path(graph, START, GOAL, weight="weight")
    except nx.NetworkXNoPath:
        return None
    route = []
    for i, j in itertools.pairwise(path):
        if j == GOAL:
            route.append(goal)
        else:
            x, y = points[j]
            route.append(SE2Pose(float(x), float(y), yaw_of(i, j)))
    return route


def route_length_m(start: SE2Pose, route: Sequence[SE2Pose]) -> float:
    return _length([start, *route])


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
