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
    it spans (for what passes over it, like a hand). `oriented` (center, half sizes along
    its own axes, yaw of its first axis), when given, is the tighter rectangle the body's
    checks use: a unit at an oblique yaw fills only part of its axis-aligned bounds."""

    low: Point
    high: Point
    z_low: float = -math.inf
    z_high: float = math.inf
    oriented: tuple[Point, Point, float] | None = None


@dataclass(frozen=True, eq=False)
class Segment2:
    """A thin obstacle from `a` to `b` (a door leaf seen from above); `clearance_m` more
    room the robot's body keeps from it than from other things (where it is, is less
    sure: an estimated leaf's free edge is off by the hinge's error times its length)."""

    a: Point
    b: Point
    clearance_m: float = 0.0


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


def _poses_clear(
    xs: NDArray[np.float64],
    ys: NDArray[np.float64],
    yaws: NDArray[np.float64],
    half_length_m: float,
    half_width_m: float,
    boxes: Iterable[Box2],
    segments: Iterable[Segment2],
    margin_m: float,
) -> bool:
    """Are the robot's rectangles at all these poses clear? Vectorised over the poses:
    boxes by the separating-axis test against the box grown by `margin_m`, segments by
    points every 2 cm along them against the rectangle grown by `margin_m` (and the
    segment's own clearance), with rounded corners."""
    for box in boxes:
        if box.oriented is None:
            half = (np.asarray(box.high) - np.asarray(box.low)) / 2.0 + margin_m
            center = (np.asarray(box.high) + np.asarray(box.low)) / 2.0
            box_yaw = 0.0
        else:
            center, half, box_yaw = box.oriented
            half = np.asarray(half, dtype=np.float64) + margin_m
        # In the box's own frame (axis-aligned there): the robot's offset and heading.
        cb, sb = math.cos(box_yaw), math.sin(box_yaw)
        wx, wy = center[0] - xs, center[1] - ys
        dx, dy = cb * wx + sb * wy, -sb * wx + cb * wy
        c, s = np.cos(yaws - box_yaw), np.sin(yaws - box_yaw)
        ac, as_ = np.abs(c), np.abs(s)
        overlap = (
            (np.abs(dx) <= ac * half_length_m + as_ * half_width_m + half[0])
            & (np.abs(dy) <= as_ * half_length_m + ac * half_width_m + half[1])
            & (np.abs(c * dx + s * dy) <= half_length_m + ac * half[0] + as_ * half[1])
            & (np.abs(-s * dx + c * dy) <= half_width_m + as_ * half[0] + ac * half[1])
        )
        if overlap.any():
            return False
    c, s = np.cos(yaws), np.sin(yaws)
    for segment in segments:
        a, b = np.asarray(segment.a, dtype=np.float64), np.asarray(segment.b, dtype=np.float64)
        count = max(2, math.ceil(float(np.linalg.norm(b - a)) / 0.02) + 1)
        t = np.linspace(0.0, 1.0, count)
        px, py = a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
        dx, dy = px[None, :] - xs[:, None], py[None, :] - ys[:, None]
        local_x = c[:, None] * dx + s[:, None] * dy
        local_y = -s[:, None] * dx + c[:, None] * dy
        out_x = np.maximum(np.abs(local_x) - half_length_m, 0.0)
        out_y = np.maximum(np.abs(local_y) - half_width_m, 0.0)
        if (np.hypot(out_x, out_y) <= margin_m + segment.clearance_m).any():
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
    one = np.array
    return _poses_clear(
        one([pose.x]),
        one([pose.y]),
        one([pose.yaw]),
        half_length_m,
        half_width_m,
        boxes,
        segments,
        margin_m,
    )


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
    s = np.linspace(0.0, 1.0, count)
    if abs(turn) < 1e-3:
        done = [s]
    else:
        done = [s, np.minimum(1.0, 3.0 * s), (s > 0).astype(float), (s >= 1.0).astype(float)]
    xs = np.tile(start.x + s * (goal.x - start.x), len(done))
    ys = np.tile(start.y + s * (goal.y - start.y), len(done))
    yaws = start.yaw + turn * np.concatenate(done)
    return _poses_clear(xs, ys, yaws, half_length_m, half_width_m, boxes, segments, margin_m)


def sight_clear(eye: Point, target: Point, segments: Iterable[Segment2]) -> bool:
    """Does the line of sight from `eye` to `target` (x, y) pass every segment?"""
    e, t = np.asarray(eye, dtype=np.float64)[:2], np.asarray(target, dtype=np.float64)[:2]
    return all(segment_distance(e, t, s.a, s.b) > 0.0 for s in segments)
