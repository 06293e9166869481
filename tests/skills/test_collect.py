"""The collect skill: how an object is taken, where on the blanket it goes, the failure
paths (no blanket, under a table, too wide, nothing in the fingers), and one run from
pixels to physics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curiousbot.graph.node import ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.skills.base import FailureReason
from curiousbot.skills.collect import (
    CollectConfig,
    CollectProgram,
    find_blanket,
    object_grasp,
    place_point,
)
from curiousbot.skills.grasp_geometry import Footprint, Rectangle, footprint_from_points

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
        bench.world.settle(0.5)
        blanket = bench.world.scene.object("blanket")
        pose = bench.world.body_pose("toy")
        c, s = math.cos(blanket.pose.yaw), math.sin(blanket.pose.yaw)
        dx, dy = pose[0, 3] - blanket.pose.x, pose[1, 3] - blanket.pose.y
        local = np.array([c * dx + s * dy, -s * dx + c * dy])
        assert np.all(np.abs(local) < np.array([blanket.size_m[1], blanket.size_m[0]]) / 2)
        assert pose[2, 3] < 0.05  # resting on it, not held
        assert bench.robot.held_body() is None


def test_in_hull() -> None:
    from curiousbot.skills.collect import in_hull

    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]], dtype=float)
    assert in_hull(square, np.array([0.5, 0.2])) and not in_hull(square, np.array([1.2, 0.5]))
    assert not in_hull(np.array([[0.0, 0.0], [1.0, 1.0]]), np.array([0.5, 0.5]))
