"""The `odometry` estimator: the robot's own (drifting) camera pose, unchanged."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from curiousbot.robots.base import Frame
from curiousbot.slam.base import check_pose


class OdometryEstimator:
    """Returns `frame.world_T_camera_odom`: the baseline every other estimator must beat."""

    name = "odometry"

    def estimate(self, frame: Frame) -> NDArray[np.float64]:
        return check_pose("world_T_camera_odom", frame.world_T_camera_odom).copy()

    def reset(self) -> None:
        """Stateless: nothing to forget."""
