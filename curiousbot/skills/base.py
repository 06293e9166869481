"""The skill contract: a `SkillProgram` carries out one `Skill` on one graph node.

A program is grounded on the target node's geometry in the graph (points, bounds, parts)
and on frames it takes through `SkillContext.look`, never on simulator state; it drives
the robot through the `Robot` protocol only, so the same program runs in the simulator and
on Spot. It never raises for an ordinary failure (no grasp, blocked, unreachable, ...):
it returns a `SkillResult` with a `FailureReason`, the loop records it and the planner sees
it in the history. `RobotError` still propagates when the robot cannot go on at all.

Frames: the graph lives in the SLAM world frame; the robot takes commands in its odometry
frame. `SkillContext.to_odom` maps a world pose to the odometry frame with the latest
correction the pose estimator gave.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.skill import Skill
from curiousbot.robots.base import Frame, Matrix4, MotionResult, Robot, SE2Pose


class FailureReason(StrEnum):
    """Why a skill failed: a fixed set, so reports and the failure breakdown can count."""

    NO_GRASP = "no_grasp"  # the gripper closed on nothing, after every retry
    SLIPPED = "slipped"  # the grasp was lost during the motion
    TARGET_LOST = "target_lost"  # the node, its part or its geometry is missing or unusable
    BLOCKED = "blocked"  # a motion stopped short (contact, joint limit)
    UNREACHABLE = "unreachable"  # no base pose or arm solution reaches the target
    COLLISION = "collision"  # the robot touched what it must not
    TIMEOUT = "timeout"  # a motion or the skill ran out of time


@dataclass(frozen=True)
class SkillResult:
    """The outcome of one skill run.

    `moved` lists the nodes the skill moved on purpose (a door, a drawer, a box, a cloth,
    a chair, the collected object): the graph constructor updates them in place.
    `measures` holds what the skill measured of its own effect (for example
    `{"opened_rad": 0.9}`, `{"pulled_m": 0.3}`): the skill's view, never ground truth.
    `duration_s` is robot time (the simulator's clock in sim). `blocked_by` names nodes
    that stood where the robot had to be (a chair pushed into the place to stand at a
    cabinet): a planner may move them and try again.
    """

    skill: Skill
    node_id: NodeId
    success: bool
    reason: FailureReason | None = None
    message: str = ""
    moved: tuple[NodeId, ...] = ()
    duration_s: float = 0.0
    attempts: int = 1
    measures: Mapping[str, float] = field(default_factory=dict)
    blocked_by: tuple[NodeId, ...] = ()

    def __post_init__(self) -> None:
        if self.success and self.reason is not None:
            raise ValueError(f"a successful {self.skill} cannot carry a failure reason")
        if not self.success and self.reason is None:
            raise ValueError(f"a failed {self.skill} needs a failure reason")

    @classmethod
    def failed(
        cls,
        skill: Skill,
        node_id: NodeId,
        reason: FailureReason,
        message: str,
        **extra: Any,
    ) -> SkillResult:
        return cls(skill, node_id, False, reason, message, **extra)

    def to_dict(self) -> dict[str, Any]:
        return {
            "skill": self.skill.value,
            "node_id": self.node_id,
            "success": self.success,
            "reason": None if self.reason is None else self.reason.value,
            "message": self.message,
            "moved": list(self.moved),
            "duration_s": self.duration_s,
            "attempts": self.attempts,
            "measures": dict(self.measures),
            "blocked_by": list(self.blocked_by),
        }


@runtime_checkable
class Navigator(Protocol):
    """Moves the base to a goal in the world frame along a collision-free path.

    Implementations plan on the 2D free-space map (voxel map and node boxes, robot
    footprint); `ignore` names nodes the path may touch (the object a push acts on).
    """

    def go_to(
        self, goal: SE2Pose, *, ignore: tuple[NodeId, ...] = (), timeout_s: float = 60.0
    ) -> MotionResult: ...


@runtime_checkable
class RouteQuery(Protocol):
    """A navigator that can also say, without moving, how far the way to each goal is
    (None: it could not plan one). `curiousbot.skills.navigation.PathNavigator`
    implements it; a skill ranks places to stand by it where the navigator offers it."""

    def path_lengths_m(
        self, goals: Sequence[SE2Pose], *, ignore: Sequence[NodeId] = ()
    ) -> list[float | None]: ...


@runtime_checkable
class SpaceQuery(Protocol):
    """What a skill may ask of the voxel map: the label of the voxel at each world point
    (`curiousbot.mapping.VoxelLabel` values; points off the map read `OUTSIDE`).
    `curiousbot.mapping.VoxelMap` implements it."""

    def labels_at(self, points_world: ArrayLike) -> NDArray[np.uint8]: ...


@dataclass
class SkillContext:
    """What a skill program may use: the robot, the graph, perception, navigation.

    `look` perceives once (observe, localise, detect, fuse into `graph`) and returns the
    frame; `world_T_odom` returns the latest SLAM correction (4x4, world <- odometry).

    Optional, None where the loop does not provide them: `space_map`, the voxel map the
    graph constructor keeps (free, unknown, outside space: where a pushed chair can go);
    `notify_action`, which tells perception a skill acted on a node
    (`GraphConstructor.notify_action`) so that the frames that follow give revealed
    objects the skill's relation and update a moved node in place. A skill that must look
    *during* its action (`sit` looks while sitting) or that checks its effect with a look
    (`push`) calls it first; the loop calling it again after the skill does no harm.
    """

    robot: Robot
    graph: ObjectGraph
    look: Callable[[], Frame]
    world_T_odom: Callable[[], Matrix4]
    navigator: Navigator
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    space_map: SpaceQuery | None = None
    notify_action: Callable[[Skill, NodeId], None] | None = None

    def to_odom(self, world_T_x: NDArray[np.float64]) -> Matrix4:
        """A world-frame pose (4x4) in the robot's odometry frame."""
        odom_T_world = np.linalg.inv(self.world_T_odom()).astype(np.float64)
        return odom_T_world @ np.asarray(world_T_x, dtype=np.float64)

    def to_world(self, odom_T_x: NDArray[np.float64]) -> Matrix4:
        """An odometry-frame pose (4x4) in the world frame."""
        return self.world_T_odom() @ np.asarray(odom_T_x, dtype=np.float64)

    def base_pose_world(self) -> SE2Pose:
        """The base pose in the world frame (odometry corrected by SLAM)."""
        return SE2Pose.from_matrix(self.to_world(self.robot.odometry().matrix()))


@runtime_checkable
class SkillProgram(Protocol):
    """Carries out `skill` on a node; returns the outcome, never raises for a failure."""

    skill: Skill

    def run(self, context: SkillContext, node_id: NodeId) -> SkillResult: ...
