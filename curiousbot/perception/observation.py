"""This frame's 3-D observations: each confident detection with its world points.

The first stage of the graph update, and public on its own: a planner without graph memory
(the memoryless baseline) needs the detections of the current frame in 3-D and nothing
else. `observe` validates its input at this boundary, so later stages can trust it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from curiousbot.geometry import finite_pose
from curiousbot.perception.backproject import backproject
from curiousbot.perception.config import GraphConstructorConfig
from curiousbot.perception.detection import Detection, check_masks, keep_confident
from curiousbot.perception.errors import PerceptionError
from curiousbot.robots.base import Frame


@dataclass(frozen=True, eq=False)
class Observation:
    """A detection and its world points (float32 N x 3, one per back-projection voxel)."""

    detection: Detection
    points_m: NDArray[np.float32]

    @property
    def label(self) -> str:
        return self.detection.label

    @cached_property
    def center_m(self) -> NDArray[np.float32]:
        """The mean of the points (world frame)."""
        return self.points_m.mean(axis=0)

    @cached_property
    def bounds_m(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The points' axis-aligned box: (min corner, max corner), world frame."""
        points = self.points_m
        return points.min(axis=0).astype(np.float64), points.max(axis=0).astype(np.float64)


def observe(
    frame: Frame,
    world_T_camera: ArrayLike,
    detections: Sequence[Detection],
    config: GraphConstructorConfig,
) -> list[Observation]:
    """The detections scoring above `config.min_score` that back-project to at least
    `config.min_detection_points` points, in order, with those points.

    Raises `PerceptionError` for a pose that is not a finite 4x4 matrix or a mask that does
    not match the image; NaN, inf and negative depth count as invalid (no points).
    """
    pose = finite_pose(world_T_camera, "world_T_camera", PerceptionError)
    frame = frame.sanitized()
    intrinsics = frame.intrinsics
    check_masks(detections, intrinsics.height, intrinsics.width)
    observations = []
    for detection in keep_confident(detections, config.min_score):
        assert detection.box_xyxy is not None  # filled from the mask on construction
        points = backproject(
            detection.mask,
            detection.box_xyxy,
            frame.depth_m,
            intrinsics,
            pose,
            config.backprojection,
        )
        if len(points) >= config.min_detection_points:
            observations.append(Observation(detection, points))
    return observations
