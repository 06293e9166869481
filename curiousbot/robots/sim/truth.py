"""What the simulator knows about each frame and a real robot never does.

`SimRobot.observe` attaches a `SimTruth` to every `Frame` (`frame.truth`): the rendered
segmentation with its id -> label table, and the true camera pose. Only the simulator's
own components read it (its detector, `curiousbot.robots.sim.detector`; its ground-truth
pose estimator, `curiousbot.robots.sim.true_pose`) and evaluation (the SLAM error);
robot-agnostic code sees a `FrameTruth` it cannot look into.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from curiousbot.errors import CuriousbotError, FrameError
from curiousbot.robots.base import Frame, Matrix4, check_matrix4


@dataclass(frozen=True)
class SimTruth:
    """A frame's simulator ground truth (`FrameTruth`); every field may be left out."""

    segmentation: NDArray[np.int32] | None = None  # HxW segment ids, -1 for none
    segment_labels: Mapping[int, str] = field(default_factory=dict)  # id -> category or part
    world_T_camera_true: Matrix4 | None = None  # the camera's true pose (OpenCV axes)

    def check(self, frame: Frame) -> None:
        h, w = frame.intrinsics.height, frame.intrinsics.width
        if self.world_T_camera_true is not None:
            check_matrix4("world_T_camera_true", self.world_T_camera_true)
        seg = self.segmentation
        if seg is not None and (seg.shape != (h, w) or not np.issubdtype(seg.dtype, np.integer)):
            raise FrameError(f"segmentation must be integer {h}x{w}, got {seg.dtype} {seg.shape}")


def sim_truth(frame: Frame | None, who: str, error: type[CuriousbotError]) -> SimTruth:
    """The simulator truth of `frame`, or `error` saying that `who` needs simulator frames."""
    truth = None if frame is None else frame.truth
    if not isinstance(truth, SimTruth):
        raise error(
            f"{who} needs simulator frames (frame.truth is "
            f"{type(truth).__name__ if truth is not None else 'None'}, not SimTruth); "
            "on a real robot use another one"
        )
    return truth
