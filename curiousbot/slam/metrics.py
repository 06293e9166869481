"""Absolute trajectory error, without alignment (the start pose is known)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from curiousbot.slam import se3
from curiousbot.slam.base import SlamError


@dataclass(frozen=True)
class TrajectoryError:
    """RMSE over frames of the translation (m) and rotation (rad) error; and the worst."""

    rmse_m: float
    rmse_rad: float
    max_m: float
    frames: int


def absolute_trajectory_error(
    estimated: Sequence[NDArray[np.float64]], truth: Sequence[NDArray[np.float64]]
) -> TrajectoryError:
    """Per-frame pose error est vs truth, both world_T_camera in the same world frame."""
    if len(estimated) != len(truth) or not estimated:
        raise SlamError(
            f"need equally many estimated and true poses (>0), got {len(estimated)} "
            f"and {len(truth)}"
        )
    pairs = list(zip(estimated, truth, strict=True))
    t_err = np.array([np.linalg.norm(e[:3, 3] - t[:3, 3]) for e, t in pairs])
    r_err = np.array([se3.rotation_rad(se3.relative(t, e)) for e, t in pairs])
    return TrajectoryError(
        rmse_m=float(np.sqrt(np.mean(t_err**2))),
        rmse_rad=float(np.sqrt(np.mean(r_err**2))),
        max_m=float(t_err.max()),
        frames=len(t_err),
    )
