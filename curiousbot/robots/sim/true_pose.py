"""The `ground_truth` pose estimator: the simulator's true camera pose (debugging, upper
bounds). It lives with the sim backend because only simulator frames carry the true pose
(`SimTruth.world_T_camera_true`); given a real robot's frame it refuses with a clear error
instead of silently returning odometry.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from curiousbot.robots.base import Frame
from curiousbot.robots.sim.truth import sim_truth
from curiousbot.slam import SlamConfig, SlamError
from curiousbot.slam.base import check_pose


class TruePoseEstimator:
    """Returns `frame.truth.world_T_camera_true` (a `PoseEstimator`)."""

    name = "ground_truth"

    def __init__(self, config: SlamConfig | None = None) -> None:
        """`config` is accepted like every estimator's; nothing in it applies."""

    def estimate(self, frame: Frame) -> NDArray[np.float64]:
        truth = sim_truth(frame, "the 'ground_truth' estimator", SlamError)
        if truth.world_T_camera_true is None:
            raise SlamError(
                "the 'ground_truth' estimator needs simulator frames with the true camera "
                "pose (frame.truth.world_T_camera_true is None)"
            )
        return check_pose("world_T_camera_true", truth.world_T_camera_true).copy()

    def reset(self) -> None:
        """Stateless: nothing to forget."""
