"""Build the configured pose estimator by name."""

from __future__ import annotations

from curiousbot.errors import MissingDependencyError
from curiousbot.slam.base import PoseEstimator, SlamError
from curiousbot.slam.config import ESTIMATOR_NAMES, SlamConfig


def make_pose_estimator(config: SlamConfig | str | None = None) -> PoseEstimator:
    """`odometry` or `rgbd` (the default); a name or a full `SlamConfig`.

    `ground_truth` is a valid name that only the sim backend can build (it reads simulator
    frames); here it raises `SlamError` pointing there.
    """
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
        raise SlamError(
            "the 'ground_truth' estimator reads the simulator's true camera pose, so the sim "
            "backend supplies it (curiousbot.robots.sim.true_pose, built by build_explorer "
            "with the sim's components); choose odometry or rgbd here"
        )
    try:
        from curiousbot.slam.rgbd import RgbdSlam  # imports Open3D only when needed
    except (ImportError, OSError) as exc:
        # Open3D missing, or its shared library cannot load libusb (OSError on dlopen)
        raise MissingDependencyError(
            "the 'rgbd' pose estimator (Open3D)",
            f"{type(exc).__name__}: {exc}. Install Open3D with `pip install open3d-cpu` and "
            "its system library with `apt install libusb-1.0-0` (scripts/setup.sh does "
            "both), or use the 'odometry' estimator instead",
        ) from exc
    return RgbdSlam(config)
