"""Tests on axis-aligned boxes (world frame, metres) that several stages share."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def box_gap_m(
    a_min: NDArray[np.floating],
    a_max: NDArray[np.floating],
    b_min: NDArray[np.floating],
    b_max: NDArray[np.floating],
) -> float:
    """Euclidean distance between two axis-aligned boxes (0 when they touch or overlap)."""
    gap = np.maximum(0.0, np.maximum(a_min - b_max, b_min - a_max))
    return float(np.linalg.norm(gap))


def share_in_box(
    points: NDArray[np.floating],
    box_min: NDArray[np.floating],
    box_max: NDArray[np.floating],
    pad_m: float,
) -> float:
    """Share of the points (N x D, D = 3 or the first 2 axes) inside the box padded by
    `pad_m` on every side; 0 for no points."""
    inside = np.all((points >= box_min - pad_m) & (points <= box_max + pad_m), axis=1)
    return float(np.mean(inside)) if len(inside) else 0.0
