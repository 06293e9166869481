"""SE2 algebra laws and the drift model's statistics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from curiousbot.robots.base import SE2Pose
from curiousbot.robots.sim.odometry import (
    OdometryConfig,
    OdometryDrift,
    compose,
    inverse,
    wrap_angle,
)

coord = st.floats(-10.0, 10.0)
angle = st.floats(-math.pi, math.pi)
poses = st.builds(SE2Pose, coord, coord, angle)


def _close(a: SE2Pose, b: SE2Pose, tol: float = 1e-9) -> bool:
    return abs(a.x - b.x) < tol and abs(a.y - b.y) < tol and abs(wrap_angle(a.yaw - b.yaw)) < tol


@given(poses)
def test_compose_with_inverse_is_identity(a):
    assert _close(compose(a, inverse(a)), SE2Pose(0.0, 0.0, 0.0))
    assert _close(compose(inverse(a), a), SE2Pose(0.0, 0.0, 0.0))


@given(poses, poses, poses)
def test_compose_is_associative_and_matches_matrices(a, b, c):
    assert _close(compose(compose(a, b), c), compose(a, compose(b, c)), 1e-8)
    assert np.allclose(compose(a, b).matrix(), a.matrix() @ b.matrix(), atol=1e-9)


def _drive(config: OdometryConfig, seed: int, steps: int = 400) -> tuple[SE2Pose, SE2Pose]:
    """Drive 4 m straight in 1 cm steps; return (estimate, truth)."""
    drift = OdometryDrift(SE2Pose(0.0, 0.0, 0.0), config, np.random.default_rng(seed))
    truth = SE2Pose(0.0, 0.0, 0.0)
    for _ in range(steps):
        truth = compose(truth, SE2Pose(0.01, 0.0, 0.0))
        drift.update(truth)
    return drift.estimate, truth


def test_disabled_drift_reports_the_truth():
    estimate, truth = _drive(OdometryConfig(enabled=False), seed=0)
    assert _close(estimate, truth, 1e-9)


def test_drift_sigma_grows_with_the_square_root_of_the_distance():
    config = OdometryConfig(yaw_sigma_per_sqrt_m=0.0, yaw_sigma_per_sqrt_rad=0.0)
    errors = [_drive(config, seed)[0].y for seed in range(200)]
    # Lateral sigma after 4 m: 0.01 m/sqrt(m) * sqrt(4 m) = 2 cm.
    assert np.std(errors) == pytest.approx(0.02, rel=0.15)
    assert abs(np.mean(errors)) < 0.005
