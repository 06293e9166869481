"""Is a patch of floor free? Asked of the graph's objects and of the voxel map.

A skill that parks the robot beside furniture, or pushes a chair somewhere, must know that
the place is free: not another object (the graph's nodes, as oriented footprints), not a
wall or beyond the room (the voxel map's `OUTSIDE`), not a surface the camera measured
(`UNKNOWN`: occupied, or hidden behind something). `Space.check` samples a region on a
5 cm grid at a few heights and reports the share of samples in each class; `RobotBody`
says how much floor the robot takes at a pose.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

from curiousbot import categories as cat
from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.relation import Relation
from curiousbot.mapping.labels import VoxelLabel
from curiousbot.robots.base import Frame, SE2Pose
from curiousbot.skills.approach_shape import Footprint, footprint_of
from curiousbot.skills.base import SpaceQuery


class RobotBody(BaseModel):
    """The robot's size as the skills plan with it, in the base frame (Spot-like defaults:
    a 1.1 x 0.5 m body whose underside stands 0.425 m high, legs 0.33 m out to the side)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    front_m: float = Field(0.55, gt=0.0)  # body front ahead of the base center
    leg_front_m: float = Field(0.47, gt=0.0)  # front legs: what meets a low object first
    body_bottom_m: float = Field(0.425, gt=0.0)  # underside of the standing body
    rear_m: float = Field(0.55, gt=0.0)
    half_width_m: float = Field(0.33, gt=0.0)
    height_m: float = Field(0.65, gt=0.0)  # top of the standing body (and stowed arm)
    camera_ahead_m: float = Field(0.57, gt=0.0)  # front camera ahead of the base center
    camera_height_m: float = Field(0.55, gt=0.0)  # front camera above the floor, standing
    sit_drop_m: float = Field(0.30, ge=0.0)  # how far sitting lowers the body and camera

    def front_against(self, top_m: float) -> float:
        """How far ahead of the base center the robot first touches an object `top_m` tall."""
        return self.front_m if top_m > self.body_bottom_m + 0.01 else self.leg_front_m

    def footprint(self, pose: SE2Pose, margin_m: float = 0.0) -> Footprint:
        """The floor the robot covers at `pose` (world frame), grown by `margin_m`."""
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        shift = (self.front_m - self.rear_m) / 2.0
        half = ((self.front_m + self.rear_m) / 2.0 + margin_m, self.half_width_m + margin_m)
        center = (pose.x + c * shift, pose.y + s * shift)
        return Footprint(center, pose.yaw, half, 0.0, self.height_m)

    def with_camera_from(self, frame: Frame, odom_T_base: SE2Pose) -> RobotBody:
        """The same body with the camera's offset measured from a frame taken at
        `odom_T_base` (both in the odometry frame)."""
        base_T_camera = np.linalg.inv(odom_T_base.matrix()) @ frame.world_T_camera_odom
        ahead, height = float(base_T_camera[0, 3]), float(base_T_camera[2, 3])
        if not (0.0 < ahead < 2.0 and 0.0 < height < 3.0):
            return self  # not a front camera on a standing robot: keep the configured one
        return self.model_copy(update={"camera_ahead_m": ahead, "camera_height_m": height})


MOVABLE_LABELS: frozenset[str] = frozenset({cat.CHAIR, cat.LARGE_BOX, cat.BOX, *cat.SMALL_OBJECTS})
"""Labels of things a push may shove aside (the rest, and walls, stop it)."""


@dataclass(frozen=True)
class Obstacle:
    """A node as a footprint; `pending`: an obstruction no skill has explored yet (what
    it hides is still to be revealed, so a push should not shove it about)."""

    node_id: NodeId
    label: str
    footprint: Footprint
    pending: bool = False

    @property
    def movable(self) -> bool:
        return self.label in MOVABLE_LABELS


@dataclass(frozen=True)
class SpaceReport:
    """Shares of a region's samples: in an object or beyond the room (`blocked`; of them
    `fixed`: walls, space beyond the room, furniture that does not move), on or behind a
    measured surface (`unknown`), never seen (`unexplored`); the rest is free."""

    blocked: float
    unknown: float
    unexplored: float
    samples: int
    fixed: float = 0.0

    @property
    def cost(self) -> float:
        """One number to compare regions by: objects and walls weigh most."""
        return 3.0 * self.blocked + 1.0 * self.unknown + 0.3 * self.unexplored

    @property
    def free(self) -> float:
        return max(0.0, 1.0 - self.blocked - self.unknown - self.unexplored)


def obstacles_of(
    graph: ObjectGraph,
    ignore: Iterable[NodeId] = (),
    viewer_xy: NDArray[np.float64] | None = None,
) -> list[Obstacle]:
    """Every node with points, as a footprint, except `ignore`, their parts and what
    stands on them (a cup on a carton moves with it). With `viewer_xy`, footprints seen
    only from the front get their unseen depth (`Footprint.completed`)."""
    skip = set(ignore)
    stack = list(skip)
    while stack:
        for child, relation in graph.children(stack.pop()):
            if relation in (Relation.OF, Relation.ON) and child not in skip:
                skip.add(child)
                stack.append(child)
    out = []
    for node in graph.non_root_nodes():
        if node.id in skip or len(node.points) < 3:
            continue
        footprint = footprint_of(node.points)
        if footprint is not None and viewer_xy is not None:
            footprint = footprint.completed(viewer_xy)
        if footprint is not None:
            pending = bool(node.obstruction) and not node.explored
            out.append(Obstacle(node.id, node.label, footprint, pending))
    return out


@dataclass(frozen=True)
class FreeRun:
    """How far a footprint can slide: into free floor only (`clear_m`), and until
    something that does not move stops it (`to_fixed_m`, past movable objects)."""

    clear_m: float
    to_fixed_m: float


class Space:
    """Free-space queries over the graph's obstacles and, when given, the voxel map."""

    def __init__(
        self,
        obstacles: list[Obstacle],
        space_map: SpaceQuery | None = None,
        *,
        spacing_m: float = 0.05,
    ) -> None:
        self.obstacles = obstacles
        self.space_map = space_map
        self.spacing_m = spacing_m

    def samples(self, region: Footprint) -> NDArray[np.float64]:
        """Floor points on a grid covering `region` (N x 2)."""
        counts = [max(2, math.ceil(2.0 * h / self.spacing_m) + 1) for h in region.half_m]
        u = np.linspace(-region.half_m[0], region.half_m[0], counts[0])
        v = np.linspace(-region.half_m[1], region.half_m[1], counts[1])
        local = np.stack(np.meshgrid(u, v, indexing="ij"), axis=-1).reshape(-1, 2)
        return np.asarray(region.center + local @ region.axes, dtype=np.float64)

    def check(
        self,
        region: Footprint,
        *,
        z_range_m: tuple[float, float] = (0.1, 0.6),
        levels: int = 3,
    ) -> SpaceReport:
        """Sample `region` at `levels` heights in `z_range_m` and classify each sample."""
        xy = self.samples(region)
        z_lo, z_hi = z_range_m
        in_any = np.zeros(len(xy), dtype=bool)
        in_fixed = np.zeros(len(xy), dtype=bool)
        reach = float(np.hypot(*region.half_m))
        for obstacle in self.obstacles:
            fp = obstacle.footprint
            if fp.z_max_m < z_lo or fp.z_min_m > z_hi:
                continue
            if float(np.linalg.norm(fp.center - region.center)) > reach + float(
                np.hypot(*fp.half_m)
            ):
                continue
            inside = fp.distance_to(xy) <= 0.0
            in_any |= inside
            if not obstacle.movable:
                in_fixed |= inside
        heights = np.linspace(z_lo, z_hi, max(1, levels))
        total = len(xy) * len(heights)
        if self.space_map is None:
            return SpaceReport(
                float(np.count_nonzero(in_any)) / len(xy),
                0.0,
                0.0,
                total,
                float(np.count_nonzero(in_fixed)) / len(xy),
            )
        points = np.concatenate(
            [np.column_stack([xy, np.full(len(xy), z)]) for z in heights], axis=0
        )
        labels = np.asarray(self.space_map.labels_at(points)).reshape(len(heights), -1)
        outside = labels == VoxelLabel.OUTSIDE
        blocked = np.broadcast_to(in_any, labels.shape) | outside
        fixed = np.broadcast_to(in_fixed, labels.shape) | outside
        rest = ~blocked
        return SpaceReport(
            float(np.count_nonzero(blocked)) / total,
            float(np.count_nonzero(rest & (labels == VoxelLabel.UNKNOWN))) / total,
            float(np.count_nonzero(rest & (labels == VoxelLabel.UNEXPLORED))) / total,
            total,
            float(np.count_nonzero(fixed)) / total,
        )

    def free_run(
        self,
        start: Footprint,
        direction: NDArray[np.float64],
        max_m: float,
        *,
        step_m: float = 0.05,
        z_range_m: tuple[float, float] = (0.1, 0.6),
        tolerance: float = 0.25,
    ) -> FreeRun:
        """How far the rectangle `start` can slide along `direction`: slice by slice of
        the floor it would sweep, until a slice is more than `tolerance` blocked or
        unknown (`clear_m`), and until one is that much walls, space beyond the room,
        fixed furniture or unknown (`to_fixed_m`)."""
        unit = np.asarray(direction, dtype=np.float64) / float(np.linalg.norm(direction))
        half_along = start.half_along(unit)
        across = np.array([-unit[1], unit[0]])
        half_across = start.half_along(across)
        yaw = math.atan2(unit[1], unit[0])
        clear: float | None = None
        traveled = 0.0
        while traveled + step_m <= max_m + 1e-9:
            center = start.center + unit * (half_along + traveled + step_m / 2.0)
            cx, cy = float(center[0]), float(center[1])
            piece = Footprint((cx, cy), yaw, (step_m / 2.0, half_across), 0.0, 0.0)
            report = self.check(piece, z_range_m=z_range_m)
            if clear is None and report.blocked + 0.7 * report.unknown > tolerance:
                clear = traveled
            if report.fixed + 0.7 * report.unknown > tolerance:
                break
            traveled += step_m
        return FreeRun(traveled if clear is None else clear, traveled)
