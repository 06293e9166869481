"""The simulated robot backend: `SimRobot` drives the MuJoCo world's mobile manipulator."""

from curiousbot.robots.sim.arm_ik import ArmIK, ArmIKConfig
from curiousbot.robots.sim.depth_noise import DepthNoiseConfig, apply_depth_noise
from curiousbot.robots.sim.odometry import OdometryConfig, OdometryDrift
from curiousbot.robots.sim.robot import ControlConfig, SimRobot, SimRobotConfig

__all__ = [
    "ArmIK",
    "ArmIKConfig",
    "ControlConfig",
    "DepthNoiseConfig",
    "OdometryConfig",
    "OdometryDrift",
    "SimRobot",
    "SimRobotConfig",
    "apply_depth_noise",
]
