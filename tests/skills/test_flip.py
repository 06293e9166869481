"""The flip skill: footprint geometry, the plan, the turn's clearance, failure paths, and
one run from pixels to physics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curiousbot.graph.node import ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.robots.base import SE2Pose
from curiousbot.skills.base import FailureReason
from curiousbot.skills.flip import (
    FlipConfig,
    FlipProgram,
    box_section_m,
    lift_needed_m,
    plan_flip,
    turned_points,
)
from curiousbot.skills.grasp_clearance import Obstacles, turn_clear
from curiousbot.skills.grasp_geometry import Rectangle, footprint_from_points, min_area_rectangle

from .harness import ScriptedRobot, scripted_context


def box_points(
    center=(2.0, 1.0), yaw=0.4, size=(0.32, 0.28), height=0.22, spacing=0.02, seed=0
) -> np.ndarray:
    """Points on the top and on two walls of an upside-down box, with 5 mm noise."""
    rng = np.random.default_rng(seed)
    hx, hy = size[0] / 2.0, size[1] / 2.0
    u = np.arange(-hx, hx + 1e-9, spacing)
    v = np.arange(-hy, hy + 1e-9, spacing)
    top = np.array([(a, b, height) for a in u for b in v])
    z = np.arange(0.02, height, spacing)
    wall_x = np.array([(-hx, b, h) for b in v for h in z])  # the two walls facing -x, -y
    wall_y = np.array([(a, -hy, h) for a in u for h in z])
    local = np.concatenate([top, wall_x, wall_y])
    c, s = math.cos(yaw), math.sin(yaw)
    world = local.copy()
    world[:, 0] = center[0] + c * local[:, 0] - s * local[:, 1]
    world[:, 1] = center[1] + s * local[:, 0] + c * local[:, 1]
    return world + rng.normal(0.0, 0.005, world.shape)


@pytest.mark.parametrize("yaw", [0.0, 0.3, -0.7, 1.2, 2.9])
def test_min_area_rectangle_recovers_a_turned_rectangle(yaw: float) -> None:
    points = box_points(yaw=yaw)[:, :2]
    fitted = min_area_rectangle(points, quantile=0.01)
    assert fitted is not None
    center, fitted_yaw, half = fitted
    assert np.allclose(center, (2.0, 1.0), atol=0.01)
    assert abs(math.remainder(fitted_yaw - yaw, math.pi / 2)) < 0.05
    assert np.allclose(np.sort(half * 2), (0.28, 0.32), atol=0.02)
    assert -math.pi / 4 <= fitted_yaw < math.pi / 4


def test_footprint_ignores_the_floor_and_a_few_stray_points() -> None:
    points = box_points()
    floor = np.column_stack([np.random.default_rng(1).uniform(1.5, 2.5, (40, 2)), np.zeros(40)])
    stray = np.array([[2.6, 1.4, 0.1], [1.4, 0.5, 0.15]])
    footprint = footprint_from_points(np.concatenate([points, floor, stray]))
    assert footprint is not None
    assert np.allclose(footprint.center_xy, (2.0, 1.0), atol=0.02)
    assert np.allclose(np.sort(footprint.size_m), (0.28, 0.32), atol=0.03)
    assert abs(footprint.top_z - 0.22) < 0.01
    assert footprint_from_points(np.zeros((2, 3))) is None


def test_edges_face_outwards_and_run_counter_clockwise() -> None:
    rect = Rectangle(np.array([1.0, 2.0]), 0.3, np.array([0.2, 0.1]))
    for edge in rect.edges():
        outside = edge.midpoint + 0.01 * edge.normal
        inside = edge.midpoint - 0.01 * edge.normal
        assert not rect.contains(outside) and rect.contains(inside)
        cross = edge.normal[0] * edge.direction[1] - edge.normal[1] * edge.direction[0]
        assert np.isclose(cross, 1.0)
        assert np.isclose(edge.half_depth, np.abs(rect.local_xy(edge.midpoint)).max())


def test_the_plan_turns_the_box_onto_free_floor() -> None:
    footprint = footprint_from_points(box_points(yaw=0.0, size=(0.32, 0.32)))
    assert footprint is not None
    # A wall of points just beyond the box's +y side: nothing may land there.
    wall = np.array([(x, 1.3, z) for x in np.arange(1.0, 3.0, 0.02) for z in (0.1, 0.5)])
    free = plan_flip(footprint, np.array([0.5, 1.0]), Obstacles.gather(ObjectGraph()))
    blocked = plan_flip(
        footprint,
        np.array([0.5, 1.0]),
        Obstacles(wall[:, :2]),
    )
    assert free and blocked
    best = blocked[0]
    assert not best.landing.contains(wall[:, :2]).any()
    assert best.edge.normal[1] < 0.5  # not towards the wall
    for plan in free:  # each lands outwards of its edge and parks behind the box
        outward = (plan.landing.center_xy - plan.edge.midpoint) @ plan.edge.normal
        assert outward > 0.0
        to_box = footprint.center_xy - np.array([plan.base.x, plan.base.y])
        assert to_box @ plan.heading > 0.0


def test_the_lift_keeps_the_turning_box_above_what_it_covered() -> None:
    config = FlipConfig()
    footprint = footprint_from_points(box_points(yaw=0.2))
    assert footprint is not None
    plan = plan_flip(footprint, np.array([0.5, 1.0]), Obstacles.gather(ObjectGraph()))[0]
    grasp = plan.grasp_pose(config.grasp_depths_m[0], config.grasp_tilt_rad)
    pivot = grasp[:3, 3]
    angles = np.linspace(0.0, config.turn_rad, 15)
    hidden_top = footprint.top_z + 0.03
    lift = lift_needed_m(footprint, plan, pivot, angles, 0.05, hidden_top)
    section = box_section_m(footprint, plan)

    def lowest_over_footprint(dz: float) -> float:
        low = np.inf
        up = np.array([0.0, 0.0, dz])
        for angle in angles:
            moved = turned_points(section + up, pivot + up, plan.turn_axis, angle)
            over = (moved[:, :2] - plan.corner_m[:2]) @ plan.edge.normal <= 0.0
            low = min(low, moved[over, 2].min()) if over.any() else low
        return low

    assert lowest_over_footprint(0.0) < footprint.top_z  # turned in place it sweeps the floor
    assert lowest_over_footprint(lift) >= hidden_top - 1e-6


def test_the_grasp_pinches_the_edge_from_outside_and_above() -> None:
    config = FlipConfig()
    footprint = footprint_from_points(box_points(yaw=-0.3))
    assert footprint is not None
    plan = plan_flip(footprint, np.array([0.5, 1.0]), Obstacles.gather(ObjectGraph()))[0]
    pose = plan.grasp_pose(0.035, config.grasp_tilt_rad)
    approach, closing = pose[:3, 2], pose[:3, 1]
    inward = -plan.outward
    assert np.isclose(approach @ inward, math.sin(config.grasp_tilt_rad), atol=1e-6)
    assert np.isclose(approach[2], -math.cos(config.grasp_tilt_rad), atol=1e-6)
    assert abs(closing @ np.append(plan.edge.direction, 0.0)) < 1e-6  # across the edge
    assert np.allclose(pose[:3, :3].T @ pose[:3, :3], np.eye(3), atol=1e-9)
    assert pose[:2, 0] @ plan.heading < 0.0  # the twin with the wrist unrolled


def test_a_box_without_points_is_lost() -> None:
    graph = ObjectGraph()
    graph.add_node(ObjectNode(id=1, label="box"))
    robot = ScriptedRobot()
    result = FlipProgram().run(scripted_context(graph, robot), 1)
    assert result.reason is FailureReason.TARGET_LOST
    assert FlipProgram().run(scripted_context(graph, robot), 7).reason is FailureReason.TARGET_LOST
    assert robot.commands == []  # nothing moved


def test_a_grasp_on_nothing_is_retried_then_no_grasp_and_the_robot_is_left_safe() -> None:
    graph = ObjectGraph()
    graph.add_node(ObjectNode(id=1, label="box", points=box_points()))
    robot = ScriptedRobot(holding=False)
    result = FlipProgram().run(scripted_context(graph, robot), 1)
    assert result.reason is FailureReason.NO_GRASP
    assert result.attempts == len(FlipConfig().grasp_depths_m)
    assert robot.commands.count("close_gripper") == result.attempts
    assert robot.commands[-1] == "stow_arm"
    last_close = max(i for i, c in enumerate(robot.commands) if c == "close_gripper")
    assert "open_gripper" in robot.commands[last_close:]


@pytest.mark.sim
def test_flip_turns_the_box_over_and_the_toy_is_seen() -> None:
    from curiousbot.agent import SurveyConfig
    from curiousbot.sim.reveal_state import host_states

    from .harness import skill_bench

    with skill_bench(
        "tests/skills/scenes/grasp_test_box.yaml",
        seed=0,
        width=320,
        height=240,
        survey=SurveyConfig(headings=3),
    ) as bench:
        (box,) = bench.nodes("box")
        bench.explorer.constructor.notify_action("flip", box.id)
        result = FlipProgram().run(bench.context, box.id)
        assert result.success, result.message
        assert host_states(bench.world)["crate"].revealed
        toy = bench.world.body_pose("toy")[:2, 3]
        assert any(np.linalg.norm(n.centroid[:2] - toy) < 0.3 for n in bench.nodes("toy"))
        assert bench.robot.held_body() is None


def test_a_walk_that_fails_falls_back_on_the_next_plan() -> None:
    from curiousbot.robots.base import MotionResult

    from .harness import ScriptedNavigator

    class StuckOnce(ScriptedNavigator):
        """Stops short on the second walk (the first goes to the look pose)."""

        calls = 0

        def go_to(self, goal, *, ignore=(), timeout_s=60.0):  # type: ignore[no-untyped-def]
            StuckOnce.calls += 1
            if StuckOnce.calls == 2:
                return MotionResult(False, "timeout after 12.0 s, 0.1 m from the goal", 0.1, 12)
            return super().go_to(goal, ignore=ignore, timeout_s=timeout_s)

    graph = ObjectGraph()
    graph.add_node(ObjectNode(id=1, label="box", points=box_points()))
    robot = ScriptedRobot()
    context = scripted_context(graph, robot)
    context.navigator = StuckOnce(robot)
    result = FlipProgram().run(context, 1)
    assert result.success, result.message
    assert robot.commands.count("close_gripper") == 1


class _Fenced:
    """A navigator that answers path queries: no way to anywhere with x above `fence_x`
    (a separate part of the floor), the straight distance elsewhere; it records the goals
    it drove to."""

    def __init__(self, robot: ScriptedRobot, fence_x: float) -> None:
        from .harness import ScriptedNavigator

        self.inner = ScriptedNavigator(robot)
        self.robot, self.fence_x = robot, fence_x
        self.driven: list = []

    def path_lengths_m(self, goals, *, ignore=()):  # type: ignore[no-untyped-def]
        here = self.robot.base
        return [
            None if goal.x > self.fence_x else math.hypot(goal.x - here.x, goal.y - here.y)
            for goal in goals
        ]

    def go_to(self, goal, *, ignore=(), timeout_s=60.0):  # type: ignore[no-untyped-def]
        self.driven.append(goal)
        return self.inner.go_to(goal, ignore=ignore, timeout_s=timeout_s)


def test_flip_stands_only_where_the_navigator_finds_a_way() -> None:
    """The cheapest plans stand beyond the box (x > 2.3): the navigator knows no way there,
    so the robot parks on its own side rather than being refused there first."""
    graph = ObjectGraph()
    graph.add_node(ObjectNode(id=1, label="box", points=box_points(center=(2.0, 1.0), yaw=0.0)))
    robot = ScriptedRobot()
    robot.base = SE2Pose(4.0, 1.0, math.pi)  # the first look is from beyond the box
    context = scripted_context(graph, robot)
    context.navigator = _Fenced(robot, fence_x=2.3)
    result = FlipProgram().run(context, 1)
    assert result.success, result.message
    assert result.measures["plans_reachable"] < result.measures["plans"]
    walks = context.navigator.driven[1:]  # after the walk up to the box
    assert walks and all(goal.x <= 2.3 for goal in walks[:2])  # staging, then the base


def test_flip_with_no_way_to_any_place_to_stand_fails_unreachable_without_moving() -> None:
    graph = ObjectGraph()
    graph.add_node(ObjectNode(id=1, label="box", points=box_points(center=(2.0, 1.0), yaw=0.0)))
    robot = ScriptedRobot()
    robot.base = SE2Pose(0.7, 1.0, 0.0)  # where it looks from: no walk up needed
    context = scripted_context(graph, robot)
    context.navigator = _Fenced(robot, fence_x=-10.0)
    result = FlipProgram().run(context, 1)
    assert not result.success
    assert result.reason is FailureReason.UNREACHABLE
    assert "no way" in result.message
    assert "close_gripper" not in robot.commands


def _top_down_view(top_center_xy, size=(0.32, 0.28), yaw=0.4, top_z=0.22):
    """A frame from 1.5 m straight above (2.0, 1.0) that sees a box top at `top_center_xy`
    (None: bare floor), with its world camera pose."""
    from curiousbot.robots.base import CameraIntrinsics, Frame
    from curiousbot.skills.grasp_session import View

    k = CameraIntrinsics.from_fov(160, 120, math.radians(90.0))
    camera = np.eye(4)
    camera[:3, :3] = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
    camera[:3, 3] = (2.0, 1.0, 1.5)
    rows, cols = np.mgrid[0 : k.height, 0 : k.width]
    rays = np.stack([(cols - k.cx) / k.fx, (rows - k.cy) / k.fy, np.ones_like(cols)], axis=-1)
    depth = np.full((k.height, k.width), 1.5, dtype=np.float32)
    if top_center_xy is not None:
        xy = camera[:2, 3] + (rays * (1.5 - top_z)) @ camera[:3, :3].T[:, :2]
        c, s = math.cos(yaw), math.sin(yaw)
        d = xy - np.asarray(top_center_xy)
        local = np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], -1)
        on_top = np.all(np.abs(local) <= np.asarray(size) / 2.0, axis=-1)
        depth[on_top] = 1.5 - top_z
    frame = Frame(
        rgb=np.zeros((k.height, k.width, 3), dtype=np.uint8),
        depth_m=depth,
        intrinsics=k,
        t=0.0,
        world_T_camera_odom=camera,
    )
    return View(frame, camera)


@pytest.mark.parametrize(
    ("top_at", "rocked_back"),
    [((2.15, 1.08), True), (None, False)],
)
def test_a_box_that_rocked_back_upside_down_shows_its_top_near(top_at, rocked_back) -> None:
    from curiousbot.graph.skill import Skill
    from curiousbot.skills.grasp_session import GraspSession

    graph = ObjectGraph()
    graph.add_node(ObjectNode(id=1, label="box", points=box_points()))
    context = scripted_context(graph, ScriptedRobot())
    session = GraspSession(context, Skill.FLIP, 1)
    session.views.append(_top_down_view(top_at))
    before = footprint_from_points(box_points())
    nearby = FlipProgram()._top_nearby(session, before)
    assert (nearby > 0.5) is rocked_back, nearby


class _Partition:
    """A voxel map with a wall at x = 4 m (0.1 m thick) and a doorway for y in [2.4, 3.9]."""

    def labels_at(self, points_world: object) -> np.ndarray:
        from curiousbot.mapping.labels import VoxelLabel

        points = np.asarray(points_world, dtype=float).reshape(-1, 3)
        wall = (np.abs(points[:, 0] - 4.05) <= 0.05) & ((points[:, 1] < 2.4) | (points[:, 1] > 3.9))
        return np.where(wall, VoxelLabel.UNKNOWN, VoxelLabel.FREE).astype(np.uint8)


def test_a_side_look_turn_that_swings_the_body_into_a_wall_is_not_clear() -> None:
    """two_rooms seed 1: the robot looked at a box from just inside the doorway, its rear
    in the doorway; the side look's 0.7 rad turn swung the rear corner into the partition.
    That turn is refused by the voxel map; the same turn in the middle of the doorway, or
    without a map, is clear."""
    cfg = FlipConfig()
    graph = ObjectGraph()
    context = scripted_context(graph, ScriptedRobot())
    context.space_map = _Partition()
    look = SE2Pose(3.62, 3.45, -3.0)
    left = SE2Pose(look.x, look.y, look.yaw + cfg.side_look_rad)
    assert not turn_clear(context, look, left, cfg)
    middle = SE2Pose(3.62, 3.15, -3.0)
    assert turn_clear(context, middle, SE2Pose(middle.x, middle.y, middle.yaw + 0.7), cfg)
    context.space_map = None
    assert turn_clear(context, look, left, cfg)


def test_the_back_off_after_a_failure_stops_short_of_a_wall() -> None:
    """flip_boxes seed 5: parked facing away from the north wall, the full 0.35 m back-off
    drove the rear into it. The back-off is cut to what the voxel map leaves clear, and
    is the full length in the open."""
    from curiousbot.skills.flip import back_off_room_m

    class _Session:
        def __init__(self, context: object, pose: SE2Pose) -> None:
            self.context = context
            self.pose = pose

        def base_pose(self) -> SE2Pose:
            return self.pose

    cfg = FlipConfig()
    context = scripted_context(ObjectGraph(), ScriptedRobot())
    context.space_map = _Partition()
    # Facing -x, the rear 0.55 m towards the wall at x = 4 m (below the doorway).
    near = _Session(context, SE2Pose(3.25, 1.5, math.pi))
    short = back_off_room_m(near, cfg)  # type: ignore[arg-type]
    assert 0.0 < short < cfg.back_off_m
    far = _Session(context, SE2Pose(2.0, 1.5, math.pi))
    assert back_off_room_m(far, cfg) == cfg.back_off_m  # type: ignore[arg-type]
