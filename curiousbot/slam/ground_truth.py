"""The `ground_truth` estimator: the simulator's true camera pose (debugging, upper bounds).

Only simulator frames carry `world_T_camera_true`; on a real robot this estimator refuses
the first frame with a clear error instead of silently returning odometry.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from curiousbot.robots.base import Frame
from curiousbot.slam.base import SlamError, check_pose


class GroundTruthEstimator:
    """Returns `frame.world_T_camera_true`."""

    name = "ground_truth"

    def estimate(self, frame: Frame) -> NDArray[np.float64]:
        if frame.world_T_camera_true is None:
            raise SlamError(
                "the 'ground_truth' estimator needs simulator frames (world_T_camera_true is "
                "None); use estimator 'rgbd' or 'odometry' on a real robot"
            )
        return check_pose("world_T_camera_true", frame.world_T_camera_true).copy()

    def reset(self) -> None:
        """Stateless: nothing to forget."""
