"""Planar clearance checks `open` uses near furniture and a swung door."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curiousbot.mapping.labels import VoxelLabel
from curiousbot.robots.base import SE2Pose
from curiousbot.skills.open_approach import space_clear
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


class RoomSpace:
    """A voxel map stand-in: a room y >= 0 (OUTSIDE below), a wall's measured surface in
    its first 4 cm (UNKNOWN), a low slab's surface (UNKNOWN up to `slab_top_m`) across
    x in [2.0, 2.3], free elsewhere."""

    def __init__(self, slab_top_m: float = 0.3) -> None:
        self.slab_top_m = slab_top_m

    def labels_at(self, points_world: np.ndarray) -> np.ndarray:
        p = np.asarray(points_world, dtype=np.float64)
        out = np.full(len(p), VoxelLabel.FREE, dtype=np.uint8)
        out[(p[:, 0] >= 2.0) & (p[:, 0] <= 2.3) & (p[:, 2] <= self.slab_top_m)] = VoxelLabel.UNKNOWN
        out[p[:, 1] < 0.04] = VoxelLabel.UNKNOWN
        out[p[:, 1] < 0.0] = VoxelLabel.OUTSIDE
        return out


def test_a_straight_leg_keeps_off_the_wall_and_its_legs_off_a_low_slab() -> None:
    space = RoomSpace()
    low, high = (0.1, 0.2), (0.45, 0.55)
    start = SE2Pose(0.5, 0.6, 0.0)
    # Along the wall, 0.6 - 0.33 = 0.27 m off it: clear; 0.07 m off it: the 5 cm margin
    # reaches into its surface.
    assert space_clear(space, start, SE2Pose(1.3, 0.6, 0.0), *HALF, 0.05, heights_m=low)
    assert not space_clear(space, start, SE2Pose(1.3, 0.40, 0.0), *HALF, 0.05, heights_m=low)
    # Ending 0.3 m short of the slab: the body's front (0.55 m) hangs over it at its height,
    # the legs (0.47 m) stop short of it.
    goal = SE2Pose(2.0 - 0.3 - 0.47 + 0.2, 0.6, 0.0)  # legs 0.1 m short of the slab
    assert space_clear(space, start, goal, 0.47, 0.33, 0.05, heights_m=low)
    assert space_clear(space, start, goal, 0.55, 0.33, 0.05, heights_m=high)
    assert not space_clear(space, start, SE2Pose(1.6, 0.6, 0.0), 0.47, 0.33, 0.05, heights_m=low)
    # A tall obstacle there meets the body too.
    tall = RoomSpace(slab_top_m=1.0)
    assert not space_clear(tall, start, goal, 0.55, 0.33, 0.05, heights_m=high)


def test_a_straight_leg_may_leave_the_wall_it_starts_against() -> None:
    space = RoomSpace()
    start = SE2Pose(0.5, 0.40, 0.3)  # turned: a corner's margin reaches into the wall
    assert not space_clear(space, SE2Pose(0.5, 0.8, 0.3), start, *HALF, 0.05)  # not into it
    assert space_clear(space, start, SE2Pose(0.5, 0.7, 0.3), *HALF, 0.05, heights_m=(0.1, 0.2))


def test_an_oriented_box_is_checked_by_its_own_rectangle_not_its_bounds() -> None:
    """A 1.0 x 0.2 m slab turned 45 degrees: its axis-aligned bounds (0.85 m square)
    reach the robot standing off its corner, the slab itself does not."""
    yaw = math.pi / 4
    center, half = np.array([2.0, 2.0]), np.array([0.5, 0.1])
    reach = abs(half[0] * math.cos(yaw)) + abs(half[1] * math.sin(yaw))
    low, high = center - reach, center + reach
    slab = Box2(low, high, oriented=(center, half, yaw))
    bounds = Box2(low, high)
    robot = SE2Pose(2.0 + 0.35 + 0.33, 2.0 - 0.35 - 0.33, math.pi / 4)  # off the slab's side
    assert not pose_clear(robot, *HALF, [bounds], margin_m=0.05)
    assert pose_clear(robot, *HALF, [slab], margin_m=0.05)
    # Moved onto the slab's side it is a hit either way.
    onto = SE2Pose(2.0 + 0.2, 2.0 - 0.2, math.pi / 4)
    assert not pose_clear(onto, *HALF, [slab], margin_m=0.05)


def test_a_pose_against_the_wall_does_not_fit_unless_its_own_place_is_exempt() -> None:
    """`space_clear(pose, pose, exempt_start=False)` asks whether the body fits where it
    would stand (a stand the robot is not at yet): 0.07 m off the wall its margin reaches
    the wall's surface; exempt, as for the place the robot stands at, nothing is checked."""
    space = RoomSpace()
    against, clear = SE2Pose(1.0, 0.40, 0.0), SE2Pose(1.0, 0.6, 0.0)
    assert not space_clear(space, against, against, *HALF, 0.05, exempt_start=False)
    assert space_clear(space, against, against, *HALF, 0.05)
    assert space_clear(space, clear, clear, *HALF, 0.05, heights_m=(0.1, 0.2), exempt_start=False)
