"""A scripted robot and navigator for unit tests of skill programs (no simulator).

`FakeRobot` implements the `Robot` protocol: the base teleports to its goals (odometry =
world), the arm "reaches" unless told otherwise, every call is recorded. Frames are
blank. Enough to drive a program through its branches and check what it commanded.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.robots.base import (
    CameraIntrinsics,
    Frame,
    GraspResult,
    Matrix4,
    MotionResult,
    SE2Pose,
)
from curiousbot.skills.base import SkillContext


@dataclass
class FakeRobot:
    pose: SE2Pose = field(default_factory=lambda: SE2Pose(0.0, 0.0, 0.0))
    arm_message: str = "reached"  # "unreachable: ..." makes every arm motion fail
    sit_ok: bool = True
    calls: list[str] = field(default_factory=list)
    sitting: bool = False

    def cameras(self) -> list[str]:
        return ["front"]

    def observe(self, camera: str = "front") -> Frame:
        self.calls.append("observe")
        k = CameraIntrinsics.from_fov(32, 24, 1.5)
        camera_pose = self.pose.matrix(z=0.25 if self.sitting else 0.55)
        camera_pose[:3, 3] += 0.57 * camera_pose[:3, 0]
        # OpenCV camera axes: z forward (the base's x), x right, y down.
        camera_pose[:3, :3] = camera_pose[:3, :3] @ np.array(
            [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]
        )
        return Frame(
            rgb=np.zeros((24, 32, 3), dtype=np.uint8),
            depth_m=np.zeros((24, 32), dtype=np.float32),
            intrinsics=k,
            t=0.0,
            world_T_camera_odom=camera_pose,
        )

    def odometry(self) -> SE2Pose:
        return self.pose

    def move_base(self, goal: SE2Pose, timeout_s: float = 20.0) -> MotionResult:
        self.calls.append("move_base")
        self.pose = goal
        return MotionResult(True, "reached", 0.0, 1.0)

    def move_arm(self, world_T_gripper: Matrix4, timeout_s: float = 10.0) -> MotionResult:
        self.calls.append("move_arm")
        ok = self.arm_message == "reached"
        return MotionResult(ok, self.arm_message, 0.0 if ok else 0.2, 1.0 if ok else 0.0)

    def stow_arm(self) -> MotionResult:
        self.calls.append("stow_arm")
        return MotionResult(True, "reached", 0.0, 1.0)

    def open_gripper(self) -> GraspResult:
        self.calls.append("open_gripper")
        return GraspResult(False, 0.15, "open")

    def close_gripper(self) -> GraspResult:
        self.calls.append("close_gripper")
        return GraspResult(False, 0.0, "closed on nothing")

    def sit(self) -> MotionResult:
        self.calls.append("sit")
        self.sitting = self.sit_ok
        return MotionResult(self.sit_ok, "reached" if self.sit_ok else "blocked", 0.0, 1.2)

    def stand(self) -> MotionResult:
        self.calls.append("stand")
        self.sitting = False
        return MotionResult(True, "reached", 0.0, 1.2)

    def gripper_pose(self) -> Matrix4:
        return np.eye(4)


class TeleportNavigator:
    def __init__(self, robot: FakeRobot) -> None:
        self.robot = robot
        self.goals: list[SE2Pose] = []

    def go_to(
        self, goal: SE2Pose, *, ignore: tuple[NodeId, ...] = (), timeout_s: float = 60.0
    ) -> MotionResult:
        self.goals.append(goal)
        self.robot.pose = goal
        return MotionResult(True, "reached", 0.0, 2.0)


def fake_context(graph: ObjectGraph, robot: FakeRobot) -> SkillContext:
    """A context over `graph` whose looks return blank frames and change nothing."""
    navigator = TeleportNavigator(robot)
    return SkillContext(
        robot=robot,
        graph=graph,
        look=robot.observe,
        world_T_odom=lambda: np.eye(4),
        navigator=navigator,
    )


def box_points(
    center: tuple[float, float],
    yaw: float,
    size: tuple[float, float, float],
    *,
    faces: tuple[str, ...] = ("-x", "-y", "top"),
    spacing: float = 0.02,
) -> np.ndarray:
    """Points on some faces of a box on the floor (size: along local x, local y, height)."""
    sx, sy, sz = size
    out = []
    u = np.arange(-sx / 2, sx / 2 + 1e-9, spacing)
    v = np.arange(-sy / 2, sy / 2 + 1e-9, spacing)
    w = np.arange(0.0, sz + 1e-9, spacing)
    for face in faces:
        if face in ("-x", "+x"):
            yy, zz = np.meshgrid(v, w)
            xx = np.full_like(yy, -sx / 2 if face == "-x" else sx / 2)
        elif face in ("-y", "+y"):
            xx, zz = np.meshgrid(u, w)
            yy = np.full_like(xx, -sy / 2 if face == "-y" else sy / 2)
        else:
            xx, yy = np.meshgrid(u, v)
            zz = np.full_like(xx, sz)
        out.append(np.column_stack([xx.ravel(), yy.ravel(), zz.ravel()]))
    local = np.concatenate(out)
    c, s = np.cos(yaw), np.sin(yaw)
    world = local.copy()
    world[:, 0] = center[0] + c * local[:, 0] - s * local[:, 1]
    world[:, 1] = center[1] + s * local[:, 0] + c * local[:, 1]
    return world.astype(np.float32)


def graph_with(*nodes: tuple[NodeId, str, np.ndarray]) -> ObjectGraph:
    graph = ObjectGraph()
    for node_id, label, points in nodes:
        graph.add_node(ObjectNode(id=node_id, label=label, points=points))
    return graph
