"""Build the configured pose estimator by name."""

from __future__ import annotations

from curiousbot.slam.base import PoseEstimator, SlamError
from curiousbot.slam.config import ESTIMATOR_NAMES, SlamConfig


def make_pose_estimator(config: SlamConfig | str | None = None) -> PoseEstimator:
    """`odometry`, `rgbd` (the default) or `ground_truth`; a name or a full `SlamConfig`."""
    if config is None:
        config = SlamConfig()
    elif isinstance(config, str):
        if config not in ESTIMATOR_NAMES:
            raise SlamError(
                f"unknown pose estimator {config!r}; choose one of {', '.join(ESTIMATOR_NAMES)}"
            )
        config = SlamConfig(estimator=config)  # type: ignore[arg-type]
    if config.estimator == "odometry":
        from curiousbot.slam.odometry import OdometryEstimator

        return OdometryEstimator()
    if config.estimator == "ground_truth":
        from curiousbot.slam.ground_truth import GroundTruthEstimator

        return GroundTruthEstimator()
    from curiousbot.slam.rgbd import RgbdSlam  # imports Open3D only when needed

    return RgbdSlam(config)
