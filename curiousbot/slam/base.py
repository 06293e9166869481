"""The `PoseEstimator` contract: one camera pose per frame, in order, in the world frame.

The world frame is the odometry frame at the first frame (the start pose is known), so
every estimator returns exactly `world_T_camera_odom` for the first frame it sees.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from curiousbot.errors import CuriousbotError
from curiousbot.geometry import finite_pose
from curiousbot.robots.base import Frame


class SlamError(CuriousbotError):
    """A pose estimator was misconfigured or given a frame it cannot use."""


@runtime_checkable
class PoseEstimator(Protocol):
    """Estimates `world_T_camera` (4x4 float64, OpenCV camera axes) for each frame."""

    name: str

    def estimate(self, frame: Frame) -> NDArray[np.float64]:
        """The camera pose of `frame`; call once per frame, in capture order."""
        ...

    def reset(self) -> None:
        """Forget every frame seen; the next frame starts a new world frame."""
        ...


def check_pose(name: str, world_T_camera: NDArray[np.float64]) -> NDArray[np.float64]:
    """A 4x4 rigid transform as float64, or `SlamError` naming what is wrong."""
    return finite_pose(world_T_camera, name, SlamError)
