"""Reaching under a table (`collect_under`): the gap read from a table's points, the
sitting arm's profile against the sim arm's IK, how deep it reaches, the hand's turn, and
the clean refusals (a gap lower than the object, too deep for the arm)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from curiousbot.graph.skill import Skill
from curiousbot.robots.base import MotionResult, SE2Pose
from curiousbot.skills.collect_under import (
    UnderTableConfig,
    approaches,
    arm_height_at,
    arm_profile,
    plan_under_reach,
    reach_clearance,
    underside,
    width_across,
)
from curiousbot.skills.grasp_geometry import footprint_from_points

from .harness import ScriptedRobot, scripted_context
from .test_collect import block_points, flat_points


def table_points(
    center=(2.0, 2.0), size=(0.7, 1.0), height=0.45, apron_bottom: float | None = 0.22
) -> np.ndarray:
    """Points of a table seen all round: its top, four legs and (if any) an apron all
    round from `apron_bottom` up to the top."""
    hx, hy = size[0] / 2.0, size[1] / 2.0
    parts = [flat_points(center, size, z=height)]
    parts += [
        block_points(
            (center[0] + sx * (hx - 0.05), center[1] + sy * (hy - 0.05)), (0.05, 0.05), height
        )
        for sx in (-1, 1)
        for sy in (-1, 1)
    ]
    low = apron_bottom if apron_bottom is not None else height - 0.04
    z = np.arange(low, height, 0.015)
    u = np.arange(-hx, hx + 1e-9, 0.015)
    v = np.arange(-hy, hy + 1e-9, 0.015)
    faces = [(a, s * hy, h) for a in u for h in z for s in (-1, 1)]
    faces += [(s * hx, b, h) for b in v for h in z for s in (-1, 1)]
    local = np.array(faces)
    local[:, 0] += center[0]
    local[:, 1] += center[1]
    parts.append(local)
    return np.concatenate(parts)


def toy_footprint(center=(2.0, 2.0), yaw=0.0, size=(0.12, 0.10), height=0.12):
    footprint = footprint_from_points(block_points(center, size, height, yaw=yaw))
    assert footprint is not None
    return footprint


def test_the_gap_is_the_aprons_lower_edge_not_the_legs() -> None:
    table = underside(table_points(apron_bottom=0.22))
    assert table is not None
    assert table.gap_z == pytest.approx((0.22,) * 4, abs=0.01)
    assert table.top_z == pytest.approx(0.45, abs=0.01)
    dining = underside(table_points(height=0.72, apron_bottom=None))
    assert dining is not None
    assert min(dining.gap_z) > 0.65  # no apron: the top's edge, whatever the legs show


def test_the_planar_arm_agrees_with_the_sim_arms_ik() -> None:
    from curiousbot.robots.sim.arm_ik import ArmIK
    from curiousbot.sim.robot_model import ARM_READY_Q, SIT_DROP_M, STAND_BODY_HEIGHT_M

    ik = ArmIK()
    body_z = STAND_BODY_HEIGHT_M - SIT_DROP_M
    cfg = UnderTableConfig()
    assert cfg.shoulder_z_m == pytest.approx(body_z + 0.175)
    for tcp_ahead in (0.95, 1.05, 1.12):
        target = np.eye(4)
        target[:3, :3] = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]  # level
        target[:3, 3] = [tcp_ahead, 0.0, 0.05 - body_z]
        solution = ik.solve(target, [np.asarray(ARM_READY_Q)])
        assert solution.converged
        import mujoco

        data = mujoco.MjData(ik.model)
        data.qpos[ik._qadr] = solution.q
        mujoco.mj_kinematics(ik.model, data)
        elbow_sim = data.xpos[ik.model.body("robot/link_el0").id]
        elbow = arm_profile(tcp_ahead - cfg.wrist_to_tcp_m - cfg.shoulder_forward_m, 0.05, cfg)
        assert elbow is not None
        assert cfg.shoulder_forward_m + elbow[0] == pytest.approx(elbow_sim[0], abs=0.01)
        assert elbow[1] == pytest.approx(elbow_sim[2] + body_z, abs=0.01)
    assert arm_profile(0.9, 0.05, cfg) is None  # beyond the stretched arm


def test_the_arm_is_lowest_when_stretched() -> None:
    cfg = UnderTableConfig()
    # At a plane 0.3 m behind the TCP, a stretched arm passes lower than a bent one.
    stretched = arm_height_at(0.82, 1.12, 0.05, cfg)
    bent = arm_height_at(0.67, 0.97, 0.05, cfg)
    assert stretched is not None and bent is not None
    assert stretched < bent
    assert arm_height_at(1.0, 1.12, 0.05, cfg) == pytest.approx(0.05)  # the level hand


def test_the_reach_grows_with_the_gap_and_shrinks_with_the_turn() -> None:
    cfg = UnderTableConfig()

    def deepest(gap: float, turn: float = 0.0) -> float:
        best = 0.0
        for tcp_ahead in cfg.tcp_ahead_m:
            for depth in np.arange(0.0, 0.7, 0.01):
                clearance = reach_clearance(float(depth), gap, tcp_ahead, 0.05, cfg, turn)
                if clearance is not None and clearance >= 0.0:
                    best = max(best, float(depth))
        return best

    assert deepest(0.15) < deepest(0.23) < deepest(0.30)
    assert 0.32 <= deepest(0.23) <= 0.42  # docs/skills.md: 0.36 m (0.39 with the pads)
    assert deepest(0.23, 0.7) < deepest(0.23)


def test_the_hand_turns_no_more_than_the_fingers_need() -> None:
    toy = toy_footprint(yaw=0.72)
    heading = np.array([1.0, 0.0])
    assert width_across(toy, heading) > 0.15  # straight in, the corners are wider than the fingers
    ((turn, width), *_) = approaches(toy, heading, 0.8, 0.13)
    assert width <= 0.13
    assert 0.2 < abs(turn) < 0.72  # turned, but less than square to its faces


def test_the_side_nearest_the_object_is_chosen() -> None:
    table = underside(table_points(center=(2.0, 2.0)))
    assert table is not None
    plan = plan_under_reach(table, toy_footprint(center=(1.85, 2.1)), max_width_m=0.13)
    assert plan.reaches
    best = plan.reaches[0]
    assert best.depth_m == pytest.approx(0.2, abs=0.02)  # from the west side (x = 1.65)
    assert math.cos(best.grasp.yaw) > 0.99  # facing east, into the table
    assert best.start.x <= best.grasp.x < 1.65 - 0.55  # the body stays outside


def test_a_gap_lower_than_the_object_is_refused_naming_it() -> None:
    table = underside(table_points(apron_bottom=0.10))
    assert table is not None
    plan = plan_under_reach(table, toy_footprint(), max_width_m=0.13)
    assert not plan.reaches
    assert all("gap under it is 0.10 m" in reason for reason in plan.refused)


def test_too_deep_for_the_arm_is_refused_naming_the_reach() -> None:
    table = underside(table_points(size=(1.2, 1.4)))
    assert table is not None
    plan = plan_under_reach(table, toy_footprint(), max_width_m=0.13)
    assert not plan.reaches
    assert any("beyond the level arm's reach" in reason for reason in plan.refused)


class SittingRobot(ScriptedRobot):
    """A scripted robot that records sitting, standing and every arm target."""

    def __init__(self) -> None:
        super().__init__()
        self.arm_targets: list[np.ndarray] = []

    def sit(self) -> MotionResult:
        self.commands.append("sit")
        return super().sit()

    def stand(self) -> MotionResult:
        self.commands.append("stand")
        return super().stand()

    def move_arm(self, world_T_gripper: np.ndarray, timeout_s: float = 10.0) -> MotionResult:
        self.arm_targets.append(np.asarray(world_T_gripper, dtype=float))
        return super().move_arm(world_T_gripper, timeout_s)


def test_collect_sits_reaches_in_low_and_stands_to_carry() -> None:
    from curiousbot.graph.node import ObjectNode
    from curiousbot.skills.collect import CollectProgram

    from .test_collect import graph_with

    graph = graph_with(
        ObjectNode(id=1, label="toy", points=block_points((2.0, 2.1), (0.12, 0.1), 0.12)),
        ObjectNode(id=2, label="table", points=table_points((2.0, 2.0))),
        ObjectNode(id=3, label="blanket", points=flat_points((0.5, 3.5), (0.8, 0.6))),
    )
    robot = SittingRobot()
    robot.base = SE2Pose(0.3, 2.0, 0.0)
    notified: list[tuple[Skill, object, int]] = []
    context = dataclasses.replace(
        scripted_context(graph, robot),
        notify_action=lambda skill, node: notified.append((skill, node, len(robot.commands))),
    )
    result = CollectProgram().run(context, 1)
    commands = robot.commands
    assert "sit" in commands and "stand" in commands
    assert commands.index("sit") < commands.index("close_gripper") < commands.index("stand")
    # Perception hears of the carry once the toy is in the hand, before the looks at the
    # blanket: the toy seen there is this node moved, not a second toy.
    assert [(skill, node) for skill, node, _ in notified] == [(Skill.COLLECT, 1)]
    assert notified[0][2] > commands.index("close_gripper")
    assert result.measures["gap_m"] == pytest.approx(0.22, abs=0.01)
    # Every hand target under the table (inside its footprint) is level and low.
    under = [
        pose for pose in robot.arm_targets if 1.65 < pose[0, 3] < 2.35 and 1.5 < pose[1, 3] < 2.5
    ]
    assert under
    for pose in under:
        assert pose[2, 3] <= 0.22 - 0.1
        assert abs(pose[2, 2]) < 1e-6  # the approach horizontal


@pytest.mark.sim
def test_collect_takes_the_toy_from_under_the_coffee_table() -> None:
    """From pixels to physics in a small room: the toy under the middle of a coffee table
    (0.22 m gap) ends on the blanket, and no robot part but the hand touched the table."""
    from curiousbot.agent import SurveyConfig
    from curiousbot.skills.collect import CollectProgram
    from curiousbot.skills.sit import SitProgram

    from .harness import skill_bench
    from .test_collect import assert_toy_on_blanket

    with skill_bench(
        "tests/skills/scenes/grasp_collect_under_test.yaml",
        seed=0,
        width=320,
        height=240,
        survey=SurveyConfig(headings=5, step_rad=0.5),
        navigator="path",
    ) as bench:
        (table,) = bench.nodes("table")
        if not bench.nodes("toy"):
            bench.explorer.constructor.notify_action("sit", table.id)
            SitProgram().run(bench.context, table.id)
        truth = bench.world.body_pose("toy")[:2, 3]
        toy = min(
            bench.nodes("toy"),
            key=lambda n: float(np.linalg.norm(np.mean(n.points[:, :2], axis=0) - truth)),
        )
        bench.explorer.constructor.notify_action("collect", toy.id)
        result = CollectProgram().run(bench.context, toy.id)
        assert result.success, result.message
        assert result.measures["gap_m"] == pytest.approx(0.22, abs=0.02)
        assert_toy_on_blanket(bench)


def test_an_object_seen_up_to_the_gap_is_taken_as_tall_as_the_gap() -> None:
    # Caged under a 0.10 m gap, a toy shows only its lower 0.09 m: it may go on behind.
    table = underside(table_points(apron_bottom=0.10))
    assert table is not None
    plan = plan_under_reach(table, toy_footprint(height=0.09), max_width_m=0.13)
    assert not plan.reaches
    assert all("or more" in reason for reason in plan.refused if "gap" in reason)


def test_the_cluster_nearest_the_object_leaves_its_neighbour_out() -> None:
    from curiousbot.skills.collect_under import nearest_cluster

    toy = block_points((2.0, 2.0), (0.12, 0.1), 0.12)
    ball = block_points((2.15, 2.0), (0.08, 0.08), 0.08)  # 0.05 m beside it
    kept = nearest_cluster(np.concatenate([toy, ball]), (2.0, 2.0))
    assert len(kept) == len(toy)
