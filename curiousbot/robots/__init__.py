"""Robot backends behind one contract (`curiousbot.robots.base.Robot`)."""

from curiousbot.robots.base import (
    CameraIntrinsics,
    Frame,
    GraspResult,
    MotionResult,
    Robot,
    SE2Pose,
    SupportsCheckpoint,
)

__all__ = [
    "CameraIntrinsics",
    "Frame",
    "GraspResult",
    "MotionResult",
    "Robot",
    "SE2Pose",
    "SupportsCheckpoint",
]
