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
from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.mapping import VoxelMap, VoxelMapConfig
from curiousbot.perception import GraphConstructor, SimDetector, SimDetectorConfig
from curiousbot.planning import make_planner
from curiousbot.robots.base import Frame, GraspResult, MotionResult, Robot, SE2Pose
from curiousbot.skills.base import SkillContext
from curiousbot.slam import make_pose_estimator


class _Tracking:
    """Wraps a pose estimator and keeps the latest world <- odometry correction."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner
        self.name = inner.name
        self.world_T_odom = np.eye(4)

    def estimate(self, frame: Frame) -> np.ndarray:
        world_T_camera = self.inner.estimate(frame)
        self.world_T_odom = world_T_camera @ np.linalg.inv(frame.world_T_camera_odom)
        return world_T_camera

    def reset(self) -> None:
        self.inner.reset()


class DirectNavigator:
    """Drives straight to a world-frame goal (no path planning): a stand-in for tests."""

    def __init__(self, robot: Robot, tracking: _Tracking) -> None:
        self.robot, self.tracking = robot, tracking

    def go_to(
        self, goal: SE2Pose, *, ignore: tuple[NodeId, ...] = (), timeout_s: float = 60.0
    ) -> MotionResult:
        odom_T_goal = np.linalg.inv(self.tracking.world_T_odom) @ goal.matrix()
        return self.robot.move_base(SE2Pose.from_matrix(odom_T_goal), timeout_s)


@dataclass
class SkillBench:
    world: Any  # SimWorld: for the test's final check only
    robot: Any  # SimRobot
    explorer: Explorer
    context: SkillContext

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
) -> Iterator[SkillBench]:
    """Build the scene, let the robot look around, and yield a bench with a context."""
    from curiousbot.robots.sim.robot import SimRobot, SimRobotConfig
    from curiousbot.sim.scene import load_scene
    from curiousbot.sim.world import SimWorld

    loaded = load_scene(scene, seed=seed)
    room = loaded.room
    rng = np.random.default_rng(seed)
    config = (
        SimRobotConfig(width=width, height=height, hand_camera=False)
        if noise
        else SimRobotConfig.noiseless(width=width, height=height, hand_camera=False)
    )
    tracking = _Tracking(make_pose_estimator(estimator))
    with SimWorld.from_scene(loaded) as world:
        robot = SimRobot(world, config, rng)
        voxel_map = VoxelMap(VoxelMapConfig(workspace_max_m=(*room.size_m, room.wall_height_m)))
        explorer = Explorer(
            robot=robot,
            detector=SimDetector(SimDetectorConfig(noise=noise), rng),
            pose_estimator=tracking,
            constructor=GraphConstructor(space_map=voxel_map),
            planner=make_planner("rule"),
        )
        explorer.survey(survey)
        context = SkillContext(
            robot=robot,
            graph=explorer.graph,
            look=lambda: explorer.perceive().frame,
            world_T_odom=lambda: tracking.world_T_odom,
            navigator=DirectNavigator(robot, tracking),
            rng=np.random.default_rng(seed),
        )
        yield SkillBench(world, robot, explorer, context)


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
