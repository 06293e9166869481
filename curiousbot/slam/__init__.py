"""Camera poses from robot odometry and RGB-D frames, behind the `PoseEstimator` protocol.

Estimators: `odometry` (raw) and `rgbd` (registration + pose graph on Open3D, the
default); build one with `make_pose_estimator(config)`. `ground_truth` (simulator frames
only) comes with the sim backend (`curiousbot.robots.sim.true_pose`).
Open3D is imported only when the `rgbd` estimator is built.
"""

from curiousbot.slam.base import PoseEstimator, SlamError
from curiousbot.slam.config import (
    ESTIMATOR_NAMES,
    KeyframeConfig,
    LoopClosureConfig,
    PoseGraphConfig,
    RegistrationConfig,
    SlamConfig,
)
from curiousbot.slam.factory import make_pose_estimator
from curiousbot.slam.metrics import TrajectoryError, absolute_trajectory_error

__all__ = [
    "ESTIMATOR_NAMES",
    "KeyframeConfig",
    "LoopClosureConfig",
    "PoseEstimator",
    "PoseGraphConfig",
    "RegistrationConfig",
    "SlamConfig",
    "SlamError",
    "TrajectoryError",
    "absolute_trajectory_error",
    "make_pose_estimator",
]
