"""Paths on the floor grid: through doorways, around boxes, for a long, narrow body."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from floor_scenes import graph_with, room, solid, unexplored, wall_with_door

from curiousbot.mapping.floor_grid import FloorGrid, FloorGridConfig
from curiousbot.mapping.path_search import (
    PathConfig,
    PathFailure,
    PlannedPath,
    cost_to_go,
    plan_path,
    pose_free,
    segment_free,
    slide_free,
    turn_free,
)
from curiousbot.robots.base import SE2Pose

NO_NEAR_FIELD = FloorGridConfig(near_field_m=0.0)


def build(vmap, graph=None, pose=None) -> FloorGrid:  # type: ignore[no-untyped-def]
    return FloorGrid.build(vmap, graph, robot_pose=pose, config=NO_NEAR_FIELD)


def assert_drivable(grid: FloorGrid, start: SE2Pose, path: PlannedPath) -> None:
    """Every segment is clear for the body with its heading along it (or, a slide, with
    the heading held and the body swept that way clear), every turn too."""
    here, heading = np.array([start.x, start.y]), start.yaw
    waypoints = list(path.waypoints)
    if not pose_free(grid, start.x, start.y, start.yaw):
        # An escape: straight along the heading to where the body fits.
        first = waypoints.pop(0)
        assert first.yaw == pytest.approx(start.yaw)
        assert pose_free(grid, first.x, first.y, first.yaw)
        here = np.array([first.x, first.y])
    for waypoint in waypoints:
        assert turn_free(grid, float(here[0]), float(here[1]), heading, waypoint.yaw, 0.05)
        there = np.array([waypoint.x, waypoint.y])
        if np.linalg.norm(there - here) > 1e-6:
            direction = math.atan2(*(there - here)[::-1])
            off = abs((waypoint.yaw - direction + math.pi) % (2 * math.pi) - math.pi)
            if min(off, math.pi - off) < 1e-6:  # the heading lies along the segment
                assert segment_free(grid, here, there)
            else:  # a slide holding the heading it turned to
                assert slide_free(grid, here, there, waypoint.yaw)
        here, heading = there, waypoint.yaw
    assert turn_free(grid, float(here[0]), float(here[1]), heading, path.goal.yaw, 0.05)
    assert np.allclose(here, [path.goal.x, path.goal.y])


def crossings(path: PlannedPath, start: SE2Pose, x_m: float) -> list[float]:
    """The y where the path crosses the line x = x_m."""
    points = [(start.x, start.y)] + [(w.x, w.y) for w in path.waypoints]
    ys = []
    for (x0, y0), (x1, y1) in itertools.pairwise(points):
        if (x0 - x_m) * (x1 - x_m) < 0:
            ys.append(y0 + (y1 - y0) * (x_m - x0) / (x1 - x0))
    return ys


def test_the_path_goes_through_the_doorway() -> None:
    vmap = room(6.0, 4.0)
    wall_with_door(vmap, 3.0, (2.6, 3.6))
    start, goal = SE2Pose(1.2, 1.0, 0.0), SE2Pose(4.8, 1.0, 0.0)
    grid = build(vmap, pose=start)
    path = plan_path(grid, start, goal)
    assert isinstance(path, PlannedPath), path
    (y,) = crossings(path, start, 3.05)
    assert 2.6 + 0.33 < y < 3.6 - 0.33  # the body passes inside the door frame
    assert_drivable(grid, start, path)
    assert path.length_m > 3.6  # the detour, not the straight 3.6 m line


def test_a_doorway_narrower_than_the_body_is_no_way_through() -> None:
    vmap = room(6.0, 4.0)
    wall_with_door(vmap, 3.0, (2.6, 3.3))  # 0.7 m: wider than the body, not its margins
    start = SE2Pose(1.2, 1.0, 0.0)
    path = plan_path(build(vmap, pose=start), start, SE2Pose(4.8, 1.0, 0.0))
    assert isinstance(path, PathFailure)
    assert path.reason in ("unreachable", "goal_blocked")


def test_the_path_goes_around_a_box_in_the_way() -> None:
    vmap = room(6.0, 4.0)
    graph = graph_with(("large_box", (2.7, 1.4, 0.0), (3.3, 2.6, 0.55)))
    start, goal = SE2Pose(1.0, 2.0, 0.0), SE2Pose(5.0, 2.0, 0.0)
    grid = build(vmap, graph, start)
    assert not segment_free(grid, np.array([1.0, 2.0]), np.array([5.0, 2.0]))
    path = plan_path(grid, start, goal)
    assert isinstance(path, PlannedPath), path
    (y,) = crossings(path, start, 3.0)
    assert y < 1.4 - 0.33 or y > 2.6 + 0.33
    assert_drivable(grid, start, path)


def test_an_open_straight_line_is_one_segment() -> None:
    vmap = room(6.0, 4.0)
    start, goal = SE2Pose(1.0, 2.0, 0.0), SE2Pose(5.0, 2.0, math.pi / 2)
    grid = build(vmap, pose=start)
    path = plan_path(grid, start, goal)
    assert isinstance(path, PlannedPath)
    assert len(path.waypoints) == 1
    assert path.length_m == pytest.approx(4.0)


def test_a_goal_inside_an_obstacle_moves_to_the_nearest_reachable_pose() -> None:
    vmap = room(6.0, 4.0)
    graph = graph_with(("cabinet", (4.8, 1.5, 0.0), (6.0, 2.5, 0.8)))
    start = SE2Pose(1.0, 2.0, 0.0)
    grid = build(vmap, graph, start)
    # The goal's body would reach 0.1 m into the cabinet: moved back within tolerance.
    goal = SE2Pose(4.8 - 0.56, 2.0, 0.0)
    path = plan_path(grid, start, goal)
    assert isinstance(path, PlannedPath), path
    assert 0.0 < path.goal_moved_m <= 0.25
    assert path.goal.x < goal.x
    assert pose_free(grid, path.goal.x, path.goal.y, path.goal.yaw)
    assert_drivable(grid, start, path)
    # Deep inside the cabinet is beyond the tolerance.
    deep = plan_path(grid, start, SE2Pose(5.4, 2.0, 0.0))
    assert isinstance(deep, PathFailure) and deep.reason == "goal_blocked"
    strict = plan_path(grid, start, goal, PathConfig(goal_tolerance_m=0.0))
    assert isinstance(strict, PathFailure)


def test_a_goal_reaching_into_unexplored_space_moves_back_onto_seen_floor() -> None:
    vmap = room(6.0, 4.0)
    unexplored(vmap, (4.5, 0.0), (6.0, 4.0))
    start = SE2Pose(1.0, 2.0, 0.0)
    grid = build(vmap, pose=start)
    path = plan_path(grid, start, SE2Pose(4.5 - 0.56 - 0.05, 2.0, 0.0))
    assert isinstance(path, PlannedPath), path
    assert 0.0 < path.goal_moved_m <= 0.25
    assert path.goal.x + 0.56 + 0.1 <= 4.5 + 0.02


def test_a_corridor_fits_the_body_lengthwise_but_not_across() -> None:
    vmap = room(6.0, 4.0)
    solid(vmap, (0.0, 0.0), (6.0, 1.5))
    solid(vmap, (0.0, 2.5), (6.0, 4.0))  # a 1.0 m corridor along x
    start = SE2Pose(1.0, 2.0, 0.0)
    grid = build(vmap, pose=start)
    assert pose_free(grid, 3.0, 2.0, 0.0)
    assert not pose_free(grid, 3.0, 2.0, math.pi / 2)
    assert not turn_free(grid, 3.0, 2.0, 0.0, math.pi, 0.05)
    along = plan_path(grid, start, SE2Pose(5.0, 2.0, 0.0))
    assert isinstance(along, PlannedPath)
    assert_drivable(grid, start, along)
    across = plan_path(grid, start, SE2Pose(5.0, 2.0, math.pi / 2))
    assert isinstance(across, PathFailure)
    # Facing back down the corridor: the robot backs into the goal.
    back = plan_path(grid, start, SE2Pose(1.8, 2.0, math.pi))
    assert isinstance(back, PathFailure) or all(
        abs(abs(w.yaw) - math.pi) < 1e-6 for w in back.waypoints
    )


def test_a_robot_facing_a_cabinet_backs_off_before_it_turns() -> None:
    vmap = room(6.0, 4.0)
    graph = graph_with(("cabinet", (3.0, 1.5, 0.0), (3.5, 2.5, 0.8)))
    start = SE2Pose(3.0 - 0.56 - 0.05, 2.0, 0.0)  # front 5 cm from the cabinet
    grid = build(vmap, graph, start)
    assert not pose_free(grid, start.x, start.y, start.yaw)
    path = plan_path(grid, start, SE2Pose(1.0, 2.0, math.pi))
    assert isinstance(path, PlannedPath), path
    first = path.waypoints[0]
    assert first.yaw == pytest.approx(start.yaw)  # no turn before the first move
    assert first.x < start.x and first.y == pytest.approx(start.y)  # straight back
    assert pose_free(grid, first.x, first.y, first.yaw)


def test_a_robot_between_a_cabinet_ahead_and_a_box_behind_steps_sideways() -> None:
    vmap = room(6.0, 4.0)
    # facing a cabinet, a flipped box just behind: neither way along the heading is free
    start = SE2Pose(3.0, 2.0, math.pi / 2)
    graph = graph_with(
        ("cabinet", (2.7, 2.0 + 0.56 + 0.05, 0.0), (3.3, 3.2, 0.8)),
        ("box", (2.85, 2.0 - 0.56 - 0.3, 0.0), (3.15, 2.0 - 0.6, 0.3)),
    )
    grid = build(vmap, graph, start)
    assert not pose_free(grid, start.x, start.y, start.yaw)
    path = plan_path(grid, start, SE2Pose(1.0, 1.0, math.pi))
    assert isinstance(path, PlannedPath), path
    first = path.waypoints[0]
    assert first.yaw == pytest.approx(start.yaw)  # no turn before the first move
    assert first.y == pytest.approx(start.y) and abs(first.x - start.x) > 0.1  # sideways
    assert pose_free(grid, first.x, first.y, first.yaw)


def test_a_robot_in_a_niche_it_cannot_turn_in_slides_out_sideways() -> None:
    vmap = room(6.0, 4.0)
    # a niche 1.4 m wide and 1.0 m deep, open to the south: the body fits across it facing
    # east, but turning needs 1.5 m and neither way along the heading leads out
    solid(vmap, (2.2, 2.5), (2.3, 4.0))
    solid(vmap, (3.7, 2.5), (3.8, 4.0))
    start = SE2Pose(3.0, 3.5, 0.0)
    grid = build(vmap, pose=start)
    assert pose_free(grid, start.x, start.y, start.yaw)
    assert not turn_free(grid, start.x, start.y, 0.0, math.pi / 2, 0.05)
    goal = SE2Pose(3.0, 1.0, -math.pi / 2)
    path = plan_path(grid, start, goal)
    assert isinstance(path, PlannedPath), path
    assert_drivable(grid, start, path)
    first = path.waypoints[0]
    assert first.yaw == pytest.approx(start.yaw)  # slid, holding the heading
    assert first.y < 2.6  # out of the niche
    assert isinstance(plan_path(grid, start, goal, PathConfig(sideways_max_m=0.0)), PathFailure)


def test_a_goal_between_two_boxes_is_reached_by_turning_nearby_and_sliding_in() -> None:
    vmap = room(6.0, 4.0)
    # facing south between a box ahead and one behind: no room to turn there, nor to
    # drive in along the heading; the body turns in the open and slides in sideways
    graph = graph_with(
        ("box", (2.6, 0.8, 0.0), (3.4, 1.3, 0.5)),
        ("box", (2.6, 2.75, 0.0), (3.4, 3.2, 0.5)),
    )
    start = SE2Pose(5.0, 2.0, math.pi)
    goal = SE2Pose(3.0, 2.0, -math.pi / 2)
    grid = build(vmap, graph, start)
    assert pose_free(grid, goal.x, goal.y, goal.yaw)
    assert not turn_free(grid, goal.x, goal.y, math.pi, goal.yaw, 0.05)
    path = plan_path(grid, start, goal)
    assert isinstance(path, PlannedPath), path
    assert path.goal_moved_m == 0.0
    assert_drivable(grid, start, path)
    assert path.waypoints[-1].yaw == pytest.approx(goal.yaw)  # slid in, already facing
    strict = PathConfig(sideways_max_m=0.0, goal_tolerance_m=0.0)
    assert isinstance(plan_path(grid, start, goal, strict), PathFailure)


def test_a_robot_turned_askew_in_a_doorway_turns_back_into_line_first() -> None:
    vmap = room(6.0, 4.0)
    wall_with_door(vmap, 3.0, (1.5, 2.5))
    # its corners against the jambs, a box ahead and one behind along its heading
    start = SE2Pose(3.05, 2.0, 0.5)
    graph = graph_with(
        ("box", (3.9, 2.3, 0.0), (4.3, 3.0, 0.5)),
        ("box", (1.8, 1.0, 0.0), (2.2, 1.7, 0.5)),
    )
    grid = build(vmap, graph, start)
    assert not pose_free(grid, start.x, start.y, start.yaw)
    goal = SE2Pose(5.0, 2.0, 0.0)
    path = plan_path(grid, start, goal)
    assert isinstance(path, PlannedPath), path
    first = path.waypoints[0]
    assert (first.x, first.y) == (start.x, start.y)  # a turn in place, nearer the gap's line
    assert abs(first.yaw) < start.yaw
    assert pose_free(grid, first.x, first.y, first.yaw)
    no_turn = PathConfig(max_turn_escape_rad=0.0)
    assert isinstance(plan_path(grid, start, goal, no_turn), PathFailure)


def test_a_start_overlapping_an_obstacle_by_rounding_still_plans() -> None:
    vmap = room(6.0, 4.0)
    start = SE2Pose(2.0, 2.0, 0.3)
    # A box whose noisy edge reaches 2 cm under the robot's side.
    graph = graph_with(("box", (1.6, 2.0 + 0.33 - 0.02, 0.0), (2.4, 2.9, 0.3)))
    grid = build(vmap, graph, start)
    path = plan_path(grid, start, SE2Pose(4.5, 1.0, 0.0))
    assert isinstance(path, PlannedPath), path


def test_no_path_when_the_goal_is_walled_off() -> None:
    vmap = room(6.0, 4.0)
    solid(vmap, (3.0, 0.0), (3.1, 4.0))
    start = SE2Pose(1.0, 2.0, 0.0)
    path = plan_path(build(vmap, pose=start), start, SE2Pose(5.0, 2.0, 0.0))
    assert isinstance(path, PathFailure) and path.reason == "goal_blocked"


def test_cost_to_go_is_finite_where_the_robot_can_go() -> None:
    vmap = room(6.0, 4.0)
    solid(vmap, (3.0, 0.0), (3.1, 4.0))
    start = SE2Pose(1.0, 2.0, 0.0)
    grid = build(vmap, pose=start)
    costs = cost_to_go(grid, (1.0, 2.0), PathConfig(clearance_weight=0.0))
    i, j = grid.cell_of([2.0, 2.0])[0]
    assert costs[i, j] == pytest.approx(1.0, abs=0.05)  # a metre of straight floor
    k, m = grid.cell_of([5.0, 2.0])[0]
    assert math.isinf(costs[k, m])


@pytest.mark.parametrize("seed", range(8))
def test_random_clutter_paths_are_drivable(seed: int) -> None:
    """Property: whatever the clutter, a found path keeps the body clear all the way."""
    rng = np.random.default_rng(seed)
    vmap = room(6.0, 5.0)
    boxes = []
    for _ in range(6):
        low = rng.uniform([1.5, 0.2], [4.5, 4.3])
        size = rng.uniform(0.2, 0.8, size=2)
        boxes.append(("box", (*low, 0.0), (*(low + size), 0.6)))
    graph = graph_with(*boxes)
    start, goal = SE2Pose(0.7, 2.5, rng.uniform(-3, 3)), SE2Pose(5.4, 2.5, rng.uniform(-3, 3))
    grid = build(vmap, graph, start)
    path = plan_path(grid, start, goal)
    if isinstance(path, PlannedPath):
        assert_drivable(grid, start, path)
    else:
        assert path.reason in ("unreachable", "goal_blocked")
