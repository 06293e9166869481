"""`PathNavigator`: planning on the map, driving segment by segment, replanning, failures.

Most tests drive a kinematic stand-in robot (exact motion, an odometry frame offset from
the world, optional obstacles the map does not know); the sim tests drive the simulated
robot through furnished rooms and count its contacts with anything but the floor.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.mapping.voxel_map import VoxelMap
from curiousbot.robots.base import MotionResult, SE2Pose
from curiousbot.skills.base import FailureReason, Navigator, RouteQuery
from curiousbot.skills.navigation import MotionConfig, NavigationConfig, PathNavigator

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "mapping"))
from floor_scenes import graph_with, room, solid, wall_with_door

LENGTH, WIDTH = 1.12, 0.66


def _compose(a: SE2Pose, b: SE2Pose) -> SE2Pose:
    return SE2Pose.from_matrix(a.matrix() @ b.matrix())


def body_points(pose: SE2Pose) -> np.ndarray:
    """Points on and inside the body rectangle at a pose (world xy)."""
    u, v = np.meshgrid(
        np.linspace(-LENGTH / 2, LENGTH / 2, 12), np.linspace(-WIDTH / 2, WIDTH / 2, 7)
    )
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    return np.stack([pose.x + c * u - s * v, pose.y + s * u + c * v], axis=-1).reshape(-1, 2)


def inside(points: np.ndarray, box: tuple[float, float, float, float]) -> bool:
    x0, y0, x1, y1 = box
    return bool(
        np.any(
            (points[:, 0] > x0) & (points[:, 0] < x1) & (points[:, 1] > y0) & (points[:, 1] < y1)
        )
    )


@dataclass
class KinematicRobot:
    """Moves exactly (straight line, turning on the way) unless its body would enter a
    hidden box, where it stops and pushes until the timeout, as the sim robot does."""

    pose_world: SE2Pose
    world_T_odom_pose: SE2Pose = field(default_factory=lambda: SE2Pose(0.0, 0.0, 0.0))
    hidden: list[tuple[float, float, float, float]] = field(default_factory=list)
    speed_mps: float = 0.5
    yaw_rate_rps: float = 0.8
    commands: list[tuple[SE2Pose, float]] = field(default_factory=list)  # world goal, timeout
    trace: list[SE2Pose] = field(default_factory=list)

    def world_T_odom(self) -> np.ndarray:
        return self.world_T_odom_pose.matrix()

    def odometry(self) -> SE2Pose:
        odom_T_world = np.linalg.inv(self.world_T_odom())
        return SE2Pose.from_matrix(odom_T_world @ self.pose_world.matrix())

    def move_base(self, goal: SE2Pose, timeout_s: float = 20.0) -> MotionResult:
        goal_world = _compose(self.world_T_odom_pose, goal)
        self.commands.append((goal_world, timeout_s))
        start = self.pose_world
        turn = (goal_world.yaw - start.yaw + math.pi) % (2 * math.pi) - math.pi
        dist = math.hypot(goal_world.x - start.x, goal_world.y - start.y)
        steps = max(2, math.ceil(dist / 0.01), math.ceil(abs(turn) / 0.01))
        for k in range(1, steps + 1):
            t = k / steps
            pose = SE2Pose(
                start.x + t * (goal_world.x - start.x),
                start.y + t * (goal_world.y - start.y),
                start.yaw + t * turn,
            )
            if any(inside(body_points(pose), box) for box in self.hidden):
                return MotionResult(False, "timeout (pushing)", dist * (1 - t), timeout_s)
            self.pose_world = pose
            self.trace.append(pose)
        duration = max(dist / self.speed_mps, abs(turn) / self.yaw_rate_rps)
        if duration > timeout_s:
            return MotionResult(False, "timeout", 0.0, timeout_s)
        return MotionResult(True, "reached", 0.0, duration)


def navigator(
    robot: KinematicRobot,
    vmap: VoxelMap,
    graph: ObjectGraph | None = None,
    config: NavigationConfig | None = None,
) -> PathNavigator:
    return PathNavigator(robot, robot.world_T_odom, vmap, graph, config)  # type: ignore[arg-type]


def test_it_is_a_navigator() -> None:
    robot = KinematicRobot(SE2Pose(1.0, 2.0, 0.0))
    assert isinstance(navigator(robot, room(6.0, 4.0)), Navigator)


def test_go_to_turns_then_drives_each_segment_and_ends_at_the_goal_heading() -> None:
    robot = KinematicRobot(SE2Pose(1.0, 1.0, 0.0))
    goal = SE2Pose(4.5, 3.0, -math.pi / 2)
    result = navigator(robot, room(6.0, 4.0)).go_to(goal)
    assert result.success, result.message
    assert result.reason is None
    end = robot.pose_world
    assert math.hypot(end.x - goal.x, end.y - goal.y) < 0.02
    assert abs(end.yaw - goal.yaw) < 1e-6
    # Every command either turns in place or drives holding the heading it turned to.
    previous = SE2Pose(1.0, 1.0, 0.0)
    for command, _ in robot.commands:
        moved = math.hypot(command.x - previous.x, command.y - previous.y) > 1e-6
        turned = abs((command.yaw - previous.yaw + math.pi) % (2 * math.pi) - math.pi) > 1e-6
        assert not (moved and turned), (previous, command)
        if moved:
            heading = math.atan2(command.y - previous.y, command.x - previous.x)
            off = abs((command.yaw - heading + math.pi) % (2 * math.pi) - math.pi)
            assert min(off, math.pi - off) < 1e-6  # along the segment (or backwards)
        previous = command
    assert len(robot.commands) >= 3  # a turn, a drive, the final turn


def test_goals_are_world_poses_commanded_through_the_odometry_correction() -> None:
    drift = SE2Pose(0.3, -0.2, 0.1)  # world <- odometry
    robot = KinematicRobot(SE2Pose(1.0, 1.0, 0.0), world_T_odom_pose=drift)
    goal = SE2Pose(4.0, 2.5, 0.5)
    result = navigator(robot, room(6.0, 4.0)).go_to(goal)
    assert result.success, result.message
    assert math.hypot(robot.pose_world.x - goal.x, robot.pose_world.y - goal.y) < 0.02
    assert result.position_error_m < 0.02


def test_the_robot_drives_through_the_doorway_without_touching_the_wall() -> None:
    vmap = room(6.0, 4.0)
    wall_with_door(vmap, 3.0, (2.5, 3.6))
    walls = [(3.0, 0.0, 3.1, 2.5), (3.0, 3.6, 3.1, 4.0)]
    robot = KinematicRobot(SE2Pose(1.2, 1.0, 0.0), hidden=list(walls))
    result = navigator(robot, vmap).go_to(SE2Pose(4.8, 1.0, 0.0))
    assert result.success, result.message
    assert result.replans == 0
    assert all(not inside(body_points(p), wall) for p in robot.trace for wall in walls)
    assert any(p.x > 3.1 for p in robot.trace) and any(p.x < 3.0 for p in robot.trace)


def test_furniture_in_the_graph_is_driven_around() -> None:
    vmap = room(6.0, 4.0)
    table = (2.5, 1.2, 3.5, 2.8)
    graph = graph_with(("table", (2.5, 1.2, 0.0), (3.5, 2.8, 0.45)))
    robot = KinematicRobot(SE2Pose(1.0, 2.0, 0.0), hidden=[table])
    result = navigator(robot, vmap, graph).go_to(SE2Pose(5.0, 2.0, 0.0))
    assert result.success, result.message
    assert result.path_length_m > 4.0
    assert all(not inside(body_points(p), table) for p in robot.trace)


def test_a_step_that_stops_short_marks_an_obstacle_and_replans_around_it() -> None:
    post = (2.9, 1.9, 3.1, 2.1)  # not in the map
    robot = KinematicRobot(SE2Pose(1.0, 2.0, 0.0), hidden=[post])
    looks: list[int] = []
    nav = navigator(robot, room(6.0, 4.0))
    nav.perceive = lambda: looks.append(1)
    result = nav.go_to(SE2Pose(5.0, 2.0, 0.0))
    assert result.success, result.message
    assert result.replans >= 1
    assert len(looks) == result.replans  # one look before each replan
    assert math.hypot(robot.pose_world.x - 5.0, robot.pose_world.y - 2.0) < 0.02
    # The push against the post lasted one step's timeout, not the robot's own 20 s.
    blocked = [t for _, t in robot.commands]
    assert max(blocked) < 15.0


def test_an_unknown_wall_across_the_room_fails_as_blocked_after_the_replans() -> None:
    wall = (2.9, 0.0, 3.1, 4.0)
    robot = KinematicRobot(SE2Pose(1.0, 2.0, 0.0), hidden=[wall])
    config = NavigationConfig(motion=MotionConfig(max_replans=2))
    result = navigator(robot, room(6.0, 4.0), config=config).go_to(SE2Pose(5.0, 2.0, 0.0))
    assert not result.success
    assert result.reason in (FailureReason.BLOCKED, FailureReason.UNREACHABLE)
    assert result.message.split(":")[0] == result.reason.value
    assert robot.pose_world.x < 2.9
    assert result.path_length_m > 1.0  # what it drove before it stopped counts


def test_a_walled_off_goal_is_unreachable_and_the_robot_stays() -> None:
    vmap = room(6.0, 4.0)
    solid(vmap, (3.0, 0.0), (3.1, 4.0))
    robot = KinematicRobot(SE2Pose(1.0, 2.0, 0.0))
    result = navigator(robot, vmap).go_to(SE2Pose(5.0, 2.0, 0.0))
    assert not result.success
    assert result.reason is FailureReason.UNREACHABLE
    assert result.message.startswith("unreachable:")
    assert robot.commands == []


def test_path_lengths_rank_goals_by_the_way_there_without_moving() -> None:
    vmap = room(6.0, 4.0)
    solid(vmap, (3.0, 0.0), (3.1, 2.4))  # a wall with a gap at its north end
    robot = KinematicRobot(SE2Pose(1.0, 1.0, 0.0))
    nav = navigator(robot, vmap)
    assert isinstance(nav, RouteQuery)
    near, round_the_wall, walled_in = nav.path_lengths_m(
        [SE2Pose(2.0, 1.0, 0.0), SE2Pose(4.5, 1.0, 0.0), SE2Pose(3.05, 1.0, 0.0)]
    )
    assert near == pytest.approx(1.0, abs=0.1)
    assert round_the_wall is not None and round_the_wall > 4.0  # round the wall's end
    assert walled_in is None  # the goal is inside the wall
    assert robot.commands == []  # nothing moved
    assert nav.path_lengths_m([]) == []


def test_running_out_of_time_is_a_timeout() -> None:
    robot = KinematicRobot(SE2Pose(1.0, 2.0, 0.0))
    result = navigator(robot, room(6.0, 4.0)).go_to(SE2Pose(5.0, 2.0, 0.0), timeout_s=3.0)
    assert not result.success
    assert result.reason is FailureReason.TIMEOUT
    assert result.duration_s <= 3.0 + 1e-9


def test_segment_timeouts_are_proportional_to_their_length() -> None:
    robot = KinematicRobot(SE2Pose(0.8, 2.0, 0.0))
    motion = MotionConfig(max_step_m=10.0)
    result = navigator(robot, room(6.0, 4.0), config=NavigationConfig(motion=motion)).go_to(
        SE2Pose(5.2, 2.0, 0.0)
    )
    assert result.success
    ((_, timeout),) = robot.commands
    expected = motion.timeout_factor * 4.4 / motion.speed_mps + motion.timeout_slack_s
    assert timeout == pytest.approx(expected, rel=0.01)


def test_long_segments_are_driven_in_checked_steps() -> None:
    robot = KinematicRobot(SE2Pose(0.8, 2.0, 0.0))
    config = NavigationConfig(motion=MotionConfig(max_step_m=1.0))
    result = navigator(robot, room(6.0, 4.0), config=config).go_to(SE2Pose(5.2, 2.0, 0.0))
    assert result.success
    assert len(robot.commands) == 5  # 4.4 m in 1 m steps at most


def test_facing_pose_stands_in_range_and_faces_the_point() -> None:
    vmap = room(6.0, 4.0)
    graph = graph_with(("cabinet", (4.5, 1.5, 0.0), (5.0, 2.5, 0.8)))
    robot = KinematicRobot(SE2Pose(1.0, 1.0, 0.0))
    nav = navigator(robot, vmap, graph)
    handle = (4.45, 2.0)
    pose = nav.facing_pose(handle, (0.85, 1.0), direction_rad=math.pi, max_angle_rad=0.3)
    assert pose is not None
    distance = math.hypot(pose.x - handle[0], pose.y - handle[1])
    assert 0.85 - 1e-6 <= distance <= 1.0 + 1e-6
    bearing = math.atan2(handle[1] - pose.y, handle[0] - pose.x)
    assert abs((bearing - pose.yaw + math.pi) % (2 * math.pi) - math.pi) < 1e-6
    assert pose.x < handle[0]
    result = nav.go_to(pose)
    assert result.success, result.message
    assert nav.facing_pose(handle, (0.1, 0.2)) is None  # the body cannot stand that close


def test_from_constructor_reads_the_current_map_and_graph() -> None:
    @dataclass
    class Constructor:
        space_map: VoxelMap
        graph: ObjectGraph

    vmap = room(6.0, 4.0)
    constructor = Constructor(vmap, graph_with())
    robot = KinematicRobot(SE2Pose(1.0, 2.0, 0.0))
    nav = PathNavigator.from_constructor(robot, constructor, robot.world_T_odom)  # type: ignore[arg-type]
    assert nav.go_to(SE2Pose(5.0, 2.0, 0.0)).success
    constructor.graph = graph_with(("sofa", (3.0, 0.0, 0.0), (3.5, 4.0, 0.8)))  # replaced
    assert nav.go_to(SE2Pose(1.0, 2.0, math.pi)).reason is FailureReason.UNREACHABLE


def test_next_viewpoint_and_coverage_through_the_navigator() -> None:
    from floor_scenes import unexplored

    vmap = room(6.0, 4.0)
    unexplored(vmap, (3.5, 0.0), (6.0, 4.0))
    robot = KinematicRobot(SE2Pose(1.0, 2.0, 0.0))
    nav = navigator(robot, vmap)
    assert nav.coverage().fraction < 0.7
    first = nav.next_viewpoint()
    assert first is not None
    assert nav.last_viewpoint is not None and nav.last_viewpoint.gain_m2 > 0.0
    again = nav.next_viewpoint()  # the first is not handed out twice
    assert again != first
    nav.forget_viewpoints()
    assert nav.next_viewpoint() == first
    assert nav.go_to(first).success


# -- in the simulator ---------------------------------------------------------------------
@pytest.mark.sim
@pytest.mark.parametrize("scene", ["household", "push_boxes"])
def test_frontier_exploration_drives_the_sim_robot_without_touching_anything(scene: str) -> None:
    """Frontier viewpoints, driven to with the path navigator, looked around from: the
    reachable room is covered and the robot touches nothing but the floor on the way."""
    from curiousbot.agent import SurveyConfig

    from .harness import skill_bench

    with skill_bench(scene, 0, width=320, height=240, navigator="path") as bench:
        nav = bench.context.navigator
        assert isinstance(nav, PathNavigator)
        start = nav.coverage().fraction
        driven = 0.0
        for _ in range(6):
            viewpoint = nav.next_viewpoint()
            if viewpoint is None:
                break
            result = nav.go_to(viewpoint)
            driven += result.path_length_m
            assert result.success or result.reason is not None, result.message
            bench.explorer.survey(SurveyConfig(headings=3))
        covered = nav.coverage().fraction
        assert bench.contacts.touched == {}
        assert covered > max(0.9, start + 0.1)
        # It walked; how far depends on which frontier comes first (push_boxes seed 0
        # covered its room after 0.94 m once objects at rest sleep and the base turns faster).
        assert driven > 0.5
        # The count is live: driving straight at the far wall, bypassing the planner, touches.
        here = bench.robot.odometry()
        bench.robot.move_base(SE2Pose(here.x, here.y + 6.0, math.pi / 2), 10.0)
        assert bench.contacts.total > 0


def test_the_floor_the_robot_drove_over_counts_as_seen() -> None:
    from floor_scenes import unexplored

    vmap = room(6.0, 4.0)
    unexplored(vmap, (0.0, 1.2), (2.0, 2.8))  # the blind spot around the start
    robot = KinematicRobot(SE2Pose(1.0, 2.0, 0.0))
    nav = navigator(robot, vmap)
    before = nav.coverage().fraction
    assert nav.go_to(SE2Pose(4.5, 2.0, 0.0)).success
    after = nav.coverage().fraction
    grid = nav.floor_grid()
    i, j = grid.cell_of([1.5, 2.0])[0]
    assert grid.state[i, j] == 1  # FloorCell.FREE: the body drove over it
    assert after > before


def test_a_gap_too_narrow_for_the_margin_is_driven_with_the_tight_one() -> None:
    """A wall with a 0.9 m gap: the 0.66 m body with its 0.1 m margin each side does not
    pass, with 0.05 m it does; with no tight margin the goal is unreachable."""
    vmap = room(6.0, 4.0)
    solid(vmap, (3.0, 0.0), (3.1, 1.55))
    solid(vmap, (3.0, 2.45), (3.1, 4.0))  # the gap: y from 1.55 to 2.45
    goal = SE2Pose(5.0, 2.0, 0.0)
    strict = KinematicRobot(SE2Pose(1.0, 2.0, 0.0))
    refused = navigator(strict, vmap, config=NavigationConfig(tight_margin_m=None)).go_to(goal)
    assert not refused.success and refused.reason is FailureReason.UNREACHABLE
    robot = KinematicRobot(SE2Pose(1.0, 2.0, 0.0))
    result = navigator(robot, vmap).go_to(goal)
    assert result.success, result.message
    walls = [(3.0, 0.0, 3.1, 1.55), (3.0, 2.45, 3.1, 4.0)]
    assert not any(inside(body_points(pose), wall) for pose in robot.trace for wall in walls)
