"""The `open` program on a kinematic fake robot: target resolution, articulation, the arc
and line pulls with their re-estimation, grasp retries and the failure paths.

The fake robot (no simulator) moves exactly where it is told, except what it holds: a
fake door keeps its handle on the true arc about the true hinge, a fake drawer on its
slide up to its travel. The graph the program reads is built from synthetic points that
may disagree with the truth (a hinge a few centimetres off, a bar deeper than it looks),
so the tests check that the program corrects itself from how the handle actually moved.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest

from curiousbot.graph.node import ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import Skill
from curiousbot.robots.base import (
    CameraIntrinsics,
    Frame,
    GraspResult,
    MotionResult,
    SE2Pose,
)
from curiousbot.skills.base import FailureReason, SkillContext, SkillProgram
from curiousbot.skills.handle_geometry import rotate_about_axis_z
from curiousbot.skills.open import Articulation, OpenConfig, OpenSkill
from curiousbot.skills.open_approach import walk_to_stand
from curiousbot.skills.open_run import OpenRun
from curiousbot.skills.open_target import PartResolver

UP = np.array([0.0, 0.0, 1.0])


# -- the fake world -------------------------------------------------------------------------
@dataclass
class FakeDoor:
    """A vertical-hinged door: its handle bar center at `bar` when closed, turning about
    `hinge_xy` by `sign` (-1 clockwise seen from above) as it opens, up to `max_rad`."""

    hinge_xy: np.ndarray
    bar: np.ndarray
    sign: float = -1.0
    max_rad: float = 2.0
    angle: float = 0.0

    def handle_pose(self) -> np.ndarray:
        return rotate_about_axis_z(_at(self.bar), self.hinge_xy, self.sign * self.angle)

    def follow(self, wanted_xyz: np.ndarray) -> None:
        closed = self.bar[:2] - self.hinge_xy
        now = wanted_xyz[:2] - self.hinge_xy
        turn = math.atan2(closed[0] * now[1] - closed[1] * now[0], closed @ now)
        self.angle = float(np.clip(self.sign * turn, 0.0, self.max_rad))


@dataclass
class FakeDrawer:
    """A drawer sliding out along `normal` from its closed bar position, up to `travel_m`."""

    bar: np.ndarray
    normal: np.ndarray
    travel_m: float
    out_m: float = 0.0

    def handle_pose(self) -> np.ndarray:
        return _at(self.bar + self.out_m * self.normal)

    def follow(self, wanted_xyz: np.ndarray) -> None:
        out = float((wanted_xyz - self.bar) @ self.normal)
        self.out_m = float(np.clip(out, 0.0, self.travel_m))


def _at(position: np.ndarray, rotation: np.ndarray | None = None) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = np.eye(3) if rotation is None else rotation
    pose[:3, 3] = position
    return pose


@dataclass
class FakeRobot:
    """A kinematic robot: the base and the hand go where commanded (within `reach_m` of
    the base), unless the hand holds the fake door or drawer, which constrains it."""

    base: SE2Pose
    articulated: FakeDoor | FakeDrawer | None = None
    grasp_depth_window_m: tuple[float, float] = (-0.006, 0.02)  # TCP past the bar center
    never_holds: bool = False
    reach_m: float = 1.3
    wall_y: float | None = None  # a wall the graph does not know: the base cannot pass it
    hand: np.ndarray = field(default_factory=lambda: np.eye(4))
    holding: bool = False
    stowed: bool = True
    gripper_open: bool = True
    log: list[str] = field(default_factory=list)
    _grasp_offset: np.ndarray | None = None  # hand in the handle's frame when grasped

    def __post_init__(self) -> None:
        self.hand = self._stow_pose()

    def _stow_pose(self) -> np.ndarray:
        forward = np.array([math.cos(self.base.yaw), math.sin(self.base.yaw), 0.0])
        return _at(np.array([self.base.x, self.base.y, 0.7]) + 0.4 * forward)

    # sensing
    def cameras(self) -> list[str]:
        return ["front"]

    def observe(self, camera: str = "front") -> Frame:
        intrinsics = CameraIntrinsics.from_fov(32, 24, math.radians(87.0))
        return Frame(
            np.zeros((24, 32, 3), np.uint8),
            np.zeros((24, 32), np.float32),  # no depth: the program keeps the graph's view
            intrinsics,
            0.0,
            np.eye(4),
        )

    def odometry(self) -> SE2Pose:
        return self.base

    def gripper_pose(self) -> np.ndarray:
        return self.hand.copy()

    # the articulated part
    def _handle_pose(self) -> np.ndarray:
        assert self.articulated is not None
        return self.articulated.handle_pose()

    def _constrain(self, wanted: np.ndarray) -> np.ndarray:
        """Move the held part as close as it goes to where the hand is wanted."""
        assert self.articulated is not None and self._grasp_offset is not None
        self.articulated.follow((wanted @ np.linalg.inv(self._grasp_offset))[:3, 3])
        return self._handle_pose() @ self._grasp_offset

    # motions
    def move_base(self, goal: SE2Pose, timeout_s: float = 20.0) -> MotionResult:
        if self.wall_y is not None and goal.y + 0.33 > self.wall_y:
            self.log.append("move_base")
            return MotionResult(False, f"timeout after {timeout_s:.1f} s", 0.1, timeout_s)
        moved = goal.matrix() @ np.linalg.inv(self.base.matrix())
        self.base = goal
        self.log.append("move_base")
        if self.holding:
            wanted = moved @ self.hand
            self.hand = self._constrain(wanted)
            error = float(np.linalg.norm(self.hand[:3, 3] - wanted[:3, 3]))
            if error > 0.03:
                return MotionResult(False, f"timeout, {error:.3f} m off", error, 1.0)
        elif not self.stowed:
            self.hand = moved @ self.hand
        return MotionResult(True, "reached", 0.0, 1.0)

    def move_arm(self, world_T_gripper: np.ndarray, timeout_s: float = 10.0) -> MotionResult:
        target = np.asarray(world_T_gripper, dtype=float)
        self.log.append("move_arm")
        reach = math.hypot(target[0, 3] - self.base.x, target[1, 3] - self.base.y)
        if reach > self.reach_m:
            return MotionResult(False, "unreachable: IK stopped 0.1 m from the pose", 0.1, 0.0)
        self.stowed = False
        if self.holding:
            self.hand = self._constrain(target)
            error = float(np.linalg.norm(self.hand[:3, 3] - target[:3, 3]))
            if error > 0.02:
                return MotionResult(False, f"blocked: {error:.3f} m off", error, 0.5)
            return MotionResult(True, "reached", error, 0.5)
        self.hand = target
        return MotionResult(True, "reached", 0.0, 0.5)

    def stow_arm(self) -> MotionResult:
        assert not self.holding, "stowing while holding"
        self.stowed = True
        self.hand = self._stow_pose()
        self.log.append("stow_arm")
        return MotionResult(True, "reached", 0.0, 1.0)

    def open_gripper(self) -> GraspResult:
        self.holding, self.gripper_open = False, True
        self.log.append("open_gripper")
        return GraspResult(False, 0.15, "open")

    def close_gripper(self) -> GraspResult:
        self.gripper_open = False
        self.log.append("close_gripper")
        if self.never_holds or self.articulated is None:
            return GraspResult(False, 0.0, "closed on nothing")
        handle = self._handle_pose()
        offset = self.hand[:3, 3] - handle[:3, 3]
        approach = self.hand[:3, 2]
        deeper = float(offset @ approach)
        aside = float(np.linalg.norm(offset - deeper * approach))
        low, high = self.grasp_depth_window_m
        if low <= deeper <= high and aside < 0.04:
            self.holding = True
            self._grasp_offset = np.linalg.inv(handle) @ self.hand
            return GraspResult(True, 0.016, "holding")
        return GraspResult(False, 0.0, "closed on nothing")

    def sit(self) -> MotionResult:
        return MotionResult(True, "reached")

    def stand(self) -> MotionResult:
        return MotionResult(True, "reached")


class FakeNavigator:
    def __init__(self, robot: FakeRobot) -> None:
        self.robot = robot

    def go_to(self, goal: SE2Pose, *, ignore: tuple = (), timeout_s: float = 60.0) -> MotionResult:
        return self.robot.move_base(goal, timeout_s)


def _context(robot: FakeRobot, graph: ObjectGraph) -> SkillContext:
    return SkillContext(
        robot=robot,
        graph=graph,
        look=robot.observe,
        world_T_odom=lambda: np.eye(4),
        navigator=FakeNavigator(robot),
    )


# -- synthetic graphs -----------------------------------------------------------------------
def _plane_points(
    rng: np.random.Generator, y: tuple[float, float], z: tuple[float, float], x: float, n: int
) -> np.ndarray:
    return np.column_stack(
        [
            np.full(n, x) + rng.normal(0.0, 0.002, n),
            rng.uniform(*y, n),
            rng.uniform(*z, n),
        ]
    )


def _bar_points(
    rng: np.random.Generator, center: np.ndarray, axis: np.ndarray, length: float
) -> np.ndarray:
    s = rng.uniform(-length / 2, length / 2, 80)
    across = np.cross(np.array([-1.0, 0.0, 0.0]), axis)
    w = rng.uniform(-0.008, 0.008, 80)
    face = center + np.array([-0.008, 0.0, 0.0])  # the front face, towards -x
    return face + s[:, None] * axis + w[:, None] * across


def door_graph(
    handle_y: float = 1.26, hinge_y: float = 1.8, door_label: str = "door", bar_z: float = 0.45
) -> tuple[ObjectGraph, np.ndarray]:
    """A cabinet door in the x = 3.0 plane seen from -x: the door spans y in [1.2, 1.8]
    (hinge at 1.8 by its points), the vertical bar 0.035 m out at y = `handle_y`."""
    rng = np.random.default_rng(0)
    graph = ObjectGraph()
    lo, hi = sorted((handle_y - 0.06 * np.sign(hinge_y - handle_y), hinge_y))
    cabinet = graph.add_node(
        ObjectNode(10, "cabinet", points=_plane_points(rng, (lo, hi), (0.8, 0.8), 3.0, 200))
    )
    cabinet.merge_points(_plane_points(rng, (lo, hi), (0.0, 0.8), 3.4, 200))
    door = ObjectNode(11, door_label, points=_plane_points(rng, (lo, hi), (0.02, 0.78), 3.0, 1500))
    graph.add_node(door, parent=cabinet.id, relation=Relation.OF)
    bar = np.array([2.965, handle_y, bar_z])
    handle = ObjectNode(12, "handle", points=_bar_points(rng, bar, UP, 0.14))
    graph.add_node(handle, parent=door.id, relation=Relation.OF)
    return graph, bar


def drawer_graph(drawers: int = 2) -> tuple[ObjectGraph, list[np.ndarray]]:
    """A drawer unit in the x = 3.0 plane seen from -x, drawers stacked, handles horizontal."""
    rng = np.random.default_rng(1)
    graph = ObjectGraph()
    unit = graph.add_node(
        ObjectNode(20, "drawer_unit", points=_plane_points(rng, (1.2, 1.8), (0.0, 0.75), 3.02, 300))
    )
    bars = []
    for index in range(drawers):
        z0 = 0.05 + index * 0.3
        drawer = ObjectNode(
            21 + 2 * index,
            "drawer",
            points=_plane_points(rng, (1.22, 1.78), (z0, z0 + 0.28), 3.0, 600),
        )
        graph.add_node(drawer, parent=unit.id, relation=Relation.OF)
        bar = np.array([2.965, 1.5, z0 + 0.14])
        handle = ObjectNode(
            22 + 2 * index, "handle", points=_bar_points(rng, bar, np.array([0.0, 1.0, 0.0]), 0.16)
        )
        graph.add_node(handle, parent=drawer.id, relation=Relation.OF)
        bars.append(bar)
    return graph, bars


START = SE2Pose(1.2, 1.5, 0.0)


def _blob(bar: np.ndarray) -> np.ndarray:
    """A handle seen from afar: a few points round the bar's front, no axis to them."""
    rng = np.random.default_rng(3)
    offsets = rng.uniform(-0.01, 0.01, (8, 3)) * [0.0, 1.0, 1.0]
    return bar + np.array([-0.008, 0.0, 0.0]) + offsets


# -- target resolution and articulation -------------------------------------------------------
def test_resolve_each_name_the_planner_may_give() -> None:
    graph, _ = drawer_graph(drawers=2)
    resolver = PartResolver(graph)
    by_handle = resolver.resolve(24)
    assert by_handle is not None and (by_handle.handle, by_handle.panel, by_handle.unit) == (
        24,
        23,
        20,
    )
    by_drawer = resolver.resolve(21)
    assert by_drawer is not None and (by_drawer.handle, by_drawer.unit) == (22, 20)
    by_unit = resolver.resolve(20, robot_xy=(1.0, 1.5))
    assert by_unit is not None and by_unit.handle in (22, 24) and by_unit.panel is not None
    graph.node(by_unit.handle).explored = True
    again = resolver.resolve(20, robot_xy=(1.0, 1.5))
    assert again is not None and again.handle != by_unit.handle  # one not yet explored
    graph.add_node(ObjectNode(99, "sofa", points=np.zeros((0, 3))))
    assert resolver.resolve(99) is None
    assert resolver.resolve("nothing") is None


def test_an_unlinked_handle_touching_a_door_belongs_to_it() -> None:
    graph, _ = door_graph()
    graph.remove_edge(11, 12)  # the handle now hangs on the room
    parts = PartResolver(graph).resolve(11)
    assert parts is not None and parts.handle == 12 and parts.unit == 10


@pytest.mark.parametrize(("door_label", "unit_label"), [("door", "cabinet"), ("drawer", "cabinet")])
def test_a_vertical_bar_means_a_hinged_door(door_label: str, unit_label: str) -> None:
    """A detector may swap door and drawer: the bar's axis outweighs one wrong label."""
    graph, _ = door_graph(door_label=door_label)
    graph.node(10).label = unit_label
    context = _context(FakeRobot(START), graph)
    parts = PartResolver(graph).resolve(12)
    assert parts is not None
    geometry = OpenSkill()._estimate(context, parts)
    assert geometry is not None and geometry.articulation is Articulation.DOOR
    assert geometry.hinge is not None
    assert abs(geometry.hinge.hinge_xy[1] - 1.8) < 0.03
    assert geometry.door_width_m is not None and abs(geometry.door_width_m - 0.6) < 0.03


def test_a_horizontal_bar_on_a_drawer_slides() -> None:
    graph, _ = drawer_graph()
    parts = PartResolver(graph).resolve(22)
    assert parts is not None
    geometry = OpenSkill()._estimate(_context(FakeRobot(START), graph), parts)
    assert geometry is not None and geometry.articulation is Articulation.DRAWER
    assert float(geometry.plane.normal @ np.array([-1.0, 0.0, 0.0])) > 0.99


# -- the program ---------------------------------------------------------------------------
def _check_safe(robot: FakeRobot) -> None:
    assert robot.gripper_open and not robot.holding
    assert robot.stowed


@pytest.mark.parametrize("hinge_error_m", [0.0, 0.05])
@pytest.mark.parametrize("mirrored", [False, True])
def test_opens_a_door_about_the_hinge_it_finds(hinge_error_m: float, mirrored: bool) -> None:
    """The graph puts the hinge at the door's far edge; the true one may be 5 cm off."""
    handle_y, hinge_y = (1.74, 1.2) if mirrored else (1.26, 1.8)
    graph, bar = door_graph(handle_y=handle_y, hinge_y=hinge_y)
    true_hinge = np.array([3.01, hinge_y + (hinge_error_m if not mirrored else -hinge_error_m)])
    door = FakeDoor(true_hinge, bar, sign=1.0 if mirrored else -1.0)
    robot = FakeRobot(START, door)
    skill: SkillProgram = OpenSkill()
    result = skill.run(_context(robot, graph), 12)
    assert result.success, result.message
    assert result.skill is Skill.OPEN and result.moved == (11, 12)
    assert result.measures["opened_rad"] >= 0.9
    assert door.angle >= 0.9
    assert abs(result.measures["hinge_radius_m"] - np.linalg.norm(bar[:2] - true_hinge)) < 0.02
    _check_safe(robot)


def test_a_door_labelled_as_a_drawer_is_told_by_its_track() -> None:
    """Both labels wrong and no bar axis to go by: the program pulls straight, sees the
    handle turn, fits the hinge to the track and opens the door."""
    graph, bar = door_graph(door_label="drawer")
    graph.node(10).label = "drawer_unit"
    graph.node(12).set_points(_blob(bar))  # seen from afar: a blob, no axis
    door = FakeDoor(np.array([3.01, 1.8]), bar)
    robot = FakeRobot(START, door)
    result = OpenSkill().run(_context(robot, graph), 12)
    assert result.success, result.message
    assert result.measures["switched"] == 1.0 and result.measures["door"] == 1.0
    assert door.angle >= 0.9
    _check_safe(robot)


def test_a_drawer_labelled_as_a_door_is_told_by_its_track() -> None:
    graph, bars = drawer_graph()
    graph.node(21).label, graph.node(20).label = "door", "cabinet"
    graph.node(22).set_points(_blob(bars[0]))
    drawer = FakeDrawer(bars[0], np.array([-1.0, 0.0, 0.0]), travel_m=0.3)
    robot = FakeRobot(START, drawer)
    result = OpenSkill().run(_context(robot, graph), 22)
    assert result.success, result.message
    assert result.measures["switched"] == 1.0 and result.measures["door"] == 0.0
    assert drawer.out_m == pytest.approx(0.3, abs=0.01)
    _check_safe(robot)


def test_pulls_a_drawer_to_the_end_of_its_slide() -> None:
    graph, bars = drawer_graph()
    drawer = FakeDrawer(bars[1], np.array([-1.0, 0.0, 0.0]), travel_m=0.34)
    robot = FakeRobot(START, drawer)
    result = OpenSkill().run(_context(robot, graph), 23)  # the drawer named, not its handle
    assert result.success, result.message
    assert drawer.out_m == pytest.approx(0.34, abs=0.01)
    assert result.measures["pulled_m"] == pytest.approx(0.34, abs=0.02)
    assert result.moved == (23, 24)
    _check_safe(robot)


def test_a_long_pull_moves_the_base_when_the_arm_runs_out() -> None:
    graph, bars = drawer_graph()
    drawer = FakeDrawer(bars[0], np.array([-1.0, 0.0, 0.0]), travel_m=0.6)
    robot = FakeRobot(START, drawer, reach_m=1.0)
    result = OpenSkill(OpenConfig(drawer_max_m=0.75)).run(_context(robot, graph), 22)
    assert result.success, result.message
    assert drawer.out_m > 0.55
    assert result.measures["base_assist_steps"] >= 1


def test_a_long_drawer_is_pulled_only_as_far_as_drawer_max_m() -> None:
    graph, bars = drawer_graph()
    drawer = FakeDrawer(bars[0], np.array([-1.0, 0.0, 0.0]), travel_m=0.6)
    robot = FakeRobot(START, drawer)
    result = OpenSkill().run(_context(robot, graph), 22)
    assert result.success, result.message
    assert drawer.out_m == pytest.approx(OpenConfig().drawer_max_m, abs=0.01)


def test_a_missed_grasp_is_retried_with_the_next_parameters() -> None:
    """The bar is 2.5 cm deeper than the graph says: the first grasp closes on nothing,
    the deeper variant holds."""
    graph, bar = door_graph()
    door = FakeDoor(np.array([3.01, 1.8]), bar + np.array([0.025, 0.0, 0.0]))
    robot = FakeRobot(START, door, grasp_depth_window_m=(-0.004, 0.008))
    result = OpenSkill().run(_context(robot, graph), 12)
    assert result.success, result.message
    assert result.attempts == 2
    assert robot.log.count("close_gripper") == 2


def test_a_grasp_that_never_holds_ends_in_no_grasp_and_a_safe_robot() -> None:
    graph, bar = door_graph()
    robot = FakeRobot(START, FakeDoor(np.array([3.01, 1.8]), bar), never_holds=True)
    config = OpenConfig()
    result = OpenSkill(config).run(_context(robot, graph), 12)
    assert not result.success and result.reason is FailureReason.NO_GRASP
    assert result.attempts == len(config.grasp_variants)
    assert robot.log.count("close_gripper") == len(config.grasp_variants)
    _check_safe(robot)


def test_a_handle_out_of_reach_is_unreachable() -> None:
    graph, bar = door_graph()
    robot = FakeRobot(START, FakeDoor(np.array([3.01, 1.8]), bar), reach_m=0.3)
    result = OpenSkill().run(_context(robot, graph), 12)
    assert not result.success and result.reason is FailureReason.UNREACHABLE
    _check_safe(robot)


def test_a_node_without_points_is_target_lost() -> None:
    graph = ObjectGraph()
    graph.add_node(ObjectNode(1, "handle"))
    robot = FakeRobot(START)
    result = OpenSkill().run(_context(robot, graph), 1)
    assert not result.success and result.reason is FailureReason.TARGET_LOST
    assert "move_base" not in robot.log and "move_arm" not in robot.log
    _check_safe(robot)


def test_a_node_that_does_not_open_is_target_lost() -> None:
    graph = ObjectGraph()
    graph.add_node(ObjectNode(1, "sofa", points=np.random.default_rng(0).normal(size=(50, 3))))
    result = OpenSkill().run(_context(FakeRobot(START), graph), 1)
    assert not result.success and result.reason is FailureReason.TARGET_LOST
    missing = OpenSkill().run(_context(FakeRobot(START), graph), "ghost")
    assert missing.reason is FailureReason.TARGET_LOST


def test_a_door_without_a_handle_anywhere_is_target_lost() -> None:
    graph, _ = door_graph()
    graph.remove_node(12)
    robot = FakeRobot(START)
    result = OpenSkill().run(_context(robot, graph), 11)
    assert not result.success and result.reason is FailureReason.TARGET_LOST
    assert "no handle" in result.message
    _check_safe(robot)


def test_a_handle_moved_off_its_linked_drawer_takes_the_drawer_it_touches() -> None:
    """The constructor may re-place a pulled handle's node onto a sibling's detection; the
    old `of` link then points at a drawer far from the handle's points."""
    graph, _ = drawer_graph(drawers=2)
    graph.node(22).set_points(graph.node(24).points + np.array([0.0, 0.0, 0.002]))  # up top
    graph.remove_node(24)
    parts = PartResolver(graph).resolve(22)
    assert parts is not None and parts.panel == 23 and parts.unit == 20


def test_a_named_handle_that_jumps_to_a_sibling_during_the_looks_is_kept_where_it_was() -> None:
    """The constructor may move a handle's node onto a sibling drawer's handle while the
    skill looks; the skill opens the drawer whose handle the planner named."""
    graph, bars = drawer_graph(drawers=2)
    drawer = FakeDrawer(bars[0], np.array([-1.0, 0.0, 0.0]), travel_m=0.3)
    robot = FakeRobot(START, drawer)
    context = _context(robot, graph)
    sibling = graph.node(24).points.copy()

    def look() -> Frame:
        graph.node(22).set_points(sibling + np.array([0.0, 0.0, 0.001]))
        return robot.observe()

    context.look = look
    result = OpenSkill().run(context, 22)
    assert result.success, result.message
    assert drawer.out_m == pytest.approx(0.3, abs=0.01)


def test_a_base_stopped_by_a_wall_hands_the_turn_back_to_the_arm() -> None:
    """The graph has no walls: the base's first move round the hinge is stopped, and the
    arm turns the door the rest of the way."""
    graph, bar = door_graph()
    door = FakeDoor(np.array([3.01, 1.8]), bar)
    robot = FakeRobot(START, door, wall_y=1.85)
    result = OpenSkill().run(_context(robot, graph), 12)
    assert result.success, result.message
    assert door.angle >= 0.9
    assert result.measures["arm_wrapped"] == 1.0
    _check_safe(robot)


@pytest.mark.parametrize("kind", ["door", "drawer"])
def test_approach_and_grasp_poses(kind: str) -> None:
    """The stand faces the front from the configured standoff (a door's past the handle,
    away from the hinge); the hand approaches into the panel, closes across the bar, its
    x down for a vertical bar; a low vertical bar is approached tilted down."""
    from curiousbot.skills.open_config import GraspVariant

    graph, _ = door_graph(bar_z=0.25) if kind == "door" else drawer_graph()
    handle_id = 12 if kind == "door" else 22
    skill = OpenSkill()
    context = _context(FakeRobot(START), graph)
    parts = PartResolver(graph).resolve(handle_id)
    assert parts is not None
    geometry = skill._estimate(context, parts)
    assert geometry is not None
    stand = skill._grasp_stands(OpenRun(context, handle_id, skill.config), geometry)[0]
    assert abs(stand.yaw) < 0.05  # facing +x, into the front
    handle = geometry.handle.center
    if kind == "door":  # 1.0 m out, 0.1 m past the handle away from the hinge (y = 1.8)
        assert stand.x == pytest.approx(handle[0] - 1.0, abs=0.02)
        assert stand.y == pytest.approx(handle[1] - 0.1, abs=0.02)
    else:
        assert stand.x == pytest.approx(handle[0] - 0.85, abs=0.02)
        assert stand.y == pytest.approx(handle[1], abs=0.02)
    pose = skill._grasp_pose(geometry, GraspVariant())
    x, y, z = pose[:3, 0], pose[:3, 1], pose[:3, 2]
    assert abs(float(y @ geometry.handle.axis)) < 1e-6  # closes across the bar
    assert float(z @ np.array([1.0, 0.0, 0.0])) > math.cos(0.65)  # into the panel
    if kind == "door":
        assert float(x @ UP) < -0.75  # hand camera up
        assert float(z @ UP) < -0.3  # a vertical bar at 0.25 m: tilted down
    else:
        assert abs(float(z @ UP)) < 1e-6  # a horizontal bar: never tilted
    assert float((pose[:3, 3] - handle) @ z) == pytest.approx(skill.config.grasp_depth_m)


# -- reaching the view and the stand --------------------------------------------------------
FAR = SE2Pose(-1.0, 1.5, 0.0)  # too far from the views for a straight leg (1.2 m)


class PickyNavigator:
    """A path navigator that reaches only the poses its own pose search names (the square
    view and every stand have no path for its footprint), and records what it was asked."""

    def __init__(self, robot: FakeRobot, found: SE2Pose | None) -> None:
        self.robot, self.found = robot, found
        self.goals: list[SE2Pose] = []
        self.searches = 0

    def go_to(self, goal: SE2Pose, *, ignore: tuple = (), timeout_s: float = 60.0) -> MotionResult:
        self.goals.append(goal)
        if (
            self.found is not None
            and math.hypot(goal.x - self.found.x, goal.y - self.found.y) < 1e-6
        ):
            return self.robot.move_base(goal, timeout_s)
        return MotionResult(False, "unreachable: no path for the footprint", 1.0, 0.0)

    def facing_pose(
        self,
        target_xy: tuple[float, float],
        distance_m: tuple[float, float],
        *,
        direction_rad: float | None = None,
        max_angle_rad: float = math.pi,
        ignore: tuple = (),
    ) -> SE2Pose | None:
        self.searches += 1
        assert distance_m[0] < 1.27 < distance_m[1]  # about as far as the square view
        assert (
            direction_rad is not None
            and abs(math.remainder(direction_rad - math.pi, math.tau)) < 0.1
        )
        return self.found


def test_a_view_and_a_stand_the_navigator_cannot_plan_into_are_reached_another_way() -> None:
    """The square view is out of the navigator's reach (and too far for a straight leg):
    the robot views from the pose its search names (0.5 rad off the normal), then drives
    the short last leg to the stand itself, straight."""
    graph, bars = drawer_graph()
    drawer = FakeDrawer(bars[0], np.array([-1.0, 0.0, 0.0]), travel_m=0.3)
    robot = FakeRobot(FAR, drawer)
    handle = bars[0][:2]
    off = 1.27 * np.array([-math.cos(0.5), math.sin(0.5)])
    found = SE2Pose(*(handle + off), math.atan2(-off[1], -off[0]))
    navigator = PickyNavigator(robot, found)
    context = _context(robot, graph)
    context.navigator = navigator
    result = OpenSkill().run(context, 22)
    assert result.success, result.message
    assert navigator.searches == 1
    assert navigator.goals[0].y == pytest.approx(handle[1], abs=0.03)  # the square view first
    assert drawer.out_m == pytest.approx(0.3, abs=0.01)
    _check_safe(robot)


def test_no_view_anywhere_is_unreachable_and_the_robot_stays_put() -> None:
    graph, bars = drawer_graph()
    robot = FakeRobot(FAR, FakeDrawer(bars[0], np.array([-1.0, 0.0, 0.0]), travel_m=0.3))
    navigator = PickyNavigator(robot, None)
    context = _context(robot, graph)
    context.navigator = navigator
    result = OpenSkill().run(context, 22)
    assert not result.success and result.reason is FailureReason.UNREACHABLE
    assert "view" in result.message
    assert len(navigator.goals) > 3  # the fan round the normal was tried too
    assert robot.base == FAR  # every view too far for a straight leg of its own


class BlockedNavigator:
    """Refuses goals near any of `blocked_xy` (something stands there) and, until the
    robot has looked `looks_needed` times, every goal but a turn in place (the way lies
    through floor it has not seen free yet)."""

    def __init__(
        self, robot: FakeRobot, blocked_xy: list[np.ndarray], looks_needed: int = 0
    ) -> None:
        self.robot, self.blocked_xy, self.looks_needed = robot, blocked_xy, looks_needed
        self.looks = 0
        self.goals: list[SE2Pose] = []

    def look(self) -> Frame:
        self.looks += 1
        return self.robot.observe()

    def go_to(self, goal: SE2Pose, *, ignore: tuple = (), timeout_s: float = 60.0) -> MotionResult:
        self.goals.append(goal)
        here = self.robot.base
        turn_in_place = math.hypot(goal.x - here.x, goal.y - here.y) < 1e-6
        if not turn_in_place and self.looks < self.looks_needed:
            return MotionResult(False, "unreachable: no path for the footprint", 1.0, 0.0)
        if any(math.hypot(goal.x - b[0], goal.y - b[1]) < 0.3 for b in self.blocked_xy):
            return MotionResult(False, "unreachable: no pose within 0.25 m fits", 1.0, 0.0)
        return self.robot.move_base(goal, timeout_s)


def _shoe(graph: ObjectGraph, xy: tuple[float, float]) -> None:
    rng = np.random.default_rng(5)
    points = np.column_stack(
        [rng.uniform(xy[0] - 0.12, xy[0] + 0.12, 60), rng.uniform(xy[1] - 0.06, xy[1] + 0.06, 60)]
    )
    points = np.column_stack([points, rng.uniform(0.0, 0.1, 60)])
    graph.add_node(ObjectNode(90, "shoe", points=points))


def test_a_shoe_on_the_stand_adds_stands_turned_off_the_normal() -> None:
    """A shoe lies under the square stand's rear legs: after the square stand (the
    navigator may still fit the body there) come stands facing the handle from as far,
    turned off the normal, clear of the shoe; from one of them the drawer opens."""
    graph, bars = drawer_graph()
    handle = bars[0]
    square = handle[:2] + np.array([-0.85, 0.0])
    _shoe(graph, (square[0] - 0.35, square[1] + 0.1))
    drawer = FakeDrawer(handle, np.array([-1.0, 0.0, 0.0]), travel_m=0.3)
    robot = FakeRobot(START, drawer)
    skill = OpenSkill()
    context = _context(robot, graph)
    parts = PartResolver(graph).resolve(22)
    assert parts is not None
    geometry = skill._estimate(context, parts)
    assert geometry is not None
    run = OpenRun(context, 22, skill.config)
    stands = skill._grasp_stands(run, geometry)
    assert (stands[0].x, stands[0].y) == pytest.approx(tuple(square), abs=0.02)
    assert len(stands) > 1
    shoe = [b for i, b in run.boxes(geometry) if i == 90]
    for stand in stands[1:]:
        center = geometry.handle.center
        assert math.hypot(stand.x - center[0], stand.y - center[1]) == pytest.approx(0.85, 1e-6)
        toward = math.atan2(center[1] - stand.y, center[0] - stand.x)
        assert abs(math.remainder(stand.yaw - toward, math.tau)) < 1e-6  # facing the handle
        assert 0.2 < abs(stand.yaw) <= 0.61  # turned, at most 0.6 rad
        assert run.body_clear(stand, shoe, [])
    assert not run.body_clear(stands[0], shoe, [])
    grasped_from: list[SE2Pose] = []
    close = robot.close_gripper

    def close_and_note() -> GraspResult:
        grasped_from.append(robot.base)
        return close()

    robot.close_gripper = close_and_note  # type: ignore[method-assign]
    stand, _ = walk_to_stand(run, geometry, stands[1:])
    assert stand is not None
    assert skill._grasp(run, geometry)[0]
    assert abs(grasped_from[0].yaw) > 0.2


def test_a_taken_stand_is_unreachable_and_names_what_stands_on_it() -> None:
    graph, bars = drawer_graph()
    handle = bars[0]
    square = handle[:2] + np.array([-0.85, 0.0])
    _shoe(graph, (square[0] - 0.3, square[1]))
    robot = FakeRobot(START, FakeDrawer(handle, np.array([-1.0, 0.0, 0.0]), travel_m=0.3))
    context = _context(robot, graph)
    skill = OpenSkill()
    parts = PartResolver(graph).resolve(22)
    assert parts is not None
    geometry = skill._estimate(context, parts)
    assert geometry is not None
    stands = skill._grasp_stands(OpenRun(context, 22, skill.config), geometry)
    assert len(stands) > 1  # the square stand and turned ones
    context.navigator = BlockedNavigator(robot, [np.array([s.x, s.y]) for s in stands])
    # no straight legs of its own: the navigator is asked for every stand
    result = OpenSkill(OpenConfig(straight_leg_max_m=0.0)).run(context, 22)
    assert not result.success and result.reason is FailureReason.UNREACHABLE
    assert "shoe 90" in result.message and "where the robot must stand" in result.message
    assert result.blocked_by == (90,)  # for the planner to move
    _check_safe(robot)


def test_no_view_reachable_until_the_robot_looks_towards_the_handle() -> None:
    """Every view is out of the navigator's reach until the robot has looked (floor it
    had not seen free): it turns to face the handle, looks, and walks to the view."""
    graph, bars = drawer_graph()
    drawer = FakeDrawer(bars[0], np.array([-1.0, 0.0, 0.0]), travel_m=0.3)
    start = SE2Pose(-1.0, 0.2, 2.5)  # facing away, too far for a straight leg
    robot = FakeRobot(start, drawer)
    context = _context(robot, graph)
    navigator = BlockedNavigator(robot, [], looks_needed=1)
    context.navigator = navigator
    context.look = navigator.look
    result = OpenSkill().run(context, 22)
    assert result.success, result.message
    turn = next(g for g in navigator.goals if math.hypot(g.x - start.x, g.y - start.y) < 1e-6)
    toward = math.atan2(bars[0][1] - start.y, bars[0][0] - start.x)
    assert abs(math.remainder(turn.yaw - toward, math.tau)) < 0.02
    assert drawer.out_m == pytest.approx(0.3, abs=0.01)


def test_a_drive_that_turns_the_body_into_a_box_it_stands_beside_is_not_clear() -> None:
    """Household seed 1 after opening the cabinet: the rear corner stood within the margin
    of the coffee table; the drive to the view moved the center away but its turn swung
    the corner into the table. Checked with `keep_off_touched`, that drive is refused,
    while one straight away from the table (no turn) stays clear."""
    from curiousbot.skills.open_clearance import Box2

    graph, _ = door_graph()
    skill = OpenSkill()
    run = OpenRun(_context(FakeRobot(START), graph), 12, skill.config)
    table = Box2(np.array([1.96, 2.30]), np.array([2.68, 3.28]), 0.0, 0.45)
    here = SE2Pose(3.307, 2.189, -0.54)
    view = SE2Pose(2.683, 1.360, 0.279)
    assert not run.body_clear(here, [table], [])  # within the margin at the start
    assert run.body_clear(here, [table], [], 0.0)  # but not touching
    assert run.drive_clear(here, view, [table], [])  # the old rule: the center moves away
    assert not run.drive_clear(here, view, [table], [], keep_off_touched=True)
    away = SE2Pose(here.x + 0.3, here.y - 0.3, here.yaw)
    assert run.drive_clear(here, away, [table], [], keep_off_touched=True)
