"""Small rigid-transform helpers on 4x4 matrices (numpy; scipy for the rotation log)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

Matrix4 = NDArray[np.float64]


def inverse(a_T_b: Matrix4) -> Matrix4:
    """b_T_a of a rigid transform, exactly (no general matrix inverse)."""
    rotation = a_T_b[:3, :3]
    out = np.eye(4)
    out[:3, :3] = rotation.T
    out[:3, 3] = -rotation.T @ a_T_b[:3, 3]
    return out


def relative(world_T_a: Matrix4, world_T_b: Matrix4) -> Matrix4:
    """a_T_b: the pose of b seen from a."""
    return inverse(world_T_a) @ world_T_b


def translation_m(a_T_b: Matrix4) -> float:
    return float(np.linalg.norm(a_T_b[:3, 3]))


def rotation_rad(a_T_b: Matrix4) -> float:
    """Angle of the rotation part, in [0, pi]."""
    cos = (np.trace(a_T_b[:3, :3]) - 1.0) / 2.0
    return float(np.arccos(np.clip(cos, -1.0, 1.0)))


def exceeds(a_T_b: Matrix4, max_m: float, max_rad: float) -> bool:
    """The motion is longer than `max_m` or turns more than `max_rad`."""
    return translation_m(a_T_b) > max_m or rotation_rad(a_T_b) > max_rad


def describe(a_T_b: Matrix4) -> str:
    """'1.2 cm / 0.30 deg': the size of a motion, for logs and reasons."""
    return f"{100 * translation_m(a_T_b):.1f} cm / {np.degrees(rotation_rad(a_T_b)):.2f} deg"


def orthonormalize(a_T_b: Matrix4) -> Matrix4:
    """The nearest rigid transform (rotation re-projected onto SO(3))."""
    out = np.array(a_T_b, dtype=np.float64)
    out[:3, :3] = Rotation.from_matrix(out[:3, :3]).as_matrix()
    out[3] = [0.0, 0.0, 0.0, 1.0]
    return out
