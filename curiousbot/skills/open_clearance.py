"""Planar clearance checks for the moves `open` makes near furniture and a swung door.

After a door has swung open, the graph still holds the door where it was last seen
(closed): nothing looks between the pull and the end of the skill. So the skill checks
its own short moves (backing off, walking to where it can see inside) against the
graph's boxes and against the door as the pull left it (a segment from the hinge to the
free edge). Everything is 2-D (x, y) in the world frame; the robot is a rectangle.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from curiousbot.robots.base import SE2Pose

Point = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Box2:
    """An axis-aligned floor rectangle (a node's bounds seen from above) and the heights
    it spans (for what passes over it, like a hand)."""

    low: Point
    high: Point
    z_low: float = -math.inf
    z_high: float = math.inf


@dataclass(frozen=True, eq=False)
class Segment2:
    """A thin obstacle from `a` to `b` (a door leaf seen from above); `clearance_m` more
    room the robot's body keeps from it than from other things (where it is, is less
    sure: an estimated leaf's free edge is off by the hinge's error times its length)."""

    a: Point
    b: Point
    clearance_m: float = 0.0


def footprint(pose: SE2Pose, half_length_m: float, half_width_m: float) -> Point:
    """The 4 corners (4x2) of the robot's rectangle at `pose`."""
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    local = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]], dtype=np.float64)
    local *= [half_length_m, half_width_m]
    return local @ np.array([[c, s], [-s, c]]) + [pose.x, pose.y]


def segment_distance(p0: Point, p1: Point, q0: Point, q1: Point) -> float:
    """Shortest distance between segments p0-p1 and q0-q1."""

    def point_segment(p: Point, a: Point, b: Point) -> float:
        ab = b - a
        t = 0.0 if float(ab @ ab) < 1e-12 else float(np.clip((p - a) @ ab / (ab @ ab), 0, 1))
        return float(np.linalg.norm(p - (a + t * ab)))

    d1, d2 = p1 - p0, q1 - q0
    cross = d1[0] * d2[1] - d1[1] * d2[0]
    if abs(cross) > 1e-12:
        r = q0 - p0
        t = (r[0] * d2[1] - r[1] * d2[0]) / cross
        u = (r[0] * d1[1] - r[1] * d1[0]) / cross
        if 0.0 <= t <= 1.0 and 0.0 <= u <= 1.0:
            return 0.0
    return min(
        point_segment(p0, q0, q1),
        point_segment(p1, q0, q1),
        point_segment(q0, p0, p1),
        point_segment(q1, p0, p1),
    )


def polygon_hits_segment(corners: Point, segment: Segment2, margin_m: float = 0.0) -> bool:
    """Does the segment come within `margin_m` of the convex polygon (or cross it)?"""
    a, b = np.asarray(segment.a, dtype=np.float64), np.asarray(segment.b, dtype=np.float64)
    n = len(corners)
    for i in range(n):
        if (
            segment_distance(corners[i], corners[(i + 1) % n], a, b)
            <= margin_m + segment.clearance_m
        ):
            return True
    return _inside_convex(corners, a)


def _inside_convex(corners: Point, point: Point) -> bool:
    signs = []
    n = len(corners)
    for i in range(n):
        edge = corners[(i + 1) % n] - corners[i]
        rel = point - corners[i]
        signs.append(edge[0] * rel[1] - edge[1] * rel[0])
    return all(s >= 0 for s in signs) or all(s <= 0 for s in signs)


def polygon_hits_box(corners: Point, box: Box2, margin_m: float = 0.0) -> bool:
    """Separating-axis test of a convex polygon against an inflated axis-aligned box."""
    low = np.asarray(box.low, dtype=np.float64) - margin_m
    high = np.asarray(box.high, dtype=np.float64) + margin_m
    if (corners.max(axis=0) < low).any() or (corners.min(axis=0) > high).any():
        return False
    rect = np.array([low, [high[0], low[1]], high, [low[0], high[1]]])
    n = len(corners)
    for i in range(n):
        edge = corners[(i + 1) % n] - corners[i]
        axis = np.array([-edge[1], edge[0]])
        pa, pb = corners @ axis, rect @ axis
        if pa.max() < pb.min() or pb.max() < pa.min():
            return False
    return True


def pose_clear(
    pose: SE2Pose,
    half_length_m: float,
    half_width_m: float,
    boxes: Iterable[Box2] = (),
    segments: Iterable[Segment2] = (),
    margin_m: float = 0.05,
) -> bool:
    """Is the robot's rectangle at `pose` clear of every box and segment by `margin_m`?"""
    corners = footprint(pose, half_length_m, half_width_m)
    if any(polygon_hits_box(corners, box, margin_m) for box in boxes):
        return False
    return not any(polygon_hits_segment(corners, s, margin_m) for s in segments)


def path_clear(
    start: SE2Pose,
    goal: SE2Pose,
    half_length_m: float,
    half_width_m: float,
    boxes: Sequence[Box2] = (),
    segments: Sequence[Segment2] = (),
    margin_m: float = 0.05,
    step_m: float = 0.1,
) -> bool:
    """Is a straight drive from `start` to `goal`, turning on the way, clear? Sampled.

    A base turns and drives at rates of its own, so the heading along the way is not
    known: the turn is checked done in step with the drive, at three times its pace,
    first and last.
    """
    distance = math.hypot(goal.x - start.x, goal.y - start.y)
    turn = math.remainder(goal.yaw - start.yaw, math.tau)
    count = max(2, math.ceil(max(distance / step_m, abs(turn) / 0.2)) + 1)
    paces = (1.0,) if abs(turn) < 1e-3 else (1.0, 3.0, math.inf, 0.0)
    for pace in paces:
        for k in range(count):
            s = k / (count - 1)
            if pace == 0.0:
                done = 1.0 if s >= 1.0 else 0.0
            else:
                done = 1.0 if math.isinf(pace) and s > 0 else min(1.0, pace * s)
            pose = SE2Pose(
                start.x + s * (goal.x - start.x),
                start.y + s * (goal.y - start.y),
                start.yaw + done * turn,
            )
            if not pose_clear(pose, half_length_m, half_width_m, boxes, segments, margin_m):
                return False
    return True


def sight_clear(eye: Point, target: Point, segments: Iterable[Segment2]) -> bool:
    """Does the line of sight from `eye` to `target` (x, y) pass every segment?"""
    e, t = np.asarray(eye, dtype=np.float64)[:2], np.asarray(target, dtype=np.float64)[:2]
    return all(segment_distance(e, t, s.a, s.b) > 0.0 for s in segments)
