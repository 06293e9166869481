"""Arm inverse kinematics with mink, in the robot body frame.

The solver runs on a separate arm-only model (`build_arm_model`: the same chain on a fixed
body), so targets are body_T_gripper and the solve never touches the world's state.
Differential IK (mink + daqp) with joint limits and a light posture task towards the bent
ready pose, which keeps solutions elbow-up and away from the stow pose's elbow limit.
"""

from __future__ import annotations

from dataclasses import dataclass

import mink
import mujoco
import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.sim.robot_model import ARM_JOINTS, ARM_READY_Q, TCP_SITE, build_arm_model


class ArmIKConfig(BaseModel):
    """Differential IK settings."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    max_iterations: int = Field(150, ge=1)
    step_s: float = Field(0.1, gt=0.0)  # integration step of one IK iteration
    position_tolerance_m: float = Field(0.003, gt=0.0)
    orientation_tolerance_rad: float = Field(0.01, gt=0.0)
    # An iteration that moves no joint by more than this has reached a fixed point (a pose
    # out of reach, the arm pressed into its limits: every further iteration would repeat
    # it), so the solve stops there instead of at `max_iterations`.
    fixed_point_rad: float = Field(1e-6, ge=0.0)
    orientation_cost: float = Field(0.5, ge=0.0)
    posture_cost: float = Field(1e-3, ge=0.0)
    damping: float = Field(1e-3, ge=0.0)


@dataclass(frozen=True)
class IKSolution:
    """Arm joint values (model convention, relative to stow) and the remaining error."""

    q: NDArray[np.float64]
    position_error_m: float
    orientation_error_rad: float
    converged: bool


class ArmIK:
    """Solves body_T_gripper -> arm joint values."""

    def __init__(self, config: ArmIKConfig | None = None) -> None:
        self.config = config or ArmIKConfig()
        self.model = build_arm_model()
        self._qadr = np.array([self.model.joint(name).qposadr[0] for name in ARM_JOINTS])
        self._configuration = mink.Configuration(self.model)
        self._frame_task = mink.FrameTask(
            TCP_SITE,
            "site",
            position_cost=1.0,
            orientation_cost=self.config.orientation_cost,
        )
        self._posture_task = mink.PostureTask(self.model, cost=self.config.posture_cost)
        posture = self.model.qpos0.copy()
        posture[self._qadr] = ARM_READY_Q
        self._posture_task.set_target(posture)
        self._limits = [mink.ConfigurationLimit(self.model)]

    def forward(self, q_arm: NDArray[np.float64]) -> NDArray[np.float64]:
        """body_T_gripper (4x4) at the given arm joint values."""
        q = self.model.qpos0.copy()
        q[self._qadr] = q_arm
        self._configuration.update(q)
        return self._configuration.get_transform_frame_to_world(TCP_SITE, "site").as_matrix()

    def solve(
        self, body_T_target: NDArray[np.float64], seeds: list[NDArray[np.float64]]
    ) -> IKSolution:
        """Try each seed in turn; return the first converged solution, else the best one."""
        self._frame_task.set_target(mink.SE3.from_matrix(body_T_target))
        best: IKSolution | None = None
        for seed in seeds:
            solution = self._solve_from(np.asarray(seed, dtype=float))
            if solution.converged:
                return solution
            if best is None or solution.position_error_m < best.position_error_m:
                best = solution
        assert best is not None, "at least one seed is needed"
        return best

    def _solve_from(self, seed: NDArray[np.float64]) -> IKSolution:
        cfg = self.config
        q = self.model.qpos0.copy()
        q[self._qadr] = seed
        lo = self.model.jnt_range[:, 0]
        hi = self.model.jnt_range[:, 1]
        q = np.clip(q, lo, hi)
        self._configuration.update(q)
        tasks = [self._frame_task, self._posture_task]
        pos_err = rot_err = float("inf")
        for _ in range(cfg.max_iterations):
            error = self._frame_task.compute_error(self._configuration)
            pos_err = float(np.linalg.norm(error[:3]))
            rot_err = float(np.linalg.norm(error[3:]))
            if pos_err < cfg.position_tolerance_m and rot_err < cfg.orientation_tolerance_rad:
                break
            velocity = mink.solve_ik(
                self._configuration, tasks, cfg.step_s, "daqp", cfg.damping, limits=self._limits
            )
            self._configuration.integrate_inplace(velocity, cfg.step_s)
            if float(np.max(np.abs(velocity))) * cfg.step_s < cfg.fixed_point_rad:
                break  # a fixed point: out of reach from this seed
        converged = pos_err < cfg.position_tolerance_m and rot_err < cfg.orientation_tolerance_rad
        q_arm = self._configuration.q[self._qadr].copy()
        return IKSolution(q_arm, pos_err, rot_err, converged)


def joint_qpos_addresses(model: mujoco.MjModel, joints: tuple[str, ...]) -> NDArray[np.int64]:
    """qpos addresses of named 1-DoF joints."""
    return np.array([model.joint(name).qposadr[0] for name in joints])
