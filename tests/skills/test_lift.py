"""The lift skill: the grasp point on a draped cloth, the lift and carry for its size, the
choice of side, failure paths, and one run from pixels to physics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curiousbot.graph.node import ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.skills.base import FailureReason
from curiousbot.skills.grasp_clearance import Obstacles
from curiousbot.skills.grasp_geometry import footprint_from_points
from curiousbot.skills.lift import LiftConfig, LiftProgram, cloth_peak, lift_heights, plan_lift

from .harness import ScriptedRobot, scripted_context


def cloth_points(
    center=(2.5, 1.5), size=0.6, bump=(0.05, 0.0), bump_height=0.15, far_half_hidden=False
) -> np.ndarray:
    """A square cloth lying flat (0.03 m) draped over something at `bump` (m from the
    middle): a 0.06 m plateau, then falling off; optionally its far half (+x) out of
    sight behind the bump."""
    u = np.arange(-size / 2, size / 2 + 1e-9, 0.02)
    grid = np.array([(a, b) for a in u for b in u])
    distance = np.linalg.norm(grid - np.asarray(bump), axis=1)
    fall = 1.2 * np.clip(distance - 0.06, 0.0, None)
    z = 0.03 + np.clip(bump_height - 0.03 - fall, 0.0, None)
    points = np.column_stack([grid + np.asarray(center), z])
    if far_half_hidden:
        points = points[(grid[:, 0] < bump[0] + 0.02)]
    return points


def test_the_grasp_point_is_the_crest_of_the_drape_even_half_seen() -> None:
    config = LiftConfig()
    points = cloth_points(far_half_hidden=True)
    footprint = footprint_from_points(points, min_height_m=config.floor_band_m)
    assert footprint is not None
    peak = cloth_peak(points, footprint, config)
    assert np.linalg.norm(peak[:2] - (2.55, 1.5)) < 0.04  # the bump, not the seen half's middle
    assert abs(peak[2] - 0.15) < 0.02
    flat = cloth_points(bump_height=0.03)
    footprint = footprint_from_points(flat, min_height_m=config.floor_band_m)
    assert footprint is not None
    assert np.linalg.norm(cloth_peak(flat, footprint, config)[:2] - (2.5, 1.5)) < 0.02


def test_a_larger_cloth_is_lifted_higher_and_carried_further() -> None:
    config = LiftConfig()
    small = footprint_from_points(cloth_points(size=0.5), min_height_m=config.floor_band_m)
    large = footprint_from_points(cloth_points(size=1.1), min_height_m=config.floor_band_m)
    assert small is not None and large is not None
    small_hold, small_carry = lift_heights(small, config)
    large_hold, large_carry = lift_heights(large, config)
    assert small_hold >= config.lift_m and small_carry >= config.carry_m
    # held high enough for the hanging cloth to clear what it covered, within reach
    assert small_hold - small.rect.radius_m >= config.hidden_height_m
    assert large_hold > small_hold and large_carry > small_carry
    assert large_hold <= config.max_tcp_z_m
    # carried, the cloth (hanging about its half diagonal) clears where it lay
    assert large_carry - large.rect.radius_m > 0.3


def test_the_cloth_is_carried_to_the_free_side() -> None:
    config = LiftConfig()
    points = cloth_points()
    footprint = footprint_from_points(points, min_height_m=config.floor_band_m)
    assert footprint is not None
    peak = cloth_peak(points, footprint, config)
    robot = np.array([1.2, 1.5])  # west of the cloth, facing east: left is +y
    stuff = np.array([(x, y) for x in np.arange(2.2, 2.9, 0.03) for y in (2.35, 2.4)])
    plans = plan_lift(footprint, peak, robot, Obstacles(stuff), config)
    assert plans
    best = plans[0]
    assert best.side < 0  # to the right, away from the things on the left
    assert not best.drop.contains(stuff).any()
    assert not best.drop.contains(footprint.center_xy)  # the cloth leaves its place
    assert np.isclose(math.cos(best.base.yaw), 1.0, atol=0.05)  # straight in from the robot
    assert np.hypot(best.base.x - peak[0], best.base.y - peak[1]) == pytest.approx(
        config.grasp_distance_m
    )


def test_the_carry_leaves_room_to_turn_back_to_the_cloth() -> None:
    """A wall beyond where the body ends up on the left: the drop and the body are free,
    but turning there to look back, the body's rear corner would press on it."""
    config = LiftConfig()
    points = cloth_points()
    footprint = footprint_from_points(points, min_height_m=config.floor_band_m)
    assert footprint is not None
    peak = cloth_peak(points, footprint, config)
    robot = np.array([1.2, 1.5])
    straight = plan_lift(footprint, peak, robot, Obstacles.gather(ObjectGraph()))
    left = next(p for p in straight if p.side > 0 and math.cos(p.base.yaw) > 0.99)
    end_y = left.base.y + left.carry_m
    wall = np.array([(x, end_y + 0.6) for x in np.arange(0.0, 4.0, 0.03)])
    assert not left.drop.contains(wall).any()
    plans = plan_lift(footprint, peak, robot, Obstacles(wall), config)
    walled = next(p for p in plans if p.side > 0 and math.cos(p.base.yaw) > 0.99)
    assert walled.cost >= left.cost + config.cramped_cost - 1e-9
    assert plans[0].side < 0


def test_a_cloth_without_points_is_lost() -> None:
    graph = ObjectGraph()
    graph.add_node(ObjectNode(id=3, label="cloth"))
    robot = ScriptedRobot()
    assert LiftProgram().run(scripted_context(graph, robot), 3).reason is (
        FailureReason.TARGET_LOST
    )
    assert robot.commands == []


def test_a_grasp_on_nothing_is_retried_then_no_grasp() -> None:
    graph = ObjectGraph()
    graph.add_node(ObjectNode(id=3, label="cloth", points=cloth_points()))
    robot = ScriptedRobot(holding=False)
    result = LiftProgram().run(scripted_context(graph, robot), 3)
    assert result.reason is FailureReason.NO_GRASP
    assert result.attempts == len(LiftConfig().grasp_below_top_m) + 1
    assert robot.commands[-1] == "stow_arm"


class _NoWay:
    """A navigator that walks anywhere but, asked without moving, knows a way only to
    goals with x below `fence_x`; it records the goals it walked to."""

    def __init__(self, robot: ScriptedRobot, fence_x: float) -> None:
        from .harness import ScriptedNavigator

        self.inner, self.robot, self.fence_x, self.walked = (
            ScriptedNavigator(robot),
            robot,
            fence_x,
            [],
        )

    def path_lengths_m(self, goals, *, ignore=()):  # type: ignore[no-untyped-def]
        return [None if goal.x > self.fence_x else 1.0 for goal in goals]

    def go_to(self, goal, *, ignore=(), timeout_s=60.0):  # type: ignore[no-untyped-def]
        self.walked.append(goal)
        return self.inner.go_to(goal, ignore=ignore, timeout_s=timeout_s)


def test_lift_stands_only_where_the_navigator_finds_a_way() -> None:
    graph = ObjectGraph()
    graph.add_node(ObjectNode(id=3, label="cloth", points=cloth_points()))
    robot = ScriptedRobot()
    context = scripted_context(graph, robot)
    context.navigator = _NoWay(robot, fence_x=2.3)  # the cloth's middle is at x = 2.5
    result = LiftProgram().run(context, 3)
    assert result.success, result.message
    assert 0 < result.measures["plans_reachable"] < result.measures["plans"]
    assert context.navigator.walked[-1].x <= 2.3  # the walk to the base it grasped from

    nowhere = scripted_context(graph, ScriptedRobot())
    nowhere.navigator = _NoWay(nowhere.robot, fence_x=-10.0)  # type: ignore[arg-type]
    failed = LiftProgram().run(nowhere, 3)
    assert failed.reason is FailureReason.UNREACHABLE and "no way" in failed.message


@pytest.mark.sim
def test_lift_carries_the_cloth_off_the_toy() -> None:
    from curiousbot.agent import SurveyConfig
    from curiousbot.sim.reveal_state import host_states

    from .harness import skill_bench

    with skill_bench(
        "tests/skills/scenes/grasp_test_cloth.yaml",
        seed=0,
        width=320,
        height=240,
        survey=SurveyConfig(headings=1),
    ) as bench:
        (cloth,) = bench.nodes("cloth")
        bench.explorer.constructor.notify_action("lift", cloth.id)
        result = LiftProgram().run(bench.context, cloth.id)
        assert result.success, result.message
        assert host_states(bench.world)["sheet"].revealed
        assert bench.robot.held_body() is None


def test_the_skirt_cover_tells_a_cloth_from_what_it_hid() -> None:
    from curiousbot.skills.grasp_depth import covered_fraction
    from curiousbot.skills.grasp_geometry import Rectangle

    points = cloth_points(size=0.45)
    footprint = footprint_from_points(points, min_height_m=0.012)
    assert footprint is not None
    outer, inner = footprint.rect.grown(-0.02), footprint.rect.grown(-0.12)
    cloth = covered_fraction(points, outer, hole=inner)
    toy = np.array(
        [
            (2.5 + a, 1.5 + b, 0.1)
            for a in np.arange(-0.06, 0.06, 0.01)
            for b in np.arange(-0.05, 0.05, 0.01)
        ]
    )
    revealed = covered_fraction(toy, outer, hole=inner)
    assert cloth > 0.9 and revealed == 0.0
    whole = Rectangle(outer.center_xy, outer.yaw, outer.half_extents)
    assert covered_fraction(toy, whole) > 0.05  # the whole footprint would count the toy
