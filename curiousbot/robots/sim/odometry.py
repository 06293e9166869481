"""Odometry drift: the base pose the robot believes, integrated from noisy increments.

Each control tick the true planar motion (in the base frame of the previous tick) is
corrupted by zero-mean noise whose variance grows with the distance and the angle moved
(a random walk, as with leg odometry), then integrated. So the error grows with the path,
not with time: a robot standing still does not drift.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.robots.base import SE2Pose


class OdometryConfig(BaseModel):
    """Random-walk odometry drift; `enabled=False` reports the true pose."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    enabled: bool = True
    translation_sigma_per_sqrt_m: float = Field(0.01, ge=0.0)  # 1 cm after 1 m
    yaw_sigma_per_sqrt_m: float = Field(0.005, ge=0.0)  # rad per sqrt(m) traveled
    yaw_sigma_per_sqrt_rad: float = Field(0.01, ge=0.0)  # rad per sqrt(rad) turned


def compose(a: SE2Pose, b: SE2Pose) -> SE2Pose:
    """a * b: the pose b (expressed in a's frame) in a's parent frame."""
    c, s = math.cos(a.yaw), math.sin(a.yaw)
    return SE2Pose(
        float(a.x + c * b.x - s * b.y), float(a.y + s * b.x + c * b.y), wrap_angle(a.yaw + b.yaw)
    )


def inverse(a: SE2Pose) -> SE2Pose:
    c, s = math.cos(a.yaw), math.sin(a.yaw)
    return SE2Pose(float(-(c * a.x + s * a.y)), float(-(-s * a.x + c * a.y)), wrap_angle(-a.yaw))


def wrap_angle(angle_rad: float) -> float:
    """The angle in [-pi, pi)."""
    return float((angle_rad + math.pi) % (2.0 * math.pi) - math.pi)


class OdometryDrift:
    """Integrates the true base motion with noise into the odometry estimate."""

    def __init__(self, start: SE2Pose, config: OdometryConfig, rng: np.random.Generator) -> None:
        self.config = config
        self._rng = rng
        self._last_true = start
        self.estimate = start  # odom_T_base: the robot starts knowing its pose

    def update(self, world_T_base_true: SE2Pose) -> SE2Pose:
        """Advance by the true motion since the last call; returns the new estimate."""
        delta = compose(inverse(self._last_true), world_T_base_true)
        self._last_true = world_T_base_true
        if self.config.enabled:
            dist = math.hypot(delta.x, delta.y)
            turn = abs(delta.yaw)
            sigma_t = self.config.translation_sigma_per_sqrt_m * math.sqrt(dist)
            sigma_yaw = math.sqrt(
                self.config.yaw_sigma_per_sqrt_m**2 * dist
                + self.config.yaw_sigma_per_sqrt_rad**2 * turn
            )
            nx, ny, nyaw = self._rng.standard_normal(3)
            delta = SE2Pose(
                delta.x + sigma_t * nx, delta.y + sigma_t * ny, delta.yaw + sigma_yaw * nyaw
            )
        self.estimate = compose(self.estimate, delta)
        return self.estimate

    def state_dict(self) -> dict[str, list[float]]:
        """The estimate and the last true pose (the generator is saved by its owner)."""
        return {
            "estimate": [self.estimate.x, self.estimate.y, self.estimate.yaw],
            "last_true": [self._last_true.x, self._last_true.y, self._last_true.yaw],
        }

    def load_state_dict(self, state: dict[str, list[float]]) -> None:
        self.estimate = SE2Pose(*(float(v) for v in state["estimate"]))
        self._last_true = SE2Pose(*(float(v) for v in state["last_true"]))
