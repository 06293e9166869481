"""Helpers for the robot tests: scenes, noiseless robots, gripper poses."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

SCENES = Path(__file__).parent / "scenes"


def approach_pose(position: np.ndarray, approach: np.ndarray, closing: np.ndarray) -> np.ndarray:
    """world_T_gripper with z = approach and y = finger closing axis (made orthogonal)."""
    z = approach / np.linalg.norm(approach)
    y = closing - z * (closing @ z)
    y /= np.linalg.norm(y)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([np.cross(y, z), y, z])
    pose[:3, 3] = position
    return pose


def rotate_about_z(pose: np.ndarray, pivot: np.ndarray, angle_rad: float) -> np.ndarray:
    """`pose` turned by `angle_rad` about the vertical axis through `pivot`."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    out = np.eye(4)
    out[:3, :3] = rz @ pose[:3, :3]
    out[:3, 3] = pivot + rz @ (pose[:3, 3] - pivot)
    return out


def noiseless_robot(world, width: int = 160, height: int = 120):
    from curiousbot.robots.sim import SimRobot, SimRobotConfig

    config = SimRobotConfig.noiseless(width=width, height=height)
    return SimRobot(world, config, np.random.default_rng(0))
