"""What one run of `open` knows and does: the geometry it acts on, its state, and the
motions and clearance checks every phase (grasp, pull, release) shares.

Frames: the geometry is in the world (SLAM) frame, like the graph; the robot takes and
reports poses in its odometry frame, so every motion goes through `SkillContext.to_odom`
and every reading through `to_world` with the same correction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from numpy.typing import NDArray

from curiousbot.graph.node import NodeId
from curiousbot.robots.base import MotionResult, SE2Pose
from curiousbot.skills.approach_shape import footprint_of
from curiousbot.skills.base import SkillContext
from curiousbot.skills.handle_geometry import UP, FrontPlane, HandleEstimate, HingeEstimate
from curiousbot.skills.open_clearance import Box2, Segment2, path_clear, pose_clear
from curiousbot.skills.open_config import OpenConfig
from curiousbot.skills.open_target import OpenParts

Matrix = NDArray[np.float64]


class Articulation(StrEnum):
    """How the panel moves: about a vertical hinge or along a slide."""

    DOOR = "door"
    DRAWER = "drawer"


@dataclass(frozen=True)
class OpenGeometry:
    """Everything the motion needs, in the world frame."""

    parts: OpenParts
    plane: FrontPlane
    handle: HandleEstimate
    articulation: Articulation
    hinge: HingeEstimate | None
    door_width_m: float | None  # hinge to the free edge
    panel_center: NDArray[np.float64] | None
    votes: dict[str, float]


def pose_matrix(position: NDArray[np.float64], rotation: NDArray[np.float64]) -> Matrix:
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = position
    return out


def horizontal(vector: NDArray[np.float64]) -> NDArray[np.float64]:
    """The unit horizontal part of a 3-vector."""
    v = np.array([vector[0], vector[1], 0.0])
    return v / max(float(np.linalg.norm(v)), 1e-12)


# How near the body may stay to a box the drive starts beside (`drive_clear`): the
# nearest the start keeps to it, down to 0.2 m into its estimated bounds (the graph's box
# of a table grows past its top, the body's rectangle past its legs).
_KEEP_OFF_MARGINS_M = tuple(round(0.04 - 0.01 * k, 2) for k in range(25))


def _box_distance(pose: SE2Pose, box: Box2) -> float:
    """Distance from the base center to a floor box (0 inside)."""
    gap = np.maximum(0.0, np.maximum(box.low - [pose.x, pose.y], [pose.x, pose.y] - box.high))
    return float(np.linalg.norm(gap))


@dataclass
class OpenRun:
    """The state of one run and the motions it makes.

    `duration_s` is robot time: the protocol has no clock, so it adds the durations the
    motions report and a nominal time per gripper action.
    """

    context: SkillContext
    node_id: NodeId
    config: OpenConfig
    attempts: int = 0
    measures: dict[str, float] = field(default_factory=dict)
    holding: bool = False
    arm_used: bool = False  # the arm left its stow: release and stow at the end
    door_leaf: Segment2 | None = None  # the door as the pull left it (hinge to free edge)
    drawer_shift_m: float = 0.0  # how far the drawer came out
    motion_s: float = 0.0
    gripper_s: float = 0.0
    gripper_action_s: float = 0.8

    # -- time --------------------------------------------------------------------------
    def timed(self, result: MotionResult) -> MotionResult:
        self.motion_s += float(result.duration_s)
        return result

    @property
    def duration_s(self) -> float:
        return self.motion_s + self.gripper_s

    # -- motions (world frame in, odometry frame to the robot) ---------------------------
    def base(self) -> SE2Pose:
        return self.context.base_pose_world()

    def hand(self) -> Matrix:
        """world_T_gripper now."""
        return self.context.to_world(self.context.robot.gripper_pose())

    def move_arm(self, world_T_gripper: Matrix) -> MotionResult:
        self.arm_used = True
        return self.timed(self.context.robot.move_arm(self.context.to_odom(world_T_gripper)))

    def move_base(self, goal_world: SE2Pose, timeout_s: float | None = None) -> MotionResult:
        """Drive the base straight there (no path planning: short moves near furniture)."""
        goal = SE2Pose.from_matrix(self.context.to_odom(goal_world.matrix()))
        timeout = self.config.base_assist_timeout_s if timeout_s is None else timeout_s
        return self.timed(self.context.robot.move_base(goal, timeout))

    def go_to(self, goal_world: SE2Pose) -> MotionResult:
        """Walk there through the navigator (path planned round what the map knows)."""
        navigator = self.context.navigator
        return self.timed(navigator.go_to(goal_world, timeout_s=self.config.walk_timeout_s))

    def open_gripper(self) -> None:
        self.context.robot.open_gripper()
        self.gripper_s += self.gripper_action_s
        self.holding = False

    def close_gripper(self) -> tuple[bool, float]:
        closed = self.context.robot.close_gripper()
        self.gripper_s += self.gripper_action_s
        self.holding = bool(closed.holding)
        return self.holding, float(closed.width_m)

    def ready_pose(self, base: SE2Pose) -> Matrix:
        """world_T_gripper of the arm's ready pose at `base`: in front, pointing down."""
        cfg = self.config
        forward = np.array([math.cos(base.yaw), math.sin(base.yaw), 0.0])
        position = np.array([base.x, base.y, cfg.ready_height_m]) + cfg.ready_ahead_m * forward
        z = -UP
        x = -forward
        return pose_matrix(position, np.column_stack([x, np.cross(z, x), z]))

    # -- what is in the way --------------------------------------------------------------
    def boxes(self, geometry: OpenGeometry | None) -> list[tuple[NodeId, Box2]]:
        """Boxes of the graph's nodes but the handle and panel the skill moves and flat
        things (a blanket, a cloth: the legs step over them); each with the oriented
        rectangle of its points (`footprint_of`) for the body's checks."""
        moved = set(geometry.parts.ids) - {geometry.parts.unit} if geometry is not None else set()
        out: list[tuple[NodeId, Box2]] = []
        for node in self.context.graph.non_root_nodes():
            if node.id in moved or not node.has_bounds:
                continue
            assert node.bounds_min is not None and node.bounds_max is not None
            if float(node.bounds_max[2]) < self.config.floor_clear_m:
                continue
            low, high = node.bounds_min, node.bounds_max
            oriented = None
            shape = footprint_of(node.points) if len(node.points) >= 8 else None
            if shape is not None:
                oriented = (shape.center, np.asarray(shape.half_m, dtype=np.float64), shape.yaw)
            box = Box2(low[:2].copy(), high[:2].copy(), float(low[2]), float(high[2]), oriented)
            out.append((node.id, box))
        return out

    def obstacles(self, geometry: OpenGeometry | None) -> tuple[list[Box2], list[Segment2]]:
        """The graph's boxes, a pulled drawer as it stands out of its unit, and the door
        as the pull left it (a segment): the graph still has both where they were seen."""
        graph = self.context.graph
        boxes = [b for _, b in self.boxes(geometry)]
        panel_id = None if geometry is None else geometry.parts.panel
        if geometry is not None and panel_id is not None and self.drawer_shift_m:
            panel = graph.node(panel_id) if panel_id in graph else None
            if panel is not None and panel.has_bounds:
                assert panel.bounds_min is not None and panel.bounds_max is not None
                shift = self.drawer_shift_m * geometry.plane.normal[:2]
                low, high = panel.bounds_min[:2], panel.bounds_max[:2]
                heights = (float(panel.bounds_min[2]), float(panel.bounds_max[2]))
                boxes.append(
                    Box2(np.minimum(low, low + shift), np.maximum(high, high + shift), *heights)
                )
        segments = [self.door_leaf] if self.door_leaf is not None else []
        return boxes, segments

    def half_length_for(self, box: Box2) -> float:
        """Half the robot's length that meets `box`: the body's, or for a box the body
        passes over (a pulled-out low drawer, its handle) the legs' only."""
        cfg = self.config
        if box.z_high < cfg.body_bottom_m - cfg.clearance_margin_m:
            return min(cfg.leg_half_length_m, cfg.body_half_length_m)
        return cfg.body_half_length_m

    def body_clear(
        self,
        pose: SE2Pose,
        boxes: list[Box2],
        segments: list[Segment2],
        margin_m: float | None = None,
    ) -> bool:
        """Is the robot at `pose` clear of the boxes (low ones by its legs, `half_length_for`)
        and the segments (by its whole body)?"""
        cfg = self.config
        margin = cfg.clearance_margin_m if margin_m is None else margin_m
        width = cfg.body_half_width_m
        return all(
            pose_clear(pose, self.half_length_for(b), width, [b], (), margin) for b in boxes
        ) and pose_clear(pose, cfg.body_half_length_m, width, (), segments, margin)

    def drive_clear(
        self,
        start: SE2Pose,
        goal: SE2Pose,
        boxes: list[Box2],
        segments: list[Segment2],
        margin_m: float | None = None,
        *,
        keep_off_touched: bool = False,
    ) -> bool:
        """Is a straight drive from `start` to `goal` clear? The goal must be clear of
        everything, but what the start already touches (the robot stands right at the
        furniture it acts on) it may keep touching while moving away from it. Boxes the
        body passes over meet its legs only (`half_length_for`).

        With `keep_off_touched`, a box the start comes within the margin of (or a little
        into) must also stay at least as far from the body all the way as at the start:
        moving "away" by the center alone let a turn on the way swing the body's rear
        corner into the coffee table (household seed 1, after opening the cabinet)."""
        cfg = self.config
        margin = cfg.clearance_margin_m if margin_m is None else margin_m
        width = cfg.body_half_width_m
        boxes = [b for b in boxes if b.z_low < cfg.body_top_m]  # the body passes under
        free_box = [b for b in boxes if self.body_clear(start, [b], [], margin)]
        free_seg = [s for s in segments if self.body_clear(start, [], [s], margin)]
        for box in boxes:
            if box in free_box:
                continue
            if _box_distance(goal, box) < _box_distance(start, box):
                return False
            if keep_off_touched:
                kept = next(
                    (
                        m
                        for m in _KEEP_OFF_MARGINS_M
                        if m < margin and self.body_clear(start, [box], [], m)
                    ),
                    None,
                )
                length = self.half_length_for(box)
                if kept is not None and not path_clear(start, goal, length, width, [box], (), kept):
                    return False
        if not self.body_clear(goal, free_box, free_seg, margin):
            return False
        return all(
            path_clear(start, goal, self.half_length_for(b), width, [b], (), margin)
            for b in free_box
        ) and path_clear(start, goal, cfg.body_half_length_m, width, (), free_seg, margin)
