"""A simulated bench for skill programs: a scene, the sim robot, perception, a context.

The robot looks around with the real perception stack (rendered pixels, the noisy sim
detector, SLAM, the graph constructor with its voxel map), so a skill is grounded on a
graph built from pixels. Only the bench itself and the test's final check read
simulator state; the skill program gets a `SkillContext` and nothing else: the robot, the
graph, `look`, the SLAM correction, a navigator (`RoutedNavigator` round what the graph
and the voxel map know, by default; `DirectNavigator` drives straight), the voxel map as
`space_map` and the constructor's `notify_action`.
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
from curiousbot.robots.base import Frame, MotionResult, Robot, SE2Pose
from curiousbot.skills.approach_pose import plan_route, travel_time_s
from curiousbot.skills.approach_space import RobotBody, obstacles_of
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


class RoutedNavigator:
    """Drives round what the graph and the voxel map know: a stand-in for the path-planning
    navigator, from the robot's own perception (never the simulator's). It plans with
    `curiousbot.skills.approach_pose.plan_route` round the nodes' footprints (except
    `ignore`) and the map's walls and unseen space, then turns in place towards each leg,
    drives it and turns to the goal heading at the end. Without a clear way it fails, as
    a path planner does, and the robot stays put."""

    def __init__(
        self, robot: Robot, tracking: _Tracking, graph: ObjectGraph, space_map: VoxelMap
    ) -> None:
        self.robot, self.tracking, self.graph, self.space_map = robot, tracking, graph, space_map
        self.body = RobotBody()
        self.last_route: list[SE2Pose] | None = None

    def _world_pose(self) -> SE2Pose:
        return SE2Pose.from_matrix(self.tracking.world_T_odom @ self.robot.odometry().matrix())

    def _move(self, goal_world: SE2Pose, timeout_s: float) -> MotionResult:
        odom_T_goal = np.linalg.inv(self.tracking.world_T_odom) @ goal_world.matrix()
        return self.robot.move_base(SE2Pose.from_matrix(odom_T_goal), timeout_s)

    def go_to(
        self, goal: SE2Pose, *, ignore: tuple[NodeId, ...] = (), timeout_s: float = 60.0
    ) -> MotionResult:
        here = self._world_pose()
        viewer = (here.x, here.y)
        avoid = [o.footprint for o in obstacles_of(self.graph, ignore, np.array(viewer))]
        route = plan_route(here, goal, avoid, self.body, self.space_map)
        self.last_route = route
        if route is None:  # as a path planner would: no way through what it knows
            distance = math.hypot(goal.x - here.x, goal.y - here.y)
            return MotionResult(False, "unreachable: no free way there", distance, 0.0)
        total = 0.0
        for leg in route:  # turn towards the leg, drive it heading along it
            here = self._world_pose()
            length = math.hypot(leg.x - here.x, leg.y - here.y)
            along = math.atan2(leg.y - here.y, leg.x - here.x) if length > 0.05 else here.yaw
            for target in (SE2Pose(here.x, here.y, along), SE2Pose(leg.x, leg.y, along)):
                motion = self._move(target, 2.0 * travel_time_s(here, [target]) + 3.0)
                total += motion.duration_s
                if not motion.success:
                    return MotionResult(False, motion.message, motion.position_error_m, total)
                here = target
        motion = self._move(goal, 2.0 * travel_time_s(here, [goal]) + 3.0)  # goal heading
        total += motion.duration_s
        if not motion.success:
            return MotionResult(False, motion.message, motion.position_error_m, total)
        return MotionResult(True, "reached", 0.0, total)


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
    routed: bool = True,
) -> Iterator[SkillBench]:
    """Build the scene, let the robot look around, and yield a bench with a context.

    `routed` gives the context a `RoutedNavigator` (round known objects and walls);
    False gives the straight-driving `DirectNavigator`."""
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
            navigator=(
                RoutedNavigator(robot, tracking, explorer.graph, voxel_map)
                if routed
                else DirectNavigator(robot, tracking)
            ),
            rng=np.random.default_rng(seed),
            space_map=voxel_map,
            notify_action=lambda skill, node_id: explorer.constructor.notify_action(
                skill.value, node_id
            ),
        )
        yield SkillBench(world, robot, explorer, context)
