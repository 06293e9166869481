"""Frontiers, coverage and the next viewpoint on synthetic maps."""

from __future__ import annotations

import math

import numpy as np
import pytest
from floor_scenes import room, solid, unexplored, wall_with_door

from curiousbot.mapping.floor_grid import FloorCell, FloorGrid, FloorGridConfig
from curiousbot.mapping.frontiers import (
    FrontierConfig,
    coverage,
    find_frontiers,
    next_viewpoint,
    reachable_floor,
    view_gain,
)
from curiousbot.mapping.path_search import PathConfig, PlannedPath, plan_path
from curiousbot.robots.base import SE2Pose

CONFIG = FloorGridConfig(near_field_m=0.0)


def half_seen_room() -> tuple[FloorGrid, SE2Pose]:
    """A 6 x 4 m room seen up to x = 3 m, the robot at its west end facing east."""
    vmap = room(6.0, 4.0)
    unexplored(vmap, (3.0, 0.0), (6.0, 4.0))
    robot = SE2Pose(1.0, 2.0, 0.0)
    return FloorGrid.build(vmap, robot_pose=robot, config=CONFIG), robot


def test_frontier_lies_between_free_and_unexplored() -> None:
    grid, _ = half_seen_room()
    (frontier,) = find_frontiers(grid)
    xs = grid.center_of(frontier.cells)[:, 0]
    assert np.all((xs > 2.9) & (xs < 3.0))
    assert frontier.size == grid.shape[1]  # the whole width of the room
    assert frontier.centroid_xy[1] == pytest.approx(2.0, abs=0.05)
    assert np.all(grid.state[frontier.cells[:, 0], frontier.cells[:, 1]] == FloorCell.FREE)


def test_coverage_is_the_seen_share_of_the_reachable_floor() -> None:
    grid, robot = half_seen_room()
    half = coverage(grid, (robot.x, robot.y))
    assert half.reachable_m2 == pytest.approx(24.0, rel=0.05)  # the whole room, optimistically
    assert half.fraction == pytest.approx(0.5, abs=0.02)
    seen = FloorGrid.build(room(6.0, 4.0), robot_pose=robot, config=CONFIG)
    assert coverage(seen, (robot.x, robot.y)).fraction == pytest.approx(1.0)


def test_floor_behind_a_closed_wall_is_not_reachable_and_does_not_count() -> None:
    vmap = room(6.0, 4.0)
    solid(vmap, (3.0, 0.0), (3.1, 4.0))
    unexplored(vmap, (3.2, 0.0), (6.0, 4.0))
    robot = SE2Pose(1.0, 2.0, 0.0)
    grid = FloorGrid.build(vmap, robot_pose=robot, config=CONFIG)
    floor = reachable_floor(grid, (robot.x, robot.y))
    i, j = grid.cell_of([4.5, 2.0])[0]
    assert not floor[i, j]
    assert coverage(grid, (robot.x, robot.y)).fraction == pytest.approx(1.0)
    assert next_viewpoint(grid, robot) is None


def test_the_next_viewpoint_faces_the_frontier_and_is_reachable() -> None:
    grid, robot = half_seen_room()
    viewpoint = next_viewpoint(grid, robot)
    assert viewpoint is not None
    pose = viewpoint.pose
    assert pose.x < 3.0 - 0.5  # stands on seen floor
    assert math.cos(pose.yaw) > 0.5  # looks east, at the unexplored half
    assert viewpoint.gain_m2 > 1.0
    assert isinstance(plan_path(grid, robot, pose), PlannedPath)


def test_the_room_seen_whole_needs_no_viewpoint() -> None:
    robot = SE2Pose(1.0, 2.0, 0.0)
    grid = FloorGrid.build(room(6.0, 4.0), robot_pose=robot, config=CONFIG)
    assert find_frontiers(grid) == []
    assert next_viewpoint(grid, robot) is None


def test_the_gain_counts_unexplored_floor_in_view_up_to_the_first_obstacle() -> None:
    grid, _ = half_seen_room()
    config = FrontierConfig(view_range_m=2.5)
    east, west = [2.0, 2.0, 0.0], [2.0, 2.0, math.pi]
    gains = view_gain(grid, np.array([east, west]), config)
    assert gains[0] > 1.0 and gains[1] == 0.0
    vmap = room(6.0, 4.0)
    unexplored(vmap, (3.0, 0.0), (6.0, 4.0))
    solid(vmap, (2.7, 0.0), (2.9, 4.0))  # a wall before the frontier hides it
    walled = FloorGrid.build(vmap, config=CONFIG)
    assert view_gain(walled, np.array([east]), config)[0] == 0.0


def test_a_viewpoint_behind_a_doorway_is_reached_through_it() -> None:
    vmap = room(8.0, 4.0)
    wall_with_door(vmap, 3.0, (1.5, 2.7))
    unexplored(vmap, (6.0, 0.0), (8.0, 4.0))  # more than a view's reach from the doorway
    robot = SE2Pose(1.0, 2.0, 0.0)
    grid = FloorGrid.build(vmap, robot_pose=robot, config=CONFIG)
    viewpoint = next_viewpoint(grid, robot)
    assert viewpoint is not None
    assert viewpoint.pose.x > 3.1  # through the door, in the second room
    assert math.cos(viewpoint.pose.yaw) > 0.3
    path = plan_path(grid, robot, viewpoint.pose)
    assert isinstance(path, PlannedPath)
    assert path.length_m > viewpoint.pose.x - robot.x


def test_nearest_and_gain_strategies_differ_on_a_small_near_and_a_large_far_frontier() -> None:
    vmap = room(8.0, 4.0)
    unexplored(vmap, (0.0, 3.3), (1.6, 4.0))  # a small unexplored corner near the robot
    unexplored(vmap, (5.0, 0.0), (8.0, 4.0))  # a large unexplored end, farther off
    robot = SE2Pose(2.0, 1.5, 0.0)
    grid = FloorGrid.build(vmap, robot_pose=robot, config=CONFIG)
    near = next_viewpoint(grid, robot, FrontierConfig(strategy="nearest"))
    gain = next_viewpoint(grid, robot, FrontierConfig(strategy="gain"))
    assert near is not None and gain is not None
    assert near.frontier.centroid_xy[0] < 2.0  # the corner
    assert gain.frontier.centroid_xy[0] > 4.5  # the large end
    assert gain.gain_m2 > near.gain_m2
    assert near.cost_m < gain.cost_m


def test_avoided_poses_are_not_offered_again() -> None:
    grid, robot = half_seen_room()
    first = next_viewpoint(grid, robot)
    assert first is not None
    second = next_viewpoint(grid, robot, avoid=[first.pose])
    assert second is not None
    moved = math.hypot(second.pose.x - first.pose.x, second.pose.y - first.pose.y)
    turned = abs((second.pose.yaw - first.pose.yaw + math.pi) % (2 * math.pi) - math.pi)
    assert moved > 0.4 or turned > 0.6


def test_viewpoints_respect_the_path_config() -> None:
    grid, robot = half_seen_room()
    viewpoint = next_viewpoint(grid, robot, path_config=PathConfig(clearance_weight=0.0))
    assert viewpoint is not None and viewpoint.cost_m > 0.0


def test_a_stop_where_the_body_can_turn_wins_over_a_cramped_one() -> None:
    vmap = room(8.0, 4.0)
    unexplored(vmap, (5.0, 0.0), (8.0, 4.0))
    # a shelf row short of the north wall: its end, next to the wall, sees the most of
    # the frontier but leaves no room to turn (the loop looks around at every stop)
    solid(vmap, (3.6, 0.0), (3.9, 3.0))
    robot = SE2Pose(1.0, 2.0, 0.0)
    grid = FloorGrid.build(vmap, robot_pose=robot, config=CONFIG)
    turn_m = grid.footprint.turn_radius_m

    def room_at(config: FrontierConfig) -> float:
        viewpoint = next_viewpoint(grid, robot, config)
        assert viewpoint is not None
        return float(grid.clearance_at([[viewpoint.pose.x, viewpoint.pose.y]])[0])

    assert room_at(FrontierConfig(cramped_factor=1.0)) < turn_m  # gain alone: cramped
    assert room_at(FrontierConfig()) >= turn_m
