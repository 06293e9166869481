"""Depth noise modelled on the Intel RealSense D455.

A stereo camera measures disparity; a constant disparity error becomes a depth error that
grows with distance squared: sigma(z) = k * z^2. The D455 datasheet gives an RMS error
below 2 % at 4 m, so k = 0.02 * 4 / 4^2 = 0.005 per metre. Pixels are invalid (0) outside
the working range (0.4-6 m), on depth discontinuities (stereo matching fails at object
edges) and, rarely, at random.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field


class DepthNoiseConfig(BaseModel):
    """D455-like depth noise; `enabled=False` returns the rendered depth unchanged."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    enabled: bool = True
    sigma_per_m2: float = Field(0.005, ge=0.0)  # sigma_m = sigma_per_m2 * depth_m**2
    min_range_m: float = Field(0.4, ge=0.0)
    max_range_m: float = Field(6.0, gt=0.0)
    # A pixel is dropped when the depth spread in its 3x3 neighborhood exceeds this
    # fraction of its depth (a depth edge).
    edge_relative_jump: float = Field(0.05, gt=0.0)
    dropout_fraction: float = Field(0.002, ge=0.0, le=1.0)  # random invalid pixels


def _extreme_3x3(padded: NDArray[np.float32], pick: np.ufunc) -> NDArray[np.float32]:
    """The max or min (`pick`) of every 3x3 neighbourhood of an image padded by one pixel."""
    rows = pick(pick(padded[:-2], padded[1:-1]), padded[2:])
    result: NDArray[np.float32] = pick(pick(rows[:, :-2], rows[:, 1:-1]), rows[:, 2:])
    return result


def neighborhood_spread(image: NDArray[np.float32]) -> NDArray[np.float32]:
    """Max minus min of every pixel's 3x3 neighbourhood, edge pixels repeated beyond the
    border: what `scipy.ndimage.maximum_filter(image, size=3)` minus `minimum_filter` give
    (their default border mode mirrors, which for 3x3 repeats the edge), several times
    faster (two strided passes per extreme instead of a generic filter)."""
    padded = np.pad(image, 1, mode="edge")
    return _extreme_3x3(padded, np.maximum) - _extreme_3x3(padded, np.minimum)


def apply_depth_noise(
    depth_m: NDArray[np.float32], config: DepthNoiseConfig, rng: np.random.Generator
) -> NDArray[np.float32]:
    """A noisy copy of a rendered depth image (metres, 0 = invalid)."""
    if not config.enabled:
        return depth_m.astype(np.float32, copy=True)
    depth = depth_m.astype(np.float32, copy=True)
    valid = (depth >= config.min_range_m) & (depth <= config.max_range_m)
    # Edges: the spread of the 3x3 neighborhood, with invalid neighbors counted as far.
    filled = np.where(depth > 0, depth, np.float32(config.max_range_m * 2))
    spread = neighborhood_spread(filled)
    valid &= spread <= config.edge_relative_jump * depth
    if config.dropout_fraction > 0:
        valid &= rng.random(depth.shape) >= config.dropout_fraction
    sigma = np.float32(config.sigma_per_m2) * depth * depth
    noisy = depth + sigma * rng.standard_normal(depth.shape, dtype=np.float32)
    return np.where(valid, noisy, np.float32(0.0)).astype(np.float32)
