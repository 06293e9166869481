"""The collect skill: how an object is taken, where on the blanket it goes, the failure
paths (no blanket, under a table, too wide, nothing in the fingers), and one run from
pixels to physics."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from curiousbot.graph.node import ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.skill import Skill
from curiousbot.robots.base import MotionResult, SE2Pose
from curiousbot.skills.base import FailureReason
from curiousbot.skills.collect import (
    CollectConfig,
    CollectProgram,
    find_blanket,
    object_grasp,
    place_point,
)
from curiousbot.skills.collect_under import plan_under_reach, underside
from curiousbot.skills.grasp_geometry import Footprint, Rectangle, footprint_from_points
from curiousbot.skills.grasp_session import GraspSession, pose_along, same_place

from .harness import ScriptedRobot, scripted_context


def block_points(center, size, height, yaw=0.0, bottom=0.0, spacing=0.015) -> np.ndarray:
    """Points on the top and the sides of a block standing on the floor."""
    hx, hy = size[0] / 2.0, size[1] / 2.0
    u = np.arange(-hx, hx + 1e-9, spacing)
    v = np.arange(-hy, hy + 1e-9, spacing)
    z = np.arange(bottom + 0.015, bottom + height, spacing)
    top = [(a, b, bottom + height) for a in u for b in v]
    sides = [(a, s * hy, h) for a in u for h in z for s in (-1, 1)]
    sides += [(s * hx, b, h) for b in v for h in z for s in (-1, 1)]
    local = np.array(top + sides)
    c, s_ = math.cos(yaw), math.sin(yaw)
    world = local.copy()
    world[:, 0] = center[0] + c * local[:, 0] - s_ * local[:, 1]
    world[:, 1] = center[1] + s_ * local[:, 0] + c * local[:, 1]
    return world


def flat_points(center, size, yaw=0.0, z=0.008) -> np.ndarray:
    points = block_points(center, size, 0.0, yaw)
    points[:, 2] = z
    return points


def test_the_fingers_close_across_the_short_side_around_the_middle() -> None:
    config = CollectConfig()
    shoe = footprint_from_points(block_points((1.0, 1.0), (0.28, 0.11), 0.10, yaw=0.6))
    assert shoe is not None
    grasp = object_grasp(shoe, config)
    assert grasp is not None
    across = np.array([math.cos(grasp.closing_yaw), math.sin(grasp.closing_yaw)])
    short_axis = np.array([-math.sin(0.6), math.cos(0.6)])
    assert abs(abs(across @ short_axis) - 1.0) < 0.05
    assert grasp.width_m == pytest.approx(0.11, abs=0.02)
    assert 0.03 < grasp.center_m[2] < 0.07
    bottle = footprint_from_points(block_points((1.0, 1.0), (0.07, 0.07), 0.24))
    assert bottle is not None
    grasp = object_grasp(bottle, config)
    assert grasp is not None and grasp.center_m[2] < 0.24 - config.grasp_below_top_m + 1e-6
    book = footprint_from_points(block_points((1.0, 1.0), (0.24, 0.17), 0.04))
    assert book is not None
    assert object_grasp(book, config) is None  # wider than the open fingers both ways


def test_the_place_is_inside_the_blanket_and_away_from_what_lies_there() -> None:
    blanket = Footprint(Rectangle(np.array([1.0, 3.0]), 0.4, np.array([0.4, 0.3])), 0.0, 0.01)
    middle = place_point(blanket, np.zeros((0, 2)), 0.08, 0.04)
    assert middle is not None and np.allclose(middle, (1.0, 3.0))
    toy_there = np.array([[1.0, 3.0], [1.05, 3.02]])
    spot = place_point(blanket, toy_there, 0.08, 0.04)
    assert spot is not None
    assert blanket.rect.grown(-0.12 + 1e-6).contains(spot)
    assert np.min(np.linalg.norm(toy_there - spot, axis=1)) > 0.2
    tiny = Footprint(Rectangle(np.array([0.0, 0.0]), 0.0, np.array([0.1, 0.1])), 0.0, 0.01)
    assert place_point(tiny, np.zeros((0, 2)), 0.08, 0.04) is None


def assert_toy_on_blanket(bench) -> np.ndarray:
    """After the physics settles, the toy lies within the blanket's footprint and the hand
    holds nothing; the toy's world pose."""
    bench.world.settle(0.5)
    blanket = bench.world.scene.object("blanket")
    pose = bench.world.body_pose("toy")
    c, s = math.cos(blanket.pose.yaw), math.sin(blanket.pose.yaw)
    dx, dy = pose[0, 3] - blanket.pose.x, pose[1, 3] - blanket.pose.y
    local = np.array([c * dx + s * dy, -s * dx + c * dy])
    assert np.all(np.abs(local) < np.array([blanket.size_m[1], blanket.size_m[0]]) / 2)
    assert bench.robot.held_body() is None
    return pose


def graph_with(*nodes: ObjectNode) -> ObjectGraph:
    graph = ObjectGraph()
    for node in nodes:
        graph.add_node(node)
    return graph


def test_the_blanket_is_found_by_what_its_label_means() -> None:
    graph = graph_with(
        ObjectNode(id=1, label="toy", points=block_points((1.0, 1.0), (0.1, 0.1), 0.12)),
        ObjectNode(id=2, label="rug", points=flat_points((2.0, 3.0), (0.8, 0.6))),
    )
    blanket = find_blanket(scripted_context(graph, ScriptedRobot()), CollectProgram().affordances)
    assert blanket is not None and blanket.id == 2


def test_without_a_blanket_the_target_is_lost() -> None:
    graph = graph_with(
        ObjectNode(id=1, label="toy", points=block_points((1.0, 1.0), (0.1, 0.1), 0.12))
    )
    robot = ScriptedRobot()
    result = CollectProgram().run(scripted_context(graph, robot), 1)
    assert result.reason is FailureReason.TARGET_LOST
    assert "blanket" in result.message
    assert robot.commands == []


def test_an_object_caged_under_a_table_is_not_reached_for() -> None:
    from .test_collect_under import table_points

    graph = graph_with(
        ObjectNode(id=1, label="toy", points=block_points((1.05, 0.95), (0.1, 0.1), 0.12)),
        ObjectNode(id=2, label="table", points=table_points((1.0, 1.0), apron_bottom=0.10)),
        ObjectNode(id=3, label="blanket", points=flat_points((3.0, 3.0), (0.8, 0.6))),
    )
    robot = ScriptedRobot()
    result = CollectProgram().run(scripted_context(graph, robot), 1)
    assert result.reason is FailureReason.UNREACHABLE
    assert "under table 2" in result.message and "gap under it is 0.10 m" in result.message
    assert robot.commands == []  # decided before touching anything


def test_an_object_too_deep_under_a_table_is_not_reached_for() -> None:
    from .test_collect_under import table_points

    graph = graph_with(
        ObjectNode(id=1, label="toy", points=block_points((1.0, 1.0), (0.1, 0.1), 0.12)),
        ObjectNode(id=2, label="table", points=table_points((1.0, 1.0), (1.2, 1.4))),
        ObjectNode(id=3, label="blanket", points=flat_points((3.0, 3.0), (0.8, 0.6))),
    )
    robot = ScriptedRobot()
    result = CollectProgram().run(scripted_context(graph, robot), 1)
    assert result.reason is FailureReason.UNREACHABLE
    assert "beyond the level arm's reach" in result.message
    assert robot.commands == []


def test_a_grasp_on_nothing_is_retried_then_no_grasp() -> None:
    graph = graph_with(
        ObjectNode(id=1, label="toy", points=block_points((1.5, 1.0), (0.12, 0.1), 0.12)),
        ObjectNode(id=3, label="blanket", points=flat_points((3.0, 3.0), (0.8, 0.6))),
    )
    robot = ScriptedRobot(holding=False)
    result = CollectProgram().run(scripted_context(graph, robot), 1)
    assert result.reason is FailureReason.NO_GRASP
    assert result.attempts == 3
    assert robot.commands[-1] == "stow_arm"


def test_a_flat_book_is_not_tried() -> None:
    graph = graph_with(
        ObjectNode(id=1, label="book", points=block_points((1.5, 1.0), (0.24, 0.17), 0.04)),
        ObjectNode(id=3, label="blanket", points=flat_points((3.0, 3.0), (0.8, 0.6))),
    )
    robot = ScriptedRobot()
    result = CollectProgram().run(scripted_context(graph, robot), 1)
    assert result.reason is FailureReason.NO_GRASP
    assert "close_gripper" not in robot.commands


@pytest.mark.sim
def test_collect_puts_the_toy_on_the_blanket() -> None:
    from curiousbot.agent import SurveyConfig

    from .harness import skill_bench

    with skill_bench(
        "tests/skills/scenes/grasp_test_collect.yaml",
        seed=0,
        width=320,
        height=240,
        survey=SurveyConfig(headings=5, step_rad=0.5),
    ) as bench:
        (toy,) = bench.nodes("toy")
        bench.explorer.constructor.notify_action("collect", toy.id)
        result = CollectProgram().run(bench.context, toy.id)
        assert result.success, result.message
        pose = assert_toy_on_blanket(bench)
        assert pose[2, 3] < 0.05  # resting on it, not held


def test_in_hull() -> None:
    from curiousbot.skills.collect import in_hull

    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]], dtype=float)
    assert in_hull(square, np.array([0.5, 0.2])) and not in_hull(square, np.array([1.2, 0.5]))
    assert not in_hull(np.array([[0.0, 0.0], [1.0, 1.0]]), np.array([0.5, 0.5]))


class _PocketNavigator:
    """A navigator (and `RouteQuery`) with a way only to the goals `allowed` passes; any
    other goal it refuses without moving. Goals it reaches it parks `park_left_m` to the
    left of (within a navigator's goal tolerance)."""

    def __init__(
        self,
        robot: ScriptedRobot,
        allowed: Callable[[SE2Pose], bool],
        park_left_m: float = 0.0,
    ) -> None:
        self.robot = robot
        self.allowed = allowed
        self.park_left_m = park_left_m
        self.goals: list[SE2Pose] = []

    def path_lengths_m(self, goals, *, ignore=()) -> list[float | None]:
        here = self.robot.base
        return [
            math.hypot(goal.x - here.x, goal.y - here.y) if self.allowed(goal) else None
            for goal in goals
        ]

    def go_to(self, goal: SE2Pose, *, ignore=(), timeout_s: float = 60.0) -> MotionResult:
        self.goals.append(goal)
        if not self.allowed(goal):
            return MotionResult(False, "unreachable: no path", 1.0, 0.0)
        parked = pose_along(goal, 0.0, self.park_left_m)
        return self.robot.move_base(parked, timeout_s)


def test_the_blanket_is_looked_at_from_where_the_navigator_has_a_way() -> None:
    """Boxed in east of the blanket with the only way out to the south (household goal
    seed 4): the look pose is one the navigator reaches, from the south, not one on the
    robot's side."""
    graph = graph_with(
        ObjectNode(id=3, label="blanket", points=flat_points((0.0, 3.0), (0.8, 0.6)))
    )
    robot = ScriptedRobot()
    robot.base = SE2Pose(3.0, 3.0, math.pi)
    context = scripted_context(graph, robot)
    max_y = [2.0]
    navigator = _PocketNavigator(robot, lambda goal: goal.y < max_y[0])
    context.navigator = navigator
    session = GraspSession(context, Skill.COLLECT, 1)
    program = CollectProgram()
    moved = program._walk_facing(session, np.array([0.0, 3.0]), (1.3, 1.0, 1.6), ())
    assert moved.success
    assert len(navigator.goals) == 1  # no walk tried where there is no way
    at = robot.base
    assert at.y < 2.0
    distance = math.hypot(at.x, at.y - 3.0)
    assert min(abs(distance - d) for d in (1.3, 1.0, 1.6)) < 1e-6
    facing = np.array([math.cos(at.yaw), math.sin(at.yaw)])
    assert facing @ (np.array([0.0, 3.0]) - (at.x, at.y)) / distance == pytest.approx(1.0)
    # A way on the robot's side: the preferred distance there, as before.
    max_y[0] = 10.0
    robot.base = SE2Pose(3.0, 3.0, math.pi)
    assert program._walk_facing(session, np.array([0.0, 3.0]), (1.3, 1.0, 1.6), ()).success
    assert (robot.base.x, robot.base.y) == pytest.approx((1.3, 3.0))
    # Nowhere to go: the walk fails without moving.
    max_y[0] = -10.0
    robot.base = SE2Pose(3.0, 3.0, math.pi)
    moved = program._walk_facing(session, np.array([0.0, 3.0]), (1.3,), ())
    assert not moved.success and robot.base == SE2Pose(3.0, 3.0, math.pi)


def test_under_a_table_the_hand_goes_in_from_the_reach_start_where_the_navigator_parked_aside() -> (
    None
):
    """No room to sit further back and look (a wall behind), and the navigator parks
    within its goal tolerance: the sitting base drives to the reach's start before the
    hand goes in (household goal seed 2: 0.16 m aside, the hand on a leg)."""
    from .test_collect_under import table_points

    graph = graph_with(
        ObjectNode(id=1, label="toy", points=block_points((1.0, 1.0), (0.1, 0.1), 0.12)),
        ObjectNode(id=2, label="table", points=table_points((1.0, 1.0))),
        ObjectNode(id=3, label="blanket", points=flat_points((1.0, -2.0), (0.8, 0.6))),
    )
    program = CollectProgram()
    table = underside(table_points((1.0, 1.0)), program.config.under)
    footprint = program._footprint(graph.node(1).points)
    assert table is not None and footprint is not None
    plan = plan_under_reach(table, footprint, program.config.under)
    starts = [reach.start for reach in plan.reaches]

    def no_room_behind(goal: SE2Pose) -> bool:  # only the starts themselves, and away
        return all(
            math.hypot(goal.x - s.x, goal.y - s.y) > 0.5 or same_place(goal, s, 0.01)
            for s in starts
        )

    robot = ScriptedRobot()
    robot.base = SE2Pose(-1.0, 0.0, 0.0)
    context = scripted_context(graph, robot)
    context.navigator = _PocketNavigator(robot, no_room_behind, park_left_m=0.15)
    arm_bases: list[SE2Pose] = []
    move_arm = robot.move_arm

    def recording_move_arm(world_T_gripper, timeout_s: float = 10.0) -> MotionResult:
        arm_bases.append(robot.base)
        return move_arm(world_T_gripper, timeout_s)

    robot.move_arm = recording_move_arm  # type: ignore[method-assign]
    result = program.run(context, 1)
    assert result.measures["start_miss_m"] == pytest.approx(0.15, abs=1e-3), result.message
    start = next(r.start for r in plan.reaches if r.side == int(result.measures["under_side"]))
    first = arm_bases[0]  # the hand's first move, under the edge
    assert math.hypot(first.x - start.x, first.y - start.y) < 1e-6
