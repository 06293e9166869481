"""The push skill: footprints from points, free space, routes, the plan, failure paths,
and one run through the simulator judged by the physics."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from curiousbot.graph.skill import Skill
from curiousbot.mapping.labels import VoxelLabel
from curiousbot.robots.base import SE2Pose
from curiousbot.skills.approach_pose import pose_facing, walk_lengths_m
from curiousbot.skills.approach_shape import Footprint, footprint_of
from curiousbot.skills.approach_space import Obstacle, Space, obstacles_of
from curiousbot.skills.base import FailureReason, SkillProgram
from curiousbot.skills.push import (
    PushConfig,
    PushProgram,
    PushScore,
    approach_pose,
    candidate_directions,
    floor_view_pose,
    plan_push,
    pressed_against,
    sweep_geometry,
)

from .fakes import FakeRobot, box_points, fake_context, graph_with


class BoxSpace:
    """A voxel-map stand-in: free inside `room` (x0, y0, x1, y1), OUTSIDE beyond it,
    UNKNOWN inside the given boxes."""

    def __init__(self, room: tuple[float, float, float, float], unknown=()) -> None:
        self.room, self.unknown = room, list(unknown)

    def labels_at(self, points_world):
        p = np.asarray(points_world, dtype=float).reshape(-1, 3)
        x0, y0, x1, y1 = self.room
        out = np.full(len(p), VoxelLabel.FREE, dtype=np.uint8)
        for bx0, by0, bx1, by1 in self.unknown:
            inside = (p[:, 0] >= bx0) & (p[:, 0] <= bx1) & (p[:, 1] >= by0) & (p[:, 1] <= by1)
            out[inside] = VoxelLabel.UNKNOWN
        beyond = (p[:, 0] < x0) | (p[:, 0] > x1) | (p[:, 1] < y0) | (p[:, 1] > y1)
        out[beyond] = VoxelLabel.OUTSIDE
        return out


# -- footprints ----------------------------------------------------------------------------


@pytest.mark.parametrize("yaw", [0.0, 0.3, 0.7, 1.2, -0.9, 2.5])
def test_footprint_of_an_l_shaped_view_finds_the_box(yaw: float) -> None:
    # Two faces and no top: what a camera at the box's height sees of a carton.
    points = box_points((2.0, 1.0), yaw, (0.5, 0.6, 0.55), faces=("-x", "-y"))
    fp = footprint_of(points)
    assert fp is not None
    turn = math.remainder(fp.yaw - yaw, math.pi / 2)
    assert abs(turn) < 0.05
    assert np.allclose(fp.center, (2.0, 1.0), atol=0.04)
    assert sorted(fp.half_m) == pytest.approx([0.25, 0.3], abs=0.03)
    assert fp.z_max_m == pytest.approx(0.55, abs=0.03)


def test_footprint_ignores_the_floor_and_too_few_points() -> None:
    points = box_points((0.0, 0.0), 0.0, (0.4, 0.4, 0.4))
    floor = np.column_stack([np.linspace(-2, 2, 50), np.zeros(50), np.zeros(50)])
    fp = footprint_of(np.concatenate([points, floor]))
    assert fp is not None and max(fp.half_m) < 0.25
    assert footprint_of(np.zeros((2, 3))) is None


def test_a_front_only_view_is_completed_away_from_the_viewer() -> None:
    points = box_points((3.0, 0.0), 0.0, (0.5, 0.6, 0.8), faces=("-x",))
    fp = footprint_of(points)
    assert fp is not None and min(fp.half_m) < 0.05
    done = fp.completed(np.array([1.0, 0.0]))
    assert done.half_along(np.array([1.0, 0.0])) == pytest.approx(0.3, abs=0.03)
    assert done.center[0] == pytest.approx(2.75 + 0.3, abs=0.04)  # near face stays put


def test_footprint_geometry_helpers() -> None:
    fp = Footprint((1.0, 2.0), math.pi / 2, (0.3, 0.2), 0.0, 0.5)
    assert fp.half_along(np.array([0.0, 1.0])) == pytest.approx(0.3)
    assert fp.half_along(np.array([1.0, 0.0])) == pytest.approx(0.2)
    assert fp.distance_to(np.array([[1.0, 2.0], [1.5, 2.0]])) == pytest.approx([0.0, 0.3])
    normal, angle = fp.face_normal_near(np.array([1.0, 0.1]))
    assert np.allclose(normal, (1.0, 0.0), atol=1e-9) and angle < 0.11


# -- free space ----------------------------------------------------------------------------


def test_space_counts_objects_walls_and_unseen_space() -> None:
    wall_space = BoxSpace((0, 0, 4, 4), unknown=[(2.0, 0.0, 3.0, 4.0)])
    chair = Obstacle("c", "chair", Footprint((1.0, 1.0), 0.0, (0.2, 0.2), 0.0, 0.8))
    space = Space([chair], wall_space)
    assert space.check(Footprint((1.0, 1.0), 0.0, (0.1, 0.1), 0, 0)).blocked == 1.0
    assert space.check(Footprint((2.5, 1.0), 0.0, (0.1, 0.1), 0, 0)).unknown == 1.0
    assert space.check(Footprint((4.5, 1.0), 0.0, (0.1, 0.1), 0, 0)).fixed == 1.0
    free = space.check(Footprint((1.0, 3.0), 0.0, (0.1, 0.1), 0, 0))
    assert free.free == 1.0 and free.blocked == 0.0


def test_free_run_stops_at_walls_and_tells_movable_things_apart() -> None:
    carton = Footprint((1.0, 1.0), 0.0, (0.25, 0.25), 0.0, 0.5)
    chair = Obstacle("c", "chair", Footprint((1.0, 1.6), 0.0, (0.2, 0.2), 0.0, 0.8))
    sofa = Obstacle("s", "sofa", Footprint((1.0, 1.6), 0.0, (0.2, 0.2), 0.0, 0.8))
    room = BoxSpace((0, 0, 1.7, 3))
    east = Space([], room).free_run(carton, np.array([1.0, 0.0]), 1.0)
    assert east.clear_m == pytest.approx(0.45, abs=0.06)  # the wall at x = 1.7
    north = Space([chair], room).free_run(carton, np.array([0.0, 1.0]), 1.0)
    assert north.clear_m < 0.2 and north.to_fixed_m > 0.9  # a chair can be shoved
    blocked = Space([sofa], room).free_run(carton, np.array([0.0, 1.0]), 1.0)
    assert blocked.to_fixed_m < 0.2


def test_obstacles_leave_out_the_target_its_parts_and_what_stands_on_it() -> None:
    graph = graph_with(
        (1, "large_box", box_points((1, 1), 0.0, (0.5, 0.5, 0.5))),
        (2, "chair", box_points((3, 1), 0.0, (0.45, 0.45, 0.8))),
    )
    from curiousbot.graph.node import ObjectNode

    graph.add_node(ObjectNode(3, "cup", points=box_points((1, 1), 0.0, (0.08, 0.08, 0.1))), 1, "on")
    ids = [o.node_id for o in obstacles_of(graph, ignore=(1,))]
    assert ids == [2]


# -- poses and routes ----------------------------------------------------------------------


def test_pose_facing_puts_the_point_ahead_at_the_distance() -> None:
    pose = pose_facing((2.0, 1.0), (0.0, 1.0), 0.8, ahead_m=0.57)
    assert pose.yaw == pytest.approx(math.pi / 2)
    ahead = np.array([pose.x, pose.y]) + 0.57 * np.array([math.cos(pose.yaw), math.sin(pose.yaw)])
    assert np.linalg.norm(ahead - (2.0, 1.0)) == pytest.approx(0.8)


# -- the plan ------------------------------------------------------------------------------


def test_plan_pushes_away_from_a_wall_and_across_the_line_of_sight() -> None:
    # Viewer at the origin looking along +x; the carton stands close to a wall at y = 1.6.
    carton = Footprint((2.5, 1.2), 0.0, (0.25, 0.3), 0.0, 0.55)
    space = Space([], BoxSpace((-1, -3, 6, 1.6)))
    plan = plan_push(carton, np.array([0.0, 1.2]), space, PushConfig())
    assert plan.direction[1] < -0.7  # away from the wall, across the sight line
    assert plan.lateral >= 0.8 and plan.push_m >= 0.35 and plan.blocked == 0.0
    # With a hand's width between the carton and the wall, straight across it is.
    roomier = Space([], BoxSpace((-1, -3, 6, 1.9)))
    plan = plan_push(carton, np.array([0.0, 1.2]), roomier, PushConfig())
    assert plan.direction[1] < -0.95 and plan.mode == "sweep"


def test_plan_keeps_clear_of_fixed_furniture_and_prefers_a_clean_push() -> None:
    carton = Footprint((2.5, 0.0), 0.0, (0.25, 0.3), 0.0, 0.55)
    sofa = Obstacle("s", "sofa", Footprint((2.5, -0.9), 0.0, (0.4, 0.4), 0.0, 0.8))
    space = Space([sofa], BoxSpace((-1, -3, 6, 3)))
    plan = plan_push(carton, np.array([0.0, 0.0]), space, PushConfig())
    assert plan.direction[1] > 0.9


@pytest.mark.parametrize("carton_side", [1.0, -1.0])
def test_a_carton_is_not_pushed_against_another_carton(carton_side: float) -> None:
    # As in push_boxes seed 0: a carton between another carton and a chair, 0.35 m from
    # each. Pressed against the other carton, the two became one node and the other's
    # hiding place was never explored: shoving the chair is the lesser evil.
    target = Footprint((3.1, 2.0), 0.0, (0.3, 0.3), 0.0, 0.54)
    other = Footprint((3.1, 2.0 + carton_side * 0.95), 0.0, (0.3, 0.3), 0.0, 0.54)
    chair = Footprint((3.1, 2.0 - carton_side * 0.95), 0.0, (0.3, 0.3), 0.0, 0.85)
    obstacles = [Obstacle("a", "large_box", other), Obstacle("c", "chair", chair)]
    space = Space(obstacles, BoxSpace((0, 0, 5, 5)))
    viewer = np.array([1.45, 2.0])
    plan = plan_push(target, viewer, space, PushConfig(), label="large_box")
    assert plan.direction[1] * carton_side < -0.7, plan  # towards the chair
    assert plan.lateral > 0.9 and plan.push_m >= PushConfig().min_push_m
    # Without another carton near, the label changes nothing.
    alone = Space([Obstacle("c", "chair", chair)], BoxSpace((0, 0, 5, 5)))
    a = plan_push(target, viewer, alone, PushConfig())
    b = plan_push(target, viewer, alone, PushConfig(), label="large_box")
    assert np.allclose(a.direction, b.direction) and a.score == pytest.approx(b.score)


def test_a_push_stops_short_of_an_obstruction_still_to_explore() -> None:
    # A chair 0.45 m north of the carton hides something of its own: shoved along, it
    # would stand in its own way. A wall 0.2 m south leaves only the north.
    config = PushConfig()
    target = Footprint((3.1, 2.0), 0.0, (0.3, 0.3), 0.0, 0.54)
    chair = Footprint((3.1, 3.05), 0.0, (0.3, 0.3), 0.0, 0.85)
    room = BoxSpace((0, 1.5, 5, 5))
    viewer = np.array([1.45, 2.0])
    pending = Space([Obstacle("c", "chair", chair, pending=True)], room)
    plan = plan_push(target, viewer, pending, config)
    assert plan.direction[1] > 0.9
    assert config.short_push_m <= plan.push_m <= 0.45 - config.tight_margin_m + 1e-6
    explored = Space([Obstacle("c", "chair", chair)], room)
    assert plan_push(target, viewer, explored, config).push_m >= plan.push_m


def test_a_push_that_only_clips_an_obstruction_still_to_explore_counts_against_it() -> None:
    # As in push_boxes seed 4: the chair to explore stands north-east of the carton and
    # overlaps a tenth of the carton's way north (the free run lets a quarter pass). A
    # wall 0.4 m south leaves north, or north-west clear of the chair's corner.
    config = PushConfig()
    target = Footprint((3.1, 2.0), 0.0, (0.3, 0.3), 0.0, 0.54)
    chair = Footprint((3.6, 2.85), 0.0, (0.25, 0.25), 0.0, 0.85)
    room = BoxSpace((0, 1.3, 5, 5))
    viewer = np.array([1.45, 2.0])
    pending = [Obstacle("c", "chair", chair, pending=True)]
    plan = plan_push(target, viewer, Space(pending, room), config)
    assert plan.direction[1] > 0.7 and plan.push_m >= config.min_push_m, plan
    assert plan.direction[0] < -0.1  # north-west, past the chair's corner
    assert pressed_against(target, plan, pending, config) is None
    # Explored, the chair may be clipped: straight north is the best view.
    explored = [Obstacle("c", "chair", chair)]
    assert plan_push(target, viewer, Space(explored, room), config).direction[0] > -0.05


def test_an_arm_reaching_over_a_measured_surface_is_walled() -> None:
    # As in two_rooms seed 0: a stance across a partition from the chair; the arm's way
    # from the body front to the slot runs through the wall (UNKNOWN in the voxel map).
    from curiousbot.skills.push import _arm_walled

    config = PushConfig()
    carton = Footprint((2.5, 0.0), 0.0, (0.25, 0.3), 0.0, 0.55)
    sight = np.array([-1.0, 0.0])  # seen from the east
    start, gripper = sweep_geometry(carton, np.array([0.0, 1.0]), sight, config)
    free = Space([], BoxSpace((-1, -3, 6, 3)))
    assert _arm_walled(free, carton, start, gripper, config) == 0.0
    wall = Space([], BoxSpace((-1, -3, 6, 3), unknown=[(2.55, -3, 2.8, 3)]))
    assert _arm_walled(wall, carton, start, gripper, config) > config.arm_walled_max
    beyond = Space([], BoxSpace((-1, -3, 2.6, 3)))  # the room ends there
    assert _arm_walled(beyond, carton, start, gripper, config) > config.arm_walled_max


def test_a_push_keeps_out_of_the_floor_before_an_obstruction_still_to_explore() -> None:
    # As in household: a chair 0.6 m south-west of a closed cabinet's front. Pushed north
    # it would stand where the robot must stand to open the cabinet; south is as good a view.
    chair = Footprint((3.6, 1.0), 0.0, (0.25, 0.25), 0.0, 0.85)
    cabinet = Footprint((4.75, 1.8), 0.0, (0.25, 0.45), 0.0, 0.9)
    room = BoxSpace((0, -1.5, 5.0, 4.5))
    viewer = np.array([1.6, 1.0])
    pending = Space([Obstacle("k", "cabinet", cabinet, pending=True)], room)
    plan = plan_push(chair, viewer, pending, PushConfig())
    assert plan.direction[1] < -0.7, plan  # away from the cabinet's front
    # Once the cabinet is explored, its floor is no longer kept.
    explored = Space([Obstacle("k", "cabinet", cabinet)], room)
    free = plan_push(chair, viewer, explored, PushConfig())
    assert free.score <= plan.score


def test_a_push_whose_place_the_navigator_cannot_reach_loses_to_one_it_can() -> None:
    # A carton in the open: pushing it north or south across the line of sight both work.
    carton = Footprint((2.5, 0.0), 0.0, (0.25, 0.3), 0.0, 0.55)
    space = Space([], BoxSpace((-1, -3, 6, 3)))
    here, viewer = SE2Pose(0.5, 0.0, 0.0), np.array([1.07, 0.0])
    free = plan_push(carton, viewer, space, PushConfig(), here, lambda goals: [1.0] * len(goals))
    asked: list[SE2Pose] = []

    def walk_m(goals):  # the navigator finds no way to the side the free choice took
        asked.extend(goals)
        side = float(free.direction[1])
        return [None if (g.y - carton.center[1]) * side < 0 else 1.0 for g in goals]

    plan = plan_push(carton, viewer, space, PushConfig(), here, walk_m)
    assert asked, "the navigator was never asked"
    assert float(plan.direction[1]) * float(free.direction[1]) < 0  # the other side
    assert plan.lateral >= 0.8 and plan.score < free.score + PushScore().unreachable
    # A sweep's way ends short of its start: the navigator keeps a margin from objects.
    sweep = replace(plan, mode="sweep")
    goal = approach_pose(sweep, 0.3)
    assert math.hypot(goal.x - plan.start.x, goal.y - plan.start.y) == pytest.approx(0.3)
    assert goal.yaw == plan.start.yaw


def test_when_the_best_ten_cannot_be_reached_the_rest_are_routed_too() -> None:
    # As in household seed 8: the navigator finds no way to the stops of the ten best.
    carton = Footprint((2.5, 0.0), 0.0, (0.25, 0.3), 0.0, 0.55)
    space = Space([], BoxSpace((-1, -3, 6, 3)))
    here, viewer = SE2Pose(0.5, 0.0, 0.0), np.array([1.07, 0.0])
    config = PushConfig()
    asked: list[SE2Pose] = []

    def walk_m(goals):
        first = len(asked)
        asked.extend(goals)
        return [None if first + i < config.routed_candidates else 1.0 for i in range(len(goals))]

    plan = plan_push(carton, viewer, space, config, here, walk_m)
    assert len(asked) > config.routed_candidates
    assert plan.score < PushScore().unreachable  # a stop it can reach
    assert plan.push_m >= config.min_push_m and plan.blocked <= PushScore().blocked_max
    # When the best ten can be reached, no more are asked for.
    reachable: list[SE2Pose] = []

    def walk_all(goals):
        reachable.extend(goals)
        return [1.0] * len(goals)

    plan_push(carton, viewer, space, config, here, walk_all)
    assert 0 < len(reachable) <= config.routed_candidates + 2  # whole batches of 3


def test_walk_lengths_ask_a_route_query_navigator_or_fall_back_on_distance() -> None:
    robot = FakeRobot(pose=SE2Pose(1.0, 0.0, 0.0))
    context = fake_context(graph_with(), robot)
    goals = [SE2Pose(4.0, 4.0, 0.0), SE2Pose(1.0, 2.0, 0.0)]
    assert walk_lengths_m(context, goals) == pytest.approx([5.0, 2.0])

    class Walled:
        def go_to(self, goal, *, ignore=(), timeout_s=60.0):
            raise AssertionError("asking must not move the robot")

        def path_lengths_m(self, goals, *, ignore=()):
            return [None if g.x > 3.0 else 9.0 for g in goals]

    context.navigator = Walled()
    assert walk_lengths_m(context, goals) == [None, 9.0]


def test_sweep_puts_the_gripper_beside_the_trailing_face_within_reach() -> None:
    config = PushConfig()
    carton = Footprint((2.5, 0.0), 0.0, (0.25, 0.3), 0.0, 0.55)
    direction, sight = np.array([0.0, -1.0]), np.array([1.0, 0.0])
    base, gripper = sweep_geometry(carton, direction, sight, config)
    assert gripper[1] == pytest.approx(0.3 + config.slot_gap_m)  # beside the +y face
    assert gripper[0] == pytest.approx(2.5)  # at mid-depth
    assert base.yaw == pytest.approx(0.0)  # facing the object from the viewer's side
    ahead = gripper[0] - base.x
    assert ahead <= config.reach_m + 1e-9
    assert base.x + config.body.front_m < 2.25  # the body stays short of the near face
    for d in candidate_directions(carton, sight, config):
        assert abs(float(np.linalg.norm(d)) - 1.0) < 1e-9


# -- failure paths -------------------------------------------------------------------------


def test_push_program_satisfies_the_contract() -> None:
    assert isinstance(PushProgram(), SkillProgram)
    assert PushProgram.skill is Skill.PUSH


def test_a_missing_node_or_one_without_points_is_target_lost() -> None:
    graph = graph_with((1, "chair", np.zeros((0, 3))))
    robot = FakeRobot()
    result = PushProgram().run(fake_context(graph, robot), 1)
    assert not result.success and result.reason is FailureReason.TARGET_LOST
    result = PushProgram().run(fake_context(graph, robot), 99)
    assert result.reason is FailureReason.TARGET_LOST and "99" in result.message
    assert robot.calls == []  # nothing moved


def test_a_carton_boxed_in_by_obstructions_to_explore_is_put_off_once() -> None:
    graph = graph_with(
        (1, "large_box", box_points((2.5, 0.0), 0.0, (0.5, 0.6, 0.55))),
        (2, "chair", box_points((2.5, 0.95), 0.0, (0.5, 0.5, 0.85))),
        (3, "large_box", box_points((2.5, -0.95), 0.0, (0.5, 0.5, 0.55))),
    )
    for neighbor in (2, 3):
        graph.node(neighbor).obstruction = True
    robot = FakeRobot(pose=SE2Pose(0.8, 0.0, 0.0))
    config = PushConfig(fan_rad=0.0)  # straight across only: into a neighbor either way
    program = PushProgram(config)
    first = program.run(fake_context(graph, robot), 1)
    assert not first.success and first.reason is FailureReason.BLOCKED
    assert "still to explore" in first.message and "move_base" not in robot.calls
    second = program.run(fake_context(graph, robot), 1)  # the planner came back to it
    assert "still to explore" not in second.message and "move_base" in robot.calls
    # Once the neighbors are explored, nothing is put off.
    for neighbor in (2, 3):
        graph.node(neighbor).explored = True
    third = PushProgram(config).run(fake_context(graph, FakeRobot(pose=SE2Pose(0.8, 0, 0))), 1)
    assert "still to explore" not in third.message


def test_a_floor_hidden_behind_the_object_is_looked_at_before_giving_up() -> None:
    # A carton 0.05 m from a wall beyond it; the floor north and south of it is hidden
    # (UNKNOWN, as behind it from an earlier view) until the robot looks at it.
    graph = graph_with((1, "large_box", box_points((2.5, 0.0), 0.0, (0.5, 0.6, 0.55))))
    hidden_floor = [(1.9, -1.5, 3.3, -0.3), (1.9, 0.3, 3.3, 1.5)]

    def run(clears: bool):
        robot = FakeRobot(pose=SE2Pose(0.8, 0.0, 0.0))
        context = fake_context(graph, robot)
        space_map = BoxSpace((-1, -3, 2.8, 3), unknown=hidden_floor)
        context.space_map = space_map
        looks: list[SE2Pose] = []

        def look():
            looks.append(robot.pose)
            if clears:
                space_map.unknown = []
            return robot.observe()

        context.look = look
        return PushProgram().run(context, 1), looks, robot

    result, looks, robot = run(clears=True)
    assert looks, "the robot never looked"
    first = looks[0]  # faced the floor north or south of the carton
    off = [
        abs(math.remainder(first.yaw - math.atan2(y - first.y, 2.5 - first.x), math.tau))
        for y in (-0.6, 0.6)
    ]
    assert min(off) < 0.3, (first, off)
    assert "move_base" in robot.calls, result.message  # then it pushed
    assert abs(result.measures.get("direction_y", 0.0)) > 0.9, result
    # Floor that stays hidden ends in 'no way' after that one look.
    result, looks, robot = run(clears=False)
    assert not result.success and result.reason is FailureReason.BLOCKED
    assert "no way" in result.message and len(looks) == 1 and "move_base" not in robot.calls


def test_the_robot_backs_off_to_where_the_loops_look_can_turn_it() -> None:
    # As in push_boxes seed 5: backed off 0.33 m from the south wall, facing along it;
    # turning to the carton and 0.35 rad beyond swept the body's corner into the wall.
    graph = graph_with((1, "large_box", box_points((2.5, 0.8), 0.0, (0.5, 0.6, 0.55))))
    robot = FakeRobot(pose=SE2Pose(1.6, 0.45, 0.0))
    context = fake_context(graph, robot)
    context.space_map = BoxSpace((-1, 0.0, 6, 4))
    program = PushProgram()
    carton = footprint_of(graph.node(1).points)
    assert carton is not None
    here = SE2Pose(1.6, 0.45, 0.0)

    def face(xy):
        return math.atan2(carton.center[1] - xy[1], carton.center[0] - xy[0])

    back = np.array([1.25, 0.45])
    spot = program._turning_room(context, here, back, carton, 1, face)
    assert spot[1] > 0.6 and float(np.linalg.norm(spot - back)) <= 0.5, spot
    # With room to turn, it stays where it backed off to.
    roomy = np.array([1.25, 1.2])
    here_roomy = SE2Pose(1.6, 1.2, 0.0)
    assert np.allclose(program._turning_room(context, here_roomy, roomy, carton, 1, face), roomy)


def test_floor_view_pose_faces_the_floor_the_push_goes_to() -> None:
    carton = Footprint((2.5, 0.0), 0.0, (0.25, 0.3), 0.0, 0.55)
    plan = plan_push(
        carton, np.array([0.0, 0.0]), Space([], BoxSpace((-1, -3, 6, 0.35))), PushConfig()
    )
    view = floor_view_pose(plan, carton, 0.3)
    goal = approach_pose(plan, 0.3)
    assert (view.x, view.y) == pytest.approx((goal.x, goal.y))
    target = carton.center + plan.direction * (carton.half_along(plan.direction) + plan.push_m / 2)
    assert view.yaw == pytest.approx(math.atan2(target[1] - view.y, target[0] - view.x))


def test_a_gripper_that_cannot_reach_beside_the_object_fails_blocked_and_stows() -> None:
    points = box_points((2.5, 0.0), 0.0, (0.5, 0.6, 0.55))
    graph = graph_with((1, "large_box", points))
    robot = FakeRobot(pose=SE2Pose(0.8, 0.0, 0.0), arm_message="unreachable: IK")
    context = fake_context(graph, robot)
    result = PushProgram(PushConfig(score=PushScore(base_mode=20.0))).run(context, 1)
    assert not result.success and result.reason is FailureReason.BLOCKED
    assert "gripper" in result.message
    assert robot.calls[-1] != "move_arm" and "stow_arm" in robot.calls
    assert result.duration_s > 0.0


# -- in the simulator ----------------------------------------------------------------------


@pytest.mark.sim
def test_push_moves_the_chair_so_the_toy_behind_it_shows() -> None:
    from curiousbot.sim.reveal_state import host_states

    from .harness import skill_bench

    with skill_bench("push_boxes", seed=2, width=320, height=240) as bench:
        chairs = bench.nodes("chair")
        assert len(chairs) == 1
        chair = chairs[0].id
        result = PushProgram().run(bench.context, chair)
        bench.explorer.constructor.notify_action("push", chair)
        bench.context.look()
        state = host_states(bench.world)["chair"]
        assert result.success, result.message
        assert result.moved == (chair,)
        assert state.revealed and state.measure >= 0.35
        assert bench.world.body_pose("chair")[2, 2] > 0.95  # still upright
        assert chair in bench.graph and len(bench.nodes("chair")) == 1  # not lost
        toys = bench.nodes("toy")
        assert toys, "the toy behind the chair was not seen after the push"
