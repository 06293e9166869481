"""D455-like depth noise: error grows with distance squared, invalid pixels where expected."""

from __future__ import annotations

import numpy as np
import pytest

from curiousbot.robots.sim.depth_noise import DepthNoiseConfig, apply_depth_noise


def _flat(depth_m: float, shape=(200, 200)) -> np.ndarray:
    return np.full(shape, depth_m, dtype=np.float32)


def test_error_grows_with_distance_squared():
    config = DepthNoiseConfig(dropout_fraction=0.0)
    near = apply_depth_noise(_flat(1.0), config, np.random.default_rng(0)) - 1.0
    far = apply_depth_noise(_flat(4.0), config, np.random.default_rng(1)) - 4.0
    assert near.std() == pytest.approx(0.005 * 1.0**2, rel=0.05)
    assert far.std() == pytest.approx(0.005 * 4.0**2, rel=0.05)  # 2 % at 4 m (datasheet)
    assert abs(far.mean()) < 0.01


def test_out_of_range_and_edges_are_invalid():
    depth = _flat(2.0)
    depth[:, 100:] = 3.0  # a depth edge at column 100
    depth[:10] = 0.2  # closer than 0.4 m
    depth[-10:] = 7.0  # beyond 6 m
    noisy = apply_depth_noise(
        depth, DepthNoiseConfig(dropout_fraction=0.0), np.random.default_rng(0)
    )
    assert np.all(noisy[:10] == 0) and np.all(noisy[-10:] == 0)
    assert np.all(noisy[20:180, 99:101] == 0)  # both sides of the edge
    assert np.all(noisy[20:180, 10:90] > 0) and np.all(noisy[20:180, 110:190] > 0)
    assert noisy.dtype == np.float32


def test_dropout_fraction_and_seed():
    config = DepthNoiseConfig(dropout_fraction=0.05)
    a = apply_depth_noise(_flat(2.0), config, np.random.default_rng(7))
    b = apply_depth_noise(_flat(2.0), config, np.random.default_rng(7))
    c = apply_depth_noise(_flat(2.0), config, np.random.default_rng(8))
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    # Pixels drop out at about the configured rate.
    assert np.mean(a == 0) == pytest.approx(0.05, abs=0.01)


def test_disabled_returns_depth_unchanged():
    depth = _flat(7.5)
    out = apply_depth_noise(depth, DepthNoiseConfig(enabled=False), np.random.default_rng(0))
    assert np.array_equal(out, depth) and out is not depth


def test_the_neighborhood_spread_is_scipys_3x3_max_minus_min():
    from scipy import ndimage

    from curiousbot.robots.sim.depth_noise import neighborhood_spread

    rng = np.random.default_rng(3)
    for shape in ((1, 1), (2, 5), (48, 64)):
        image = rng.uniform(0.3, 6.0, shape).astype(np.float32)
        image[rng.random(shape) < 0.2] = 12.0  # invalid pixels count as far
        expected = ndimage.maximum_filter(image, size=3) - ndimage.minimum_filter(image, size=3)
        assert np.array_equal(neighborhood_spread(image), expected)
