"""Base poses that face a point from a distance range, where the robot fits and can get to.

Skills need them ("stand 0.85-1.0 m in front of this handle", "face the table from
1.3-1.6 m") and so does frontier exploration (a pose looking at a frontier). Candidates lie
on rings around the target (every `distance_step_m` within the range, every
`angle_step_rad` around it, or within `max_angle_rad` of a preferred `direction`), each
facing the target. A candidate counts when the body fits there (with its margin) and the
robot reaches it (finite `cost_to_go`); the best has the lowest path cost plus
`angle_weight_m` per radian off the preferred direction and `distance_weight` per metre
off the middle of the range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.mapping.floor_grid import FloorGrid
from curiousbot.mapping.path_search import poses_free
from curiousbot.robots.base import SE2Pose


class ViewpointConfig(BaseModel):
    """Sampling and ranking of facing poses."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    distance_step_m: float = Field(0.05, gt=0.0)
    angle_step_rad: float = Field(0.1, gt=0.0)
    angle_weight_m: float = Field(1.0, ge=0.0)  # path metres one radian off is worth
    distance_weight: float = Field(0.5, ge=0.0)  # path metres per metre off the middle


@dataclass(frozen=True)
class FacingPose:
    """A base pose facing a target, its path cost from the robot and its distance (m)."""

    pose: SE2Pose
    cost_m: float
    distance_m: float
    angle_off_rad: float


def ring_candidates(
    target_xy: tuple[float, float],
    distances_m: NDArray[np.float64],
    angles_rad: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Poses (N x 3: x, y, yaw) at each distance and bearing from the target, facing it."""
    grid_d, grid_a = np.meshgrid(distances_m, angles_rad, indexing="ij")
    d, a = grid_d.ravel(), grid_a.ravel()
    x = target_xy[0] + d * np.cos(a)
    y = target_xy[1] + d * np.sin(a)
    yaw = np.arctan2(-np.sin(a), -np.cos(a))
    return np.stack([x, y, yaw], axis=1)


def fitting(grid: FloorGrid, poses: NDArray[np.float64], costs: NDArray) -> NDArray[np.bool_]:
    """Which poses (N x 3) the body fits at and the robot reaches (finite cost)."""
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    cells = grid.cell_of(poses[:, :2])
    ok = grid.on_grid(cells)
    ok[ok] = np.isfinite(costs[cells[ok, 0], cells[ok, 1]])
    ok[ok] = poses_free(grid, poses[ok])
    return ok


def facing_poses(
    grid: FloorGrid,
    target_xy: tuple[float, float],
    distance_m: tuple[float, float],
    costs: NDArray,
    *,
    direction_rad: float | None = None,
    max_angle_rad: float = math.pi,
    config: ViewpointConfig | None = None,
) -> list[FacingPose]:
    """Reachable poses facing `target_xy` from `distance_m` = (min, max), best first.

    `direction_rad` is the preferred bearing from the target to the robot (a door's
    outward normal, say) and `max_angle_rad` how far off it a pose may lie. `costs` is
    `cost_to_go` from the robot's position.
    """
    config = config or ViewpointConfig()
    low, high = distance_m
    if not (0.0 <= low <= high):
        raise ValueError(f"distance range must be 0 <= min <= max, got {distance_m}")
    distances = np.linspace(low, high, max(1, math.ceil((high - low) / config.distance_step_m) + 1))
    center = 0.0 if direction_rad is None else direction_rad
    half = min(math.pi, max_angle_rad) if direction_rad is not None else math.pi
    count = max(1, math.ceil(2 * half / config.angle_step_rad))
    if half >= math.pi:
        offsets = np.linspace(-math.pi, math.pi, count, endpoint=False)
    else:
        offsets = np.linspace(-half, half, count + 1)
    poses = ring_candidates(target_xy, distances, center + offsets)
    offs = np.tile(offsets, len(distances))
    dist = np.repeat(distances, len(offsets))
    ok = fitting(grid, poses, costs)
    if direction_rad is None:
        offs = np.zeros_like(offs)
    cells = grid.cell_of(poses[:, :2])
    result = []
    middle = (low + high) / 2.0
    for index in np.flatnonzero(ok):
        i, j = cells[index]
        x, y, yaw = (float(v) for v in poses[index])
        score = (
            float(costs[i, j])
            + config.angle_weight_m * abs(float(offs[index]))
            + config.distance_weight * abs(float(dist[index]) - middle)
        )
        result.append(
            (
                score,
                FacingPose(
                    SE2Pose(x, y, yaw), float(costs[i, j]), float(dist[index]), float(offs[index])
                ),
            )
        )
    result.sort(key=lambda item: item[0])
    return [pose for _, pose in result]
