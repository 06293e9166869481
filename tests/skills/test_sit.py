"""The sit skill: the table's shape from its points, what a low camera sees under an
apron, the choice of views, failure paths, and one run in the simulator judged by the
physics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curiousbot.graph.skill import Skill
from curiousbot.robots.base import SE2Pose
from curiousbot.skills.approach_shape import Footprint
from curiousbot.skills.approach_space import Obstacle, RobotBody, Space
from curiousbot.skills.base import FailureReason, SkillProgram
from curiousbot.skills.sit import (
    SitConfig,
    SitProgram,
    TableShape,
    candidate_views,
    choose_views,
    floor_samples,
    table_shape,
    visible,
)

from .fakes import FakeRobot, fake_context, graph_with


def table_points(
    center: tuple[float, float],
    yaw: float,
    size: tuple[float, float, float],
    skirt: float,
    *,
    spacing: float = 0.02,
) -> np.ndarray:
    """Points of a table (size: width along local y, depth along local x, height) as the
    scene builder makes it: top, four inset legs, an apron all round."""
    width, depth, height = size
    hx, hy = depth / 2, width / 2
    parts = []
    u = np.arange(-hx, hx + 1e-9, spacing)
    v = np.arange(-hy, hy + 1e-9, spacing)
    xx, yy = np.meshgrid(u, v)
    parts.append(np.column_stack([xx.ravel(), yy.ravel(), np.full(xx.size, height)]))
    for sx in (-1, 1):
        for sy in (-1, 1):
            z = np.arange(0.0, height - 0.04, spacing)
            parts.append(
                np.column_stack(
                    [np.full(z.size, sx * (hx - 0.05)), np.full(z.size, sy * (hy - 0.05)), z]
                )
            )
    if skirt > 0:
        z = np.arange(height - 0.04 - skirt, height - 0.04 + 1e-9, spacing)
        for sign in (-1, 1):
            uu, zz = np.meshgrid(u, z)
            parts.append(np.column_stack([uu.ravel(), np.full(uu.size, sign * hy), zz.ravel()]))
            vv, zz = np.meshgrid(v, z)
            parts.append(np.column_stack([np.full(vv.size, sign * hx), vv.ravel(), zz.ravel()]))
    local = np.concatenate(parts)
    c, s = math.cos(yaw), math.sin(yaw)
    world = local.copy()
    world[:, 0] = center[0] + c * local[:, 0] - s * local[:, 1]
    world[:, 1] = center[1] + s * local[:, 0] + c * local[:, 1]
    return world.astype(np.float32)


def _shape(half=(0.35, 0.5), top=0.45, apron=0.10) -> TableShape:
    return TableShape(Footprint((0.0, 0.0), 0.0, half, 0.0, top), top, apron, True)


# -- the table's shape -----------------------------------------------------------------------


@pytest.mark.parametrize(("skirt", "yaw"), [(0.31, 0.0), (0.2, 0.6), (0.0, -0.3)])
def test_table_shape_reads_top_and_apron_from_the_points(skirt: float, yaw: float) -> None:
    points = table_points((2.0, 1.5), yaw, (1.0, 0.7, 0.45), skirt)
    shape = table_shape(points, SitConfig())
    assert shape is not None
    assert shape.top_m == pytest.approx(0.45, abs=0.02)
    assert sorted(shape.footprint.half_m) == pytest.approx([0.35, 0.5], abs=0.03)
    assert shape.apron_seen == (skirt > 0)
    expected = 0.45 - 0.04 - skirt
    assert shape.apron_bottom_m == pytest.approx(expected, abs=0.03)


def test_a_table_seen_only_from_the_front_gets_a_depth() -> None:
    points = table_points((3.0, 0.0), 0.0, (1.2, 0.8, 0.75), 0.12)
    front = points[points[:, 0] < 2.62]  # only the near apron and legs
    shape = table_shape(front, SitConfig(), viewer_xy=np.array([1.0, 0.0]))
    assert shape is not None
    assert shape.footprint.half_along(np.array([1.0, 0.0])) > 0.25


# -- what a low camera sees ----------------------------------------------------------------


def test_a_sitting_camera_sees_under_the_apron_only_so_deep() -> None:
    config = SitConfig(see_within_m=5.0, facing_rad=1.5)
    shape = _shape(apron=0.10)
    samples = np.array([[x, 0.0] for x in (-0.3, -0.2, 0.2, 0.3)])
    # Camera 1.0 m from the near edge (x = -0.35), 0.25 m high: k = 0.22 / 0.15.
    sees = visible(np.array([-1.35, 0.0]), 0.0, 0.25, shape, samples, [], config)
    limit = 1.0 * (0.25 - config.show_height_m) / (0.25 - 0.10)  # 1.47 m from the camera
    expected = [abs(x + 1.35) < limit for x in samples[:, 0]]
    assert sees.tolist() == expected
    assert sees[0] and not sees[-1]
    # A high apron (a dining table) hides nothing from the low camera.
    tall = _shape(top=0.75, apron=0.6)
    assert visible(np.array([-1.35, 0.0]), 0.0, 0.25, tall, samples, [], config).all()


def test_views_respect_distance_bearing_and_occluders() -> None:
    config = SitConfig()
    shape = _shape(top=0.75, apron=0.6)
    samples = floor_samples(shape, config)
    assert np.all(shape.footprint.distance_to(samples) == 0.0)
    camera = np.array([-1.5, 0.0])
    sees = visible(camera, 0.0, 0.25, shape, samples, [], config)
    distance = np.linalg.norm(samples - camera, axis=1)
    bearing = np.abs(np.arctan2(samples[:, 1], samples[:, 0] + 1.5))
    assert not sees[(distance > config.see_within_m) | (bearing > config.facing_rad)].any()
    chair = Obstacle("c", "chair", Footprint((-0.8, 0.0), 0.0, (0.2, 0.2), 0.0, 0.8))
    blocked = visible(camera, 0.0, 0.25, shape, samples, [chair], config)
    assert blocked.sum() < sees.sum()


def test_the_first_view_faces_the_table_from_a_free_side() -> None:
    config, body = SitConfig(), RobotBody()
    shape = _shape()
    samples = floor_samples(shape, config)
    # The long sides face +-x; a sofa stands along the -x one, the robot comes from there.
    sofa = Obstacle("s", "sofa", Footprint((-1.2, 0.0), 0.0, (0.4, 1.0), 0.0, 0.85))
    views = candidate_views(shape, samples, Space([sofa]), [sofa], config, body)
    assert views and all(
        body.footprint(v.base).distance_to(sofa.footprint.corners).min() > 0 for v in views
    )
    assert all(v.coverage == 0.0 for v in views if v.side == 2)  # over the sofa: nothing
    chosen = choose_views(views, SE2Pose(-3.0, 1.5, 0.0), config)
    first = chosen[0]
    assert first.side == 0  # across the narrow depth, from the free long side
    assert first.framed >= config.whole_frame  # the whole inner floor near and in front
    assert first.coverage == max(v.coverage for v in views if v.framed >= config.whole_frame)
    assert first.coverage > 0.4
    center_bearing = math.atan2(-first.camera_xy[1], -first.camera_xy[0]) - first.heading
    assert abs(math.remainder(center_bearing, math.tau)) < 0.05  # facing the center


def test_views_the_navigator_cannot_reach_are_not_chosen() -> None:
    config, body = SitConfig(), RobotBody()
    shape = _shape()
    samples = floor_samples(shape, config)
    views = candidate_views(shape, samples, Space([]), [], config, body)
    here = SE2Pose(-3.0, 0.0, 0.0)
    free = choose_views(views, here, config)[0]
    asked: list[SE2Pose] = []

    def walk_m(goals):  # no way to the side the free choice took (a wall the map knows)
        asked.extend(goals)
        return [None if views_side(g) == free.side else 2.0 for g in goals]

    def views_side(goal: SE2Pose) -> int:
        return next(v.side for v in views if v.base == goal)

    chosen = choose_views(views, here, config, walk_m)
    assert asked and chosen
    assert all(view.side != free.side for view in chosen)
    assert chosen[0].coverage > 0.3
    assert choose_views(views, here, config, lambda goals: [None] * len(goals)) == []


def test_a_long_table_needs_more_than_one_view() -> None:
    config, body = SitConfig(), RobotBody()
    shape = _shape(half=(0.3, 2.0), top=0.72, apron=0.68)
    samples = floor_samples(shape, config)
    views = candidate_views(shape, samples, Space([]), [], config, body)
    chosen = choose_views(views, SE2Pose(-3.0, 0.0, 0.0), config)
    assert len(chosen) >= 2
    seen = np.zeros(len(samples), dtype=bool)
    for view in chosen:
        seen |= view.sees
    assert seen.mean() > max(v.coverage for v in chosen)


# -- the program with a scripted robot -----------------------------------------------------


def test_sit_program_satisfies_the_contract() -> None:
    assert isinstance(SitProgram(), SkillProgram)
    assert SitProgram.skill is Skill.SIT


def test_a_missing_table_is_target_lost() -> None:
    robot = FakeRobot()
    result = SitProgram().run(fake_context(graph_with(), robot), "table")
    assert not result.success and result.reason is FailureReason.TARGET_LOST
    assert robot.calls == []


def test_sits_looks_while_sitting_after_telling_perception_and_stands() -> None:
    points = table_points((2.5, 0.0), 0.0, (1.0, 0.7, 0.45), 0.31)
    robot = FakeRobot(pose=SE2Pose(0.5, 0.0, 0.0))
    context = fake_context(graph_with((1, "table", points)), robot)
    events: list[str] = []
    context.notify_action = lambda skill, node: events.append(f"notify {skill.value} {node}")
    inner = context.look

    def look():
        events.append("look sitting" if robot.sitting else "look standing")
        return inner()

    context.look = look
    result = SitProgram().run(context, 1)
    assert result.success, result.message
    assert events.index("notify sit 1") < events.index("look sitting")
    assert robot.calls[-1] == "stand" and not robot.sitting
    assert result.measures["coverage"] > 0.5 and result.measures["views"] >= 1
    assert result.measures["apron_bottom_m"] == pytest.approx(0.10, abs=0.03)


def test_a_sit_that_fails_is_blocked_and_the_robot_stands_up() -> None:
    points = table_points((2.5, 0.0), 0.0, (1.0, 0.7, 0.45), 0.31)
    robot = FakeRobot(pose=SE2Pose(0.5, 0.0, 0.0), sit_ok=False)
    result = SitProgram().run(fake_context(graph_with((1, "table", points)), robot), 1)
    assert not result.success and result.reason is FailureReason.BLOCKED
    assert robot.calls[-1] == "stand"


def test_an_apron_down_to_the_floor_is_reported_as_unseeable() -> None:
    points = table_points((2.5, 0.0), 0.0, (1.0, 0.7, 0.45), 0.38)  # 3 cm gap
    robot = FakeRobot(pose=SE2Pose(0.5, 0.0, 0.0))
    result = SitProgram().run(fake_context(graph_with((1, "table", points)), robot), 1)
    assert not result.success and result.reason is FailureReason.UNREACHABLE
    assert "cover" in result.message
    assert robot.calls[-1] == "stand"


# -- in the simulator ----------------------------------------------------------------------


@pytest.mark.sim
def test_sitting_reveals_the_ball_under_the_low_table() -> None:
    from curiousbot.sim.reveal_state import host_states

    from .harness import skill_bench

    with skill_bench("check_underneath", seed=3, width=320, height=240) as bench:
        tables = bench.nodes("table")
        assert len(tables) == 1
        table = tables[0].id
        states = []
        inner = bench.context.look

        def judged_look():
            frame = inner()
            states.append(host_states(bench.world)["table"])
            return frame

        bench.context.look = judged_look
        result = SitProgram().run(bench.context, table)
        assert result.success, result.message
        assert any(s.revealed for s in states), [s.note or s.measure for s in states]
        assert bench.robot.body_height_m > -0.01  # standing again
        balls = [n for n in bench.nodes("ball") if bench.graph.relation(table, n.id)]
        assert balls, "the ball under the table is not in the graph under it"


# -- framing the whole floor, measured from the frames -------------------------------------


def test_from_the_short_side_the_first_view_frames_the_whole_floor() -> None:
    # two_rooms seed 7: only the short side is free; seen from 1.3 m off it, the apron lets
    # the camera see deeper, but the far end lies beyond its reach (the judge: > 2 m).
    config, body = SitConfig(), RobotBody()
    shape = _shape(half=(0.5, 0.35), top=0.45, apron=0.115)  # the long sides face +-y
    samples = floor_samples(shape, config)
    walls = [
        Obstacle("n", "wall", Footprint((0.0, 2.4), 0.0, (4.0, 1.6), 0.0, 2.0)),
        Obstacle("s", "wall", Footprint((0.0, -2.4), 0.0, (4.0, 1.6), 0.0, 2.0)),
        Obstacle("w", "wall", Footprint((-2.6, 0.0), 0.0, (1.6, 4.0), 0.0, 2.0)),
    ]
    views = candidate_views(shape, samples, Space(walls), walls, config, body)
    assert views and {v.side for v in views} == {0}
    assert max(v.coverage for v in views) > max(
        v.coverage for v in views if v.framed >= config.whole_frame
    )  # a view further off would cover more of what the apron lets through
    first = choose_views(views, SE2Pose(3.0, 0.0, math.pi), config)[0]
    assert first.framed >= config.whole_frame
    distance = np.linalg.norm(samples - first.camera_xy, axis=1)
    assert distance.max() <= config.see_within_m
    center_bearing = math.atan2(-first.camera_xy[1], -first.camera_xy[0]) - first.heading
    assert abs(math.remainder(center_bearing, math.tau)) < config.facing_rad


class _ShortNavigator:
    """Lands every walk `short_m` short of the goal (along the goal's heading), for the
    first `times` walks; exactly after that."""

    def __init__(self, robot: FakeRobot, short_m: float, times: int) -> None:
        self.robot, self.short_m, self.times = robot, short_m, times
        self.goals: list[SE2Pose] = []

    def go_to(self, goal: SE2Pose, *, ignore=(), timeout_s: float = 60.0):
        from curiousbot.robots.base import MotionResult

        self.goals.append(goal)
        short = self.short_m if len(self.goals) <= self.times else 0.0
        self.robot.pose = SE2Pose(
            goal.x - short * math.cos(goal.yaw), goal.y - short * math.sin(goal.yaw), goal.yaw
        )
        return MotionResult(True, "reached", short, 2.0)


@pytest.mark.parametrize(("short_m", "times"), [(0.0, 0), (0.45, 2), (0.45, 99)])
def test_what_was_framed_is_measured_from_the_frames(short_m: float, times: int) -> None:
    points = table_points((2.5, 0.0), 0.0, (1.0, 0.7, 0.45), 0.31)
    robot = FakeRobot(pose=SE2Pose(0.0, 0.0, 0.0))
    context = fake_context(graph_with((1, "table", points)), robot)
    navigator = _ShortNavigator(robot, short_m, times)
    context.navigator = navigator
    result = SitProgram().run(context, 1)
    if times < 99:  # on the view, or walked again (sitting) by the camera's error
        assert result.success, result.message
        assert result.measures["framed"] >= SitConfig().min_framed
        if short_m:  # sitting, it walked to the same view again: the camera is on it now
            view, again = navigator.goals[1], navigator.goals[2]
            assert math.hypot(again.x - view.x, again.y - view.y) < 0.01
            assert len(navigator.goals) == 4  # standing, again standing, sitting, round
        else:
            assert len(navigator.goals) == 2  # to the first view, round the table
    else:  # always 0.45 m short: the far end of the floor is out of the camera's reach
        assert not result.success and result.reason is FailureReason.UNREACHABLE
        assert "within" in result.message
        assert result.measures["framed"] < SitConfig().min_framed
    assert robot.calls[-1] == "stand"


def test_views_along_a_long_low_bench_frame_its_ends_too() -> None:
    # body_sit_low_wide: a 2.2 m bench against a wall, a 0.14 m gap under its apron; from
    # its middle the ends are out of the camera's bearing.
    config, body = SitConfig(), RobotBody()
    shape = _shape(half=(0.3, 1.1), top=0.4, apron=0.14)  # the long sides face +-x
    samples = floor_samples(shape, config)
    wall = Obstacle("w", "wall", Footprint((2.0, 0.0), 0.0, (1.6, 4.0), 0.0, 2.0))
    views = candidate_views(shape, samples, Space([wall]), [wall], config, body)
    assert views and max(v.framed for v in views) < config.min_framed  # no view frames all
    chosen = choose_views(views, SE2Pose(-3.0, 0.0, 0.0), config)
    framed = np.zeros(len(samples), dtype=bool)
    for view in chosen:
        framed |= view.frame_mask
    assert framed.mean() >= config.min_framed
    assert len(chosen) <= config.max_views
