"""SimRobot through the Robot protocol, with physics: base, body, arm, gripper, cameras."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curiousbot.errors import RobotError
from curiousbot.robots.base import SE2Pose

from .helpers import SCENES, approach_pose, noiseless_robot, rotate_about_z

pytestmark = pytest.mark.sim


def _open_door(world, miss: bool) -> tuple[bool, float]:
    """Stand in front of the cabinet, grasp its handle (or 12 cm above it), pull along the
    door's arc. Returns (holding after closing, final hinge angle)."""
    robot = noiseless_robot(world)
    assert robot.move_base(SE2Pose(2.3, 1.6, 0.0)).success
    handle = world.body_pose("cabinet/door/handle")
    hinge_axis = world.body_pose("cabinet/door")[:3, 3]
    bar = (handle @ np.array([0.035, 0.0, 0.0, 1.0]))[:3]  # the bar stands off the door
    if miss:
        bar = bar + np.array([0.0, 0.0, 0.12])
    grasp = approach_pose(bar, -handle[:3, 0], np.array([0.0, 1.0, 0.0]))
    pre = grasp.copy()
    pre[:3, 3] -= 0.12 * grasp[:3, 2]
    assert robot.ready_arm().success
    robot.open_gripper()
    assert robot.move_arm(pre).success
    assert robot.move_arm(grasp).success
    holding = robot.close_gripper().holding
    # The hinge turns about -z: opening by theta turns the handle by -theta about +z.
    for k in range(1, 13):
        robot.move_arm(rotate_about_z(grasp, hinge_axis, -0.1 * k))
    robot.open_gripper()
    hinge = world.model.joint("cabinet/door/hinge").qposadr[0]
    return holding, float(world.data.qpos[hinge])


def test_door_opens_when_gripper_grasps_handle_and_pulls_along_arc(cabinet_world):
    holding, angle = _open_door(cabinet_world, miss=False)
    assert holding
    assert angle > 1.0  # rad, of a 1.2 rad pull


def test_door_stays_shut_when_gripper_misses_handle(cabinet_world):
    holding, angle = _open_door(cabinet_world, miss=True)
    assert not holding
    assert abs(angle) < 0.02


def test_move_base_reaches_goal_and_turns(cabinet_world):
    robot = noiseless_robot(cabinet_world)
    result = robot.move_base(SE2Pose(2.0, 1.2, 0.6))
    assert result.success, result.message
    true = robot.true_base_pose()
    assert math.hypot(true.x - 2.0, true.y - 1.2) < 0.03
    assert abs(true.yaw - 0.6) < 0.04
    assert result.duration_s > 1.0  # 1.1 m at 0.5 m/s takes time: it is driven, not teleported


def test_move_base_into_a_wall_fails_and_stops(cabinet_world):
    robot = noiseless_robot(cabinet_world)
    result = robot.move_base(SE2Pose(5.0, 1.75, 0.0), timeout_s=8.0)  # wall at x = 4
    assert not result.success
    assert robot.true_base_pose().x < 3.8  # physics stopped it


def test_sit_lowers_front_camera_and_stand_restores_it(cabinet_world):
    robot = noiseless_robot(cabinet_world)
    z_stand = robot.observe().truth.world_T_camera_true[2, 3]
    assert robot.sit().success
    z_sit = robot.observe().truth.world_T_camera_true[2, 3]
    assert robot.stand().success
    z_again = robot.observe().truth.world_T_camera_true[2, 3]
    assert z_stand - z_sit == pytest.approx(0.30, abs=0.02)
    assert z_again == pytest.approx(z_stand, abs=0.01)


def test_unreachable_arm_pose_fails_without_moving(cabinet_world):
    robot = noiseless_robot(cabinet_world)
    before = robot.gripper_pose()
    far = before.copy()
    far[:3, 3] += [2.5, 0.0, 0.0]
    result = robot.move_arm(far)
    assert not result.success and "unreachable" in result.message
    assert np.allclose(robot.gripper_pose()[:3, 3], before[:3, 3], atol=0.01)


def test_arm_reaches_pose_with_orientation(cabinet_world):
    robot = noiseless_robot(cabinet_world)
    base = robot.odometry()
    target = approach_pose(
        np.array([base.x + 0.9, base.y + 0.15, 0.35]),
        np.array([0.3, 0.0, -1.0]),
        np.array([0.0, 1.0, 0.0]),
    )
    result = robot.move_arm(target)
    assert result.success, result.message
    reached = robot.gripper_pose()
    assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) < 0.02
    assert np.allclose(reached[:3, 2], target[:3, 2], atol=0.05)


def test_observe_fills_sim_fields(cabinet_world):
    robot = noiseless_robot(cabinet_world)
    frame = robot.observe()
    assert frame.rgb.shape == (120, 160, 3)
    assert frame.truth.segmentation is not None and frame.truth.segmentation.shape == (120, 160)
    visible = {frame.truth.segment_labels[i] for i in np.unique(frame.truth.segmentation) if i >= 0}
    assert {"door", "handle"} <= visible  # the door hides the carcass seen head-on
    assert "cabinet" in frame.truth.segment_labels.values()
    assert np.allclose(frame.truth.world_T_camera_true, cabinet_world.camera_pose("robot/front"))
    # Noiseless odometry: the odometry camera pose is the true one.
    assert np.allclose(frame.world_T_camera_odom, frame.truth.world_T_camera_true, atol=1e-9)
    hand = robot.observe("hand")
    assert hand.camera == "hand" and hand.depth_m.shape == (120, 160)


def test_bad_commands_raise_robot_error(cabinet_world):
    robot = noiseless_robot(cabinet_world)
    with pytest.raises(RobotError, match="valid: front, hand"):
        robot.observe("rear")
    with pytest.raises(RobotError, match="finite"):
        robot.move_base(SE2Pose(float("nan"), 0.0, 0.0))
    with pytest.raises(RobotError, match="4x4"):
        robot.move_arm(np.eye(3))


def test_a_non_finite_gripper_pose_is_named_as_such(cabinet_world):
    """The shape is right, the values are not: the error says so (it said "got shape (4, 4)")."""
    robot = noiseless_robot(cabinet_world)
    pose = np.eye(4)
    pose[0, 3] = np.nan
    with pytest.raises(RobotError, match="gripper pose must be a finite 4x4 matrix, got non-fin"):
        robot.move_arm(pose)


def test_odometry_drift_is_seeded_and_grows_only_with_motion(cabinet_world):
    from curiousbot.robots.sim import SimRobot, SimRobotConfig
    from curiousbot.sim import load_scene
    from curiousbot.sim.world import SimWorld

    def drive(seed: int) -> tuple[SE2Pose, SE2Pose, SE2Pose]:
        world = SimWorld.from_scene(load_scene(SCENES / "door.yaml", seed=0))
        robot = SimRobot(world, SimRobotConfig(width=32, height=24), np.random.default_rng(seed))
        start = robot.true_base_pose()
        assert robot.odometry() == start  # the robot starts knowing its pose
        robot.sit()  # standing still (the body moves, the base does not): no drift
        still = robot.odometry()
        assert math.hypot(still.x - start.x, still.y - start.y) < 1e-3
        robot.move_base(SE2Pose(2.5, 1.75, 0.0))
        robot.move_base(SE2Pose(1.2, 1.75, 0.0))
        return still, robot.odometry(), robot.true_base_pose()

    _, odom_a, true_a = drive(seed=1)
    _, odom_b, _ = drive(seed=1)
    _, odom_c, _ = drive(seed=2)
    assert odom_a == odom_b  # same seed, same drift
    assert odom_a != odom_c
    # The robot believes it reached the goal; the truth is off by the drift (2.6 m driven).
    assert math.hypot(odom_a.x - 1.2, odom_a.y - 1.75) < 0.03
    error = math.hypot(true_a.x - odom_a.x, true_a.y - odom_a.y)
    assert 1e-4 < error < 0.15


@pytest.mark.parametrize("lateral_m", [0.0, 0.29])  # centered between the legs, in line
def test_driving_into_a_box_pushes_it(lateral_m):
    from curiousbot.sim import load_scene
    from curiousbot.sim.world import SimWorld, WorldConfig

    scene = load_scene(SCENES / "box.yaml", seed=0)
    with SimWorld.from_scene(scene) as world:  # leg collisions are on by default
        robot = noiseless_robot(world, width=32, height=24)
        before = world.body_pose("box")[:3, 3].copy()
        assert robot.move_base(SE2Pose(1.0, 1.5 + lateral_m, 0.0)).success
        result = robot.move_base(SE2Pose(2.4, 1.5 + lateral_m, 0.0))
        pushed = world.body_pose("box")[0, 3] - before[0]
        # the box (0.22 m tall, under the body) was pushed ahead: a 0.6 kg box slides
        assert result.success and pushed > 0.3
    config = WorldConfig(leg_collisions=False)
    with SimWorld.from_scene(scene, config) as world:  # the switch: straddles the box
        robot = noiseless_robot(world, width=32, height=24)
        before = world.body_pose("box")[:3, 3].copy()
        assert robot.move_base(SE2Pose(2.4, 1.5 + lateral_m, 0.0)).success
        assert np.linalg.norm(world.body_pose("box")[:2, 3] - before[:2]) < 0.05
