"""The simulated robot backend: `SimRobot` drives the MuJoCo world's mobile manipulator.

Beside the robot, what only the simulator can supply: the ground truth it attaches to
every frame (`SimTruth`), the detector that reads it (`SimDetector`), the ground-truth
pose estimator (`TruePoseEstimator`), and both as pipeline components (`SIM_COMPONENTS`).
"""

from curiousbot.sim.gl import configure_gl

configure_gl()  # the headless GL backend, before the modules below import mujoco

from curiousbot.robots.sim.arm_ik import ArmIK, ArmIKConfig  # noqa: E402
from curiousbot.robots.sim.components import SIM_COMPONENTS  # noqa: E402
from curiousbot.robots.sim.depth_noise import DepthNoiseConfig, apply_depth_noise  # noqa: E402
from curiousbot.robots.sim.detector import SimDetector, SimDetectorConfig  # noqa: E402
from curiousbot.robots.sim.odometry import OdometryConfig, OdometryDrift  # noqa: E402
from curiousbot.robots.sim.robot import ControlConfig, SimRobot, SimRobotConfig  # noqa: E402
from curiousbot.robots.sim.true_pose import TruePoseEstimator  # noqa: E402
from curiousbot.robots.sim.truth import SimTruth, sim_truth  # noqa: E402

__all__ = [
    "SIM_COMPONENTS",
    "ArmIK",
    "ArmIKConfig",
    "ControlConfig",
    "DepthNoiseConfig",
    "OdometryConfig",
    "OdometryDrift",
    "SimDetector",
    "SimDetectorConfig",
    "SimRobot",
    "SimRobotConfig",
    "SimTruth",
    "TruePoseEstimator",
    "apply_depth_noise",
    "sim_truth",
]
