"""What stands around a target on the floor: obstacle points from the graph and the depth.

Before a grasp skill sets something down (a box turned onto its side, a cloth moved aside,
an object on the blanket) or parks the base next to its target, it checks that the place
is free. Two sources know what is around: the graph (every node's points, remembered from
every view) and the frames the skill took itself (walls and anything the detector has no
label for show only in the depth). `Obstacles` holds both as floor points above a small
height, leaves out the target's own points, and answers "how many obstacle points lie in
this rectangle" and "how far is the nearest one".
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import BaseModel, ConfigDict, Field
from scipy.spatial import cKDTree

from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.robots.base import Frame, SE2Pose
from curiousbot.skills.grasp_depth import depth_points_world
from curiousbot.skills.grasp_geometry import Rectangle

if TYPE_CHECKING:
    from curiousbot.skills.base import SkillContext


class ObstacleConfig(BaseModel):
    """Which points count as obstacles."""

    model_config = ConfigDict(extra="forbid")

    min_height_m: float = Field(0.04, ge=0.0)  # lower points are floor (depth noise, a mat)
    max_height_m: float = Field(1.6, gt=0.0)  # higher ones do not block the floor
    max_range_m: float = Field(3.5, gt=0.0)  # depth farther than this is too noisy to trust
    pixel_stride: int = Field(4, ge=1)  # depth is read on a coarse grid
    voxel_m: float = Field(0.03, gt=0.0)  # floor points are kept one per cell


class Obstacles:
    """Floor-projected obstacle points (world x, y) around a target."""

    def __init__(self, xy: ArrayLike) -> None:
        self.xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        self._tree = cKDTree(self.xy) if len(self.xy) else None

    @classmethod
    def gather(
        cls,
        graph: ObjectGraph,
        views: Iterable[tuple[Frame, ArrayLike]] = (),
        *,
        exclude_nodes: Sequence[NodeId] = (),
        exclude_regions: Sequence[Rectangle] = (),
        config: ObstacleConfig | None = None,
    ) -> Obstacles:
        """Obstacle points from every graph node but `exclude_nodes` and from depth views
        (frame, world_T_camera), minus the points inside `exclude_regions` (the target)."""
        config = config or ObstacleConfig()
        chunks: list[NDArray[np.float64]] = []
        skip = set(exclude_nodes)
        for node in graph.non_root_nodes():
            if node.id not in skip and len(node.points):
                chunks.append(np.asarray(node.points, dtype=np.float64))
        for frame, world_T_camera in views:
            chunks.append(
                depth_points_world(frame, world_T_camera, config.pixel_stride, config.max_range_m)
            )
        if not chunks:
            return cls(np.zeros((0, 2)))
        points = np.concatenate(chunks, axis=0)
        height = points[:, 2]
        points = points[(height >= config.min_height_m) & (height <= config.max_height_m)]
        xy = points[:, :2]
        for region in exclude_regions:
            xy = xy[~region.contains(xy)]
        if len(xy):
            cells = np.unique(np.floor(xy / config.voxel_m).astype(np.int64), axis=0)
            xy = ((cells + 0.5) * config.voxel_m).astype(np.float64)
        return cls(xy)

    def __len__(self) -> int:
        return len(self.xy)

    def count_in(self, region: Rectangle) -> int:
        """How many obstacle points lie inside `region`."""
        if self._tree is None:
            return 0
        candidates = self._tree.query_ball_point(region.center_xy, region.radius_m + 1e-6)
        if not candidates:
            return 0
        return int(np.count_nonzero(region.contains(self.xy[candidates])))

    def clearance_m(self, region: Rectangle, limit_m: float = 1.0) -> float:
        """Distance from `region` to the nearest obstacle point (0 if one lies inside),
        at most `limit_m`."""
        if self._tree is None:
            return limit_m
        candidates = self._tree.query_ball_point(region.center_xy, region.radius_m + limit_m)
        if not candidates:
            return limit_m
        distance = float(np.min(region.distance_to(self.xy[candidates])))
        return min(distance, limit_m)

    def segment_blocked(
        self, start_xy: ArrayLike, end_xy: ArrayLike, half_width_m: float, *, min_points: int = 2
    ) -> bool:
        """Whether a straight corridor of `half_width_m` from start to end holds obstacles."""
        start = np.asarray(start_xy, dtype=np.float64).reshape(2)
        end = np.asarray(end_xy, dtype=np.float64).reshape(2)
        delta = end - start
        length = float(np.linalg.norm(delta))
        if length < 1e-6:
            return False
        corridor = Rectangle.along((start + end) / 2.0, delta, length / 2.0, half_width_m)
        return self.count_in(corridor) >= min_points


def body_rectangle(
    pose: SE2Pose,
    front_m: float = 0.55,
    rear_m: float = 0.55,
    half_width_m: float = 0.25,
    margin_m: float = 0.05,
) -> Rectangle:
    """The floor the robot's body covers at a base pose (world frame), with a margin."""
    heading = np.array([math.cos(pose.yaw), math.sin(pose.yaw)])
    half_length = (front_m + rear_m) / 2.0
    return Rectangle.along(
        np.array([pose.x, pose.y]) + (front_m - half_length) * heading,
        heading,
        half_length + margin_m,
        half_width_m + margin_m,
    )


class BodyExtent(Protocol):
    """The body's reach from the base center (the flip and lift configs carry these)."""

    @property
    def body_front_m(self) -> float: ...
    @property
    def body_rear_m(self) -> float: ...
    @property
    def body_half_width_m(self) -> float: ...
    @property
    def body_margin_m(self) -> float: ...


def turn_clear(context: SkillContext, start: SE2Pose, goal: SE2Pose, body: BodyExtent) -> bool:
    """Does the body, driven straight from `start` to `goal` and turning on the way (a side
    look turns in place), keep off the walls and measured surfaces of the voxel map
    (`space_clear`)? Beside a doorway the rear corner swung into the partition (two_rooms
    seed 1, 642 N). True without a map."""
    from curiousbot.skills.open_approach import space_clear  # open's module imports skills'

    if context.space_map is None:
        return True
    half_length = max(body.body_front_m, body.body_rear_m)
    return space_clear(
        context.space_map, start, goal, half_length, body.body_half_width_m, body.body_margin_m
    )
