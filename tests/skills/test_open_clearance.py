"""Planar clearance checks `open` uses near furniture and a swung door."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curiousbot.robots.base import SE2Pose
from curiousbot.skills.open_clearance import (
    Box2,
    Segment2,
    path_clear,
    pose_clear,
    segment_distance,
    sight_clear,
)

HALF = (0.55, 0.33)  # a 1.1 x 0.66 m robot


def _box(x0: float, y0: float, x1: float, y1: float) -> Box2:
    return Box2(np.array([x0, y0]), np.array([x1, y1]))


def test_a_box_beside_the_robot_is_clear_until_the_margin_reaches_it() -> None:
    box = _box(0.0, 0.40, 1.0, 1.0)  # 7 cm beside the robot's left side
    here = SE2Pose(0.0, 0.0, 0.0)
    assert pose_clear(here, *HALF, [box], margin_m=0.05)
    assert not pose_clear(here, *HALF, [box], margin_m=0.08)


def test_a_turned_robot_reaches_further_along_its_diagonal() -> None:
    box = _box(0.62, -0.1, 1.0, 0.1)  # 7 cm ahead of the nose
    assert pose_clear(SE2Pose(0.0, 0.0, 0.0), *HALF, [box], margin_m=0.0)
    assert pose_clear(SE2Pose(0.0, 0.0, math.pi / 2), *HALF, [box], margin_m=0.0)
    # At 30 degrees a front corner reaches 0.55 cos + 0.33 sin = 0.64 m ahead.
    assert not pose_clear(SE2Pose(0.0, 0.0, math.radians(30)), *HALF, [box], margin_m=0.0)


@pytest.mark.parametrize("yaw", [0.0, 0.7, -2.0])
def test_a_segment_through_the_robot_or_near_it_is_a_hit(yaw: float) -> None:
    here = SE2Pose(1.0, 1.0, yaw)
    through = Segment2(np.array([0.0, 1.0]), np.array([2.0, 1.0]))
    assert not pose_clear(here, *HALF, (), [through])
    far = Segment2(np.array([0.0, 3.0]), np.array([2.0, 3.0]))
    assert pose_clear(here, *HALF, (), [far])
    # Its own clearance adds to the margin.
    near = Segment2(np.array([-1.0, 1.45]), np.array([3.0, 1.45]), clearance_m=0.0)
    facing = SE2Pose(1.0, 1.0, 0.0)
    assert pose_clear(facing, *HALF, (), [near], margin_m=0.05)
    padded = Segment2(near.a, near.b, clearance_m=0.1)
    assert not pose_clear(facing, *HALF, (), [padded], margin_m=0.05)


def test_a_drive_past_a_box_is_clear_and_through_it_is_not() -> None:
    box = _box(1.0, -0.2, 1.4, 0.2)
    start = SE2Pose(0.0, 1.0, 0.0)
    assert path_clear(start, SE2Pose(3.0, 1.0, 0.0), *HALF, [box])
    assert not path_clear(SE2Pose(0.0, 0.0, 0.0), SE2Pose(3.0, 0.0, 0.0), *HALF, [box])


def test_a_turn_on_the_way_is_checked_at_every_pace() -> None:
    """Up past a post with a quarter turn: turned, the robot is narrow enough to pass; a
    base that turns only at the end drives broadside into it."""
    post = _box(0.5, 0.9, 0.6, 1.0)
    turned = SE2Pose(0.0, 0.0, math.pi / 2)
    assert path_clear(turned, SE2Pose(0.0, 1.2, math.pi / 2), *HALF, [post], margin_m=0.0)
    assert not pose_clear(SE2Pose(0.0, 0.95, 0.0), *HALF, [post], margin_m=0.0)
    start, goal = SE2Pose(0.0, 0.0, 0.0), SE2Pose(0.0, 1.2, math.pi / 2)
    assert not path_clear(start, goal, *HALF, [post], margin_m=0.0)


def test_segment_distance_and_sight() -> None:
    a, b = np.array([0.0, 0.0]), np.array([1.0, 0.0])
    assert segment_distance(a, b, np.array([0.5, -1.0]), np.array([0.5, 1.0])) == 0.0
    assert segment_distance(a, b, np.array([2.0, 0.5]), np.array([3.0, 0.5])) == pytest.approx(
        math.hypot(1.0, 0.5)
    )
    door = Segment2(np.array([0.5, -1.0]), np.array([0.5, 1.0]))
    assert not sight_clear(np.array([0.0, 0.0]), np.array([1.0, 0.0]), [door])
    assert sight_clear(np.array([0.0, 2.0]), np.array([1.0, 2.0]), [door])
