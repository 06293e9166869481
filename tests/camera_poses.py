"""Camera poses for tests: one helper shared by the mapping and perception tests."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def look_at(eye: ArrayLike, target: ArrayLike) -> np.ndarray:
    """world_T_camera for an OpenCV camera at `eye` looking at `target`, world z up."""
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    forward = target - eye
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([right, down, forward])
    pose[:3, 3] = eye
    return pose
