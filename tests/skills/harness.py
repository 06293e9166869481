"""A simulated bench for skill programs: a scene, the sim robot, perception, a context.

The robot looks around with the real perception stack (rendered pixels, the noisy sim
detector, SLAM, the graph constructor with its voxel map), so a skill is grounded on a
graph built from pixels. Only the bench itself and the test's final check read
simulator state; the skill program gets a `SkillContext` and nothing else.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from curiousbot.agent import Explorer, SurveyConfig
from curiousbot.components import BUILTIN
from curiousbot.config import ExplorerConfig, with_overrides
from curiousbot.eval.session import sim_session
from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.robots.base import Frame, GraspResult, MotionResult, Robot, SE2Pose
from curiousbot.skills.base import Navigator, SkillContext
from curiousbot.skills.navigation import PathNavigator


class DirectNavigator:
    """Drives straight to a world-frame goal (no path planning): a stand-in for tests."""

    def __init__(self, robot: Robot, explorer: Explorer) -> None:
        self.robot, self.explorer = robot, explorer

    def go_to(
        self, goal: SE2Pose, *, ignore: tuple[NodeId, ...] = (), timeout_s: float = 60.0
    ) -> MotionResult:
        odom_T_goal = np.linalg.inv(self.explorer.world_T_odom()) @ goal.matrix()
        return self.robot.move_base(SE2Pose.from_matrix(odom_T_goal), timeout_s)


class RobotContacts:
    """Counts, per other body, the control ticks in which a robot geom touches anything but
    the floor (cloth: "flex"). Wraps `world.step`; the bench's own check, never the skill's."""

    def __init__(self, world: Any) -> None:
        model = world.model
        base = model.body("robot/base").id

        def is_robot(geom: int) -> bool:
            body = int(model.geom_bodyid[geom])
            while body not in (0, base):
                body = int(model.body_parentid[body])
            return body == base

        self._robot = np.array([is_robot(g) for g in range(model.ngeom)], dtype=bool)
        self._floor = model.geom("world/floor").id
        self._model = model
        self.touched: dict[str, int] = {}
        self._step = world.step

        def step(n: int = 1) -> None:
            self._step(n)
            self._count(world.data)

        world.step = step

    def _count(self, data: Any) -> None:
        if data.ncon == 0:
            return
        pairs = np.asarray(data.contact.geom[: data.ncon], dtype=np.int64)
        robot = np.where(pairs >= 0, self._robot[np.maximum(pairs, 0)], False)
        for index in np.flatnonzero(robot[:, 0] != robot[:, 1]):
            g1, g2 = (int(g) for g in pairs[index])
            other = g2 if robot[index, 0] else g1
            if other == self._floor:
                continue
            if other < 0:
                name = "flex"
            else:
                body = self._model.body(int(self._model.geom_bodyid[other])).name
                name = body or self._model.geom(other).name
            self.touched[name] = self.touched.get(name, 0) + 1

    @property
    def total(self) -> int:
        return sum(self.touched.values())


@dataclass
class SkillBench:
    world: Any  # SimWorld: for the test's final check only
    robot: Any  # SimRobot
    explorer: Explorer
    context: SkillContext
    contacts: RobotContacts

    @property
    def graph(self) -> ObjectGraph:
        return self.explorer.graph

    def nodes(self, label: str) -> list[ObjectNode]:
        return [n for n in self.graph.non_root_nodes() if n.label == label]

    def walk_to_face(self, xy: tuple[float, float], distance_m: float = 1.6) -> None:
        """Drive (straight, ground-truth free) to face `xy` from `distance_m` and look around."""
        here = self.robot.odometry()
        heading = math.atan2(xy[1] - here.y, xy[0] - here.x)
        goal = SE2Pose(
            xy[0] - distance_m * math.cos(heading), xy[1] - distance_m * math.sin(heading), heading
        )
        self.context.navigator.go_to(goal)
        self.explorer.survey(SurveyConfig(headings=3))


@contextmanager
def skill_bench(
    scene: str,
    seed: int = 0,
    *,
    noise: bool = True,
    estimator: str = "rgbd",
    width: int = 640,
    height: int = 480,
    survey: SurveyConfig | None = None,
    navigator: str = "direct",
    routed: bool | None = None,
) -> Iterator[SkillBench]:
    """Build the scene, let the robot look around, and yield a bench with a context.

    `navigator`: "direct" (default) drives straight to goals; "path" plans around what
    the map and the graph know (`curiousbot.skills.navigation.PathNavigator`, what the
    exploration loop uses). `routed` is accepted for older benches and ignored.
    """
    from curiousbot.robots.sim import SIM_COMPONENTS, SimRobotConfig
    from curiousbot.sim.scene import load_scene

    if routed is False:
        navigator = "direct"
    robot_config = (
        SimRobotConfig(width=width, height=height, hand_camera=False)
        if noise
        else SimRobotConfig.noiseless(width=width, height=height, hand_camera=False)
    )
    config = with_overrides(
        ExplorerConfig(),
        {"slam.estimator": estimator, "detector.settings.sim.noise": noise, "survey": survey},
        BUILTIN | SIM_COMPONENTS,
    )
    with sim_session(
        load_scene(scene, seed=seed), config, seed=seed, robot_config=robot_config
    ) as session:
        robot, explorer = session.robot, session.explorer
        contacts = RobotContacts(session.world)
        explorer.survey()

        def look() -> Frame:
            return explorer.perceive().frame

        if navigator == "path":
            nav: Navigator = PathNavigator.from_constructor(
                robot, explorer.constructor, explorer.world_T_odom, perceive=look
            )
        elif navigator == "direct":
            nav = DirectNavigator(robot, explorer)
        else:
            raise ValueError(f"unknown navigator {navigator!r}; valid: direct, path")
        context = SkillContext(
            robot=robot,
            graph=explorer.graph,
            look=look,
            world_T_odom=explorer.world_T_odom,
            navigator=nav,
            rng=np.random.default_rng(seed),
            space_map=explorer.constructor.space_map,  # type: ignore[arg-type]
            notify_action=explorer.constructor.notify_action,
        )
        yield SkillBench(session.world, robot, explorer, context, contacts)


class ScriptedRobot:
    """A `Robot` without physics, for the failure paths of skill programs.

    Base and arm motions succeed at once (or as `arm_result` says); `close_gripper`
    reports `holding`; every frame is an empty 64 x 48 view (no depth), so programs
    fall back on the graph's points. It records the commands it got.
    """

    def __init__(self, holding: bool = True, arm_result: MotionResult | None = None) -> None:
        from curiousbot.robots.base import CameraIntrinsics

        self.holding = holding
        self.arm_result = arm_result or MotionResult(True, "reached", 0.0, 0.5)
        self.base = SE2Pose(0.0, 0.0, 0.0)
        self.gripper = np.eye(4)
        self.t = 0.0
        self.commands: list[str] = []
        self.intrinsics = CameraIntrinsics.from_fov(64, 48, math.radians(87.0))

    def cameras(self) -> list[str]:
        return ["front"]

    def observe(self, camera: str = "front") -> Frame:
        self.commands.append("observe")
        return Frame(
            rgb=np.zeros((48, 64, 3), dtype=np.uint8),
            depth_m=np.zeros((48, 64), dtype=np.float32),
            intrinsics=self.intrinsics,
            t=self.t,
            world_T_camera_odom=self.base.matrix(0.5),
        )

    def odometry(self) -> SE2Pose:
        return self.base

    def move_base(self, goal: SE2Pose, timeout_s: float = 20.0) -> MotionResult:
        self.commands.append("move_base")
        self.base = goal
        self.t += 1.0
        return MotionResult(True, "reached", 0.0, 1.0)

    def move_arm(self, world_T_gripper: np.ndarray, timeout_s: float = 10.0) -> MotionResult:
        self.commands.append("move_arm")
        if self.arm_result.success or not self.arm_result.message.startswith("unreachable"):
            self.gripper = np.asarray(world_T_gripper, dtype=float)
        self.t += self.arm_result.duration_s
        return self.arm_result

    def stow_arm(self) -> MotionResult:
        self.commands.append("stow_arm")
        return MotionResult(True, "reached", 0.0, 1.0)

    def open_gripper(self) -> GraspResult:
        self.commands.append("open_gripper")
        return GraspResult(False, 0.15, "open")

    def close_gripper(self) -> GraspResult:
        self.commands.append("close_gripper")
        if self.holding:
            return GraspResult(True, 0.05, "holding")
        return GraspResult(False, 0.0, "closed on nothing")

    def sit(self) -> MotionResult:
        return MotionResult(True, "reached")

    def stand(self) -> MotionResult:
        return MotionResult(True, "reached")

    def gripper_pose(self) -> np.ndarray:
        return self.gripper


class ScriptedNavigator:
    """Moves a `ScriptedRobot` straight to the goal (world = odometry)."""

    def __init__(self, robot: Robot) -> None:
        self.robot = robot

    def go_to(
        self, goal: SE2Pose, *, ignore: tuple[NodeId, ...] = (), timeout_s: float = 60.0
    ) -> MotionResult:
        return self.robot.move_base(goal, timeout_s)


def scripted_context(graph: ObjectGraph, robot: ScriptedRobot) -> SkillContext:
    """A `SkillContext` over a scripted robot: looks are plain frames, no correction."""
    return SkillContext(
        robot=robot,
        graph=graph,
        look=robot.observe,
        world_T_odom=lambda: np.eye(4),
        navigator=ScriptedNavigator(robot),
    )
