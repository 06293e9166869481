"""The arm's IK: reachable poses converge; a solve that reaches a fixed point (out of
reach) stops there with the answer the full iteration budget would have given."""

from __future__ import annotations

import numpy as np

from curiousbot.robots.sim.arm_ik import ArmIK, ArmIKConfig
from curiousbot.sim.robot_model import ARM_READY_Q

READY = np.asarray(ARM_READY_Q, dtype=float)


def test_a_reachable_pose_converges_to_the_pose():
    ik = ArmIK()
    target = ik.forward(READY + np.array([0.3, -0.2, 0.25, 0.1, 0.2, -0.3]))
    solution = ik.solve(target, [READY])
    assert solution.converged
    reached = ik.forward(solution.q)
    assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) < 0.003


def test_stopping_at_a_fixed_point_gives_what_the_full_budget_gives():
    rng = np.random.default_rng(0)
    early, full = ArmIK(), ArmIK(ArmIKConfig(fixed_point_rad=0.0))
    ready_pose = early.forward(READY)
    out_of_reach = 0
    for _ in range(20):
        target = ready_pose.copy()
        target[:3, 3] += rng.uniform(-1.0, 1.0, 3) * [0.8, 0.8, 0.6]
        a, b = early.solve(target, [READY]), full.solve(target, [READY])
        assert a.converged == b.converged
        assert np.allclose(a.q, b.q, atol=1e-5)
        assert abs(a.position_error_m - b.position_error_m) < 1e-5
        out_of_reach += not b.converged
    assert out_of_reach >= 5  # the comparison covers poses out of reach
