"""The stock bosdyn-client drives the emulator as a Spot owner's script would.

Nothing here is emulator-specific on the client side: `create_standard_sdk` with the CA
file, `update_secure_channel_port`, then the SDK's own clients and blocking helpers.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from .conftest import PASSWORD, USERNAME, sdk_robot

pytestmark = pytest.mark.sim


def _ready(robot):
    robot.authenticate(USERNAME, PASSWORD)
    robot.time_sync.wait_for_sync(timeout_sec=5)
    return robot


def _true_base(emulator):
    pose = emulator.spot.worker.call(lambda sim: sim.true_base_pose())
    return np.array([pose.x, pose.y, pose.yaw])


def test_wrong_credentials_are_refused(emulator):
    from bosdyn.client.auth import InvalidLoginError

    robot = sdk_robot(emulator)
    with pytest.raises(InvalidLoginError):
        robot.authenticate(USERNAME, "not-the-password")
    with pytest.raises(InvalidLoginError):
        robot.authenticate("somebody", PASSWORD)


def test_calls_without_a_token_are_refused(emulator):
    from bosdyn.client.exceptions import UnauthenticatedError
    from bosdyn.client.robot_state import RobotStateClient

    robot = sdk_robot(emulator)
    robot.sync_with_services_list([])  # nothing cached: the call goes out without a token
    assert robot.get_id().serial_number == emulator.config.serial_number  # open to all
    with pytest.raises(UnauthenticatedError):
        robot.ensure_client(RobotStateClient.default_service_name).get_robot_state()


def test_owner_script_stands_walks_grasps_sits_and_gets_images(emulator):
    from bosdyn.api import image_pb2
    from bosdyn.client.frame_helpers import (
        BODY_FRAME_NAME,
        ODOM_FRAME_NAME,
        get_a_tform_b,
        get_odom_tform_body,
    )
    from bosdyn.client.image import ImageClient, build_image_request
    from bosdyn.client.lease import LeaseClient, LeaseKeepAlive
    from bosdyn.client.robot_command import (
        RobotCommandBuilder,
        RobotCommandClient,
        block_for_trajectory_cmd,
        block_until_arm_arrives,
        blocking_sit,
        blocking_stand,
    )
    from bosdyn.client.robot_state import RobotStateClient

    from curiousbot.robots.spot.frames import hand_T_gripper, proto_from_matrix
    from curiousbot.sim import load_scene

    from ..helpers import approach_pose
    from .conftest import SCENES

    robot = _ready(sdk_robot(emulator))
    assert not robot.is_estopped()
    assert robot.has_arm()
    lease_client = robot.ensure_client(LeaseClient.default_service_name)
    state_client = robot.ensure_client(RobotStateClient.default_service_name)
    with LeaseKeepAlive(lease_client, must_acquire=True, return_at_exit=True):
        robot.power_on(timeout_sec=20)
        assert robot.is_powered_on()
        command_client = robot.ensure_client(RobotCommandClient.default_service_name)
        blocking_stand(command_client, timeout_sec=10)

        # walk 0.4 m forward in odom: arrives within 5 cm, by odometry and by the simulator
        walk = RobotCommandBuilder.synchro_se2_trajectory_point_command(
            1.4, 1.5, 0.0, ODOM_FRAME_NAME
        )
        walk_id = command_client.robot_command(walk, end_time_secs=time.time() + 20)
        assert block_for_trajectory_cmd(command_client, walk_id, timeout_sec=20)
        snapshot = state_client.get_robot_state().kinematic_state.transforms_snapshot
        body = get_odom_tform_body(snapshot)
        assert np.hypot(body.x - 1.4, body.y - 1.5) < 0.05
        assert np.linalg.norm(_true_base(emulator)[:2] - [1.4, 1.5]) < 0.05

        # reach for the toy top-down (its pose from the scene file), close, lift
        toy = load_scene(SCENES / "pick.yaml", seed=0).object("toy")
        toy_z0 = emulator.spot.worker.call(lambda sim: sim.world.body_pose("toy")[2, 3])
        grasp = approach_pose(
            np.array([toy.pose.x, toy.pose.y, 0.6 * toy.size_m[2]]),
            np.array([0.0, 0.0, -1.0]),
            np.array([0.0, 1.0, 0.0]),
        )
        hand = grasp @ np.linalg.inv(hand_T_gripper())
        pre = hand.copy()
        pre[2, 3] += 0.15
        ready = RobotCommandBuilder.arm_ready_command(
            build_on_command=RobotCommandBuilder.claw_gripper_open_command()
        )
        assert block_until_arm_arrives(
            command_client, command_client.robot_command(ready), timeout_sec=15
        )
        for target in (pre, hand):
            move = RobotCommandBuilder.arm_pose_command_from_pose(
                proto_from_matrix(target), ODOM_FRAME_NAME, seconds=2.0
            )
            assert block_until_arm_arrives(
                command_client, command_client.robot_command(move), timeout_sec=15
            )
        close = command_client.robot_command(RobotCommandBuilder.claw_gripper_close_command())
        deadline = time.time() + 10
        claw = None
        while time.time() < deadline:
            feedback = command_client.robot_command_feedback(close).feedback
            claw = feedback.synchronized_feedback.gripper_command_feedback.claw_gripper_feedback
            if claw.status != claw.STATUS_IN_PROGRESS:
                break
            time.sleep(0.05)
        assert claw is not None and claw.status == claw.STATUS_APPLYING_FORCE
        manipulator = state_client.get_robot_state().manipulator_state
        assert manipulator.is_gripper_holding_item
        assert 0.0 < manipulator.gripper_open_percentage < 100.0
        lift = RobotCommandBuilder.arm_pose_command_from_pose(
            proto_from_matrix(pre), ODOM_FRAME_NAME, seconds=2.0
        )
        assert block_until_arm_arrives(
            command_client, command_client.robot_command(lift), timeout_sec=15
        )
        toy_z = emulator.spot.worker.call(lambda sim: sim.world.body_pose("toy")[2, 3])
        assert toy_z - toy_z0 > 0.1  # it came up with the hand

        # images: JPEG colour, uint16 millimetre depth registered to it, camera pose
        image_client = robot.ensure_client(ImageClient.default_service_name)
        names = {source.name for source in image_client.list_image_sources()}
        assert {"hand_color_image", "hand_depth_in_hand_color_frame"} <= names
        color, depth = image_client.get_image(
            [
                build_image_request("frontmount_color_image", quality_percent=80),
                build_image_request(
                    "frontmount_depth_in_color_frame",
                    pixel_format=image_pb2.Image.PIXEL_FORMAT_DEPTH_U16,
                ),
            ]
        )
        assert color.shot.image.format == image_pb2.Image.FORMAT_JPEG
        assert color.shot.image.data[:2] == b"\xff\xd8"  # a JPEG stream
        assert depth.shot.image.pixel_format == image_pb2.Image.PIXEL_FORMAT_DEPTH_U16
        assert depth.source.depth_scale == 1000.0
        millimetres = np.frombuffer(depth.shot.image.data, dtype="<u2").reshape(60, 80)
        assert 300 < np.median(millimetres[millimetres > 0]) < 10_000  # metres x 1000
        intrinsics = color.source.pinhole.intrinsics
        assert intrinsics.focal_length.x > 0 and 0 < intrinsics.principal_point.x < 80
        camera = get_a_tform_b(
            color.shot.transforms_snapshot, BODY_FRAME_NAME, color.shot.frame_name_image_sensor
        )
        assert camera.x > 0.2  # the front camera sits ahead of the body center

        # put the toy down, stow, sit, power off
        command_client.robot_command(RobotCommandBuilder.claw_gripper_open_command())
        stow = command_client.robot_command(RobotCommandBuilder.arm_stow_command())
        assert block_until_arm_arrives(command_client, stow, timeout_sec=15)
        blocking_sit(command_client, timeout_sec=10)
        body_z = get_odom_tform_body(
            state_client.get_robot_state().kinematic_state.transforms_snapshot
        ).z
        assert body_z < 0.35  # sat down from 0.52 m
        robot.power_off(cut_immediately=False, timeout_sec=20)
        assert not robot.is_powered_on()
    assert emulator.spot.lease.holder() == ""  # returned at exit


def test_commands_need_power_and_a_valid_lease(emulator):
    from bosdyn.api import lease_pb2
    from bosdyn.client.exceptions import LeaseUseError
    from bosdyn.client.lease import LeaseClient
    from bosdyn.client.robot_command import (
        NotPoweredOnError,
        RobotCommandBuilder,
        RobotCommandClient,
    )

    robot = _ready(sdk_robot(emulator))
    command_client = robot.ensure_client(RobotCommandClient.default_service_name)
    lease_client = robot.ensure_client(LeaseClient.default_service_name)
    forged = lease_pb2.Lease(resource="body", epoch="not-this-robot", sequence=[1])
    with pytest.raises(LeaseUseError) as refused:
        command_client.robot_command(RobotCommandBuilder.synchro_stand_command(), lease=forged)
    assert refused.value.lease_use_result.status == lease_pb2.LeaseUseResult.STATUS_WRONG_EPOCH
    lease = lease_client.acquire()
    try:
        with pytest.raises(NotPoweredOnError):
            command_client.robot_command(RobotCommandBuilder.synchro_stand_command())
    finally:
        lease_client.return_lease(lease)


def test_a_second_client_taking_the_lease_makes_the_first_ones_commands_fail(emulator):
    from bosdyn.client.exceptions import LeaseUseError
    from bosdyn.client.lease import LeaseClient, LeaseNotOwnedByWallet
    from bosdyn.client.robot_command import RobotCommandBuilder, RobotCommandClient

    first = _ready(sdk_robot(emulator, "first"))
    second = _ready(sdk_robot(emulator, "second"))
    first_leases = first.ensure_client(LeaseClient.default_service_name)
    first_leases.acquire()
    first.power_on(timeout_sec=20)
    first_commands = first.ensure_client(RobotCommandClient.default_service_name)
    first_commands.robot_command(RobotCommandBuilder.synchro_stand_command())

    taken = second.ensure_client(LeaseClient.default_service_name).take()
    assert emulator.spot.lease.holder().startswith("second")
    with pytest.raises(LeaseUseError) as refused:
        first_commands.robot_command(RobotCommandBuilder.synchro_sit_command())
    assert "second" in refused.value.lease_use_result.owner.client_name
    with pytest.raises(LeaseNotOwnedByWallet):  # the first wallet now knows it lost it
        first_commands.robot_command(RobotCommandBuilder.synchro_sit_command())
    second_commands = second.ensure_client(RobotCommandClient.default_service_name)
    assert second_commands.robot_command(RobotCommandBuilder.synchro_sit_command()) > 0
    second.power_off(cut_immediately=True, timeout_sec=20)
    second.ensure_client(LeaseClient.default_service_name).return_lease(taken)


def test_an_engaged_estop_refuses_power_and_cuts_it(emulator):
    from bosdyn.client.estop import EstopClient, EstopEndpoint
    from bosdyn.client.lease import LeaseClient
    from bosdyn.client.power import EstoppedError

    robot = _ready(sdk_robot(emulator))
    estop_client = robot.ensure_client(EstopClient.default_service_name)
    endpoint = EstopEndpoint(estop_client, "test-estop", estop_timeout=9.0)
    endpoint.force_simple_setup()  # registers and checks in at CUT
    leases = robot.ensure_client(LeaseClient.default_service_name)
    lease = leases.acquire()
    try:
        assert robot.is_estopped()
        with pytest.raises(EstoppedError):
            robot.power_on(timeout_sec=5)
        endpoint.allow()
        assert not robot.is_estopped()
        robot.power_on(timeout_sec=5)
        assert robot.is_powered_on()
        endpoint.stop()  # the E-stop cuts the motors at once
        assert not robot.is_powered_on()
        with pytest.raises(EstoppedError):
            robot.power_on(timeout_sec=5)
    finally:
        endpoint.allow()
        endpoint.deregister()
        leases.return_lease(lease)
    assert not robot.is_estopped()


def test_an_estop_endpoint_that_stops_checking_in_cuts_the_motors(emulator):
    from bosdyn.client.estop import EstopClient, EstopEndpoint
    from bosdyn.client.lease import LeaseClient

    robot = _ready(sdk_robot(emulator))
    endpoint = EstopEndpoint(
        robot.ensure_client(EstopClient.default_service_name), "silent", estop_timeout=2.0
    )
    endpoint.force_simple_setup()
    endpoint.allow()
    leases = robot.ensure_client(LeaseClient.default_service_name)
    lease = leases.acquire()
    try:
        robot.power_on(timeout_sec=5, update_frequency=20)
        deadline = time.monotonic() + 10
        while robot.is_powered_on() and time.monotonic() < deadline:
            time.sleep(0.1)  # no check-ins: the endpoint times out
        assert not robot.is_powered_on()
        status = robot.ensure_client(EstopClient.default_service_name).get_status()
        assert "stopped checking in" in status.stop_level_details
    finally:
        endpoint.allow()
        endpoint.deregister()
        leases.return_lease(lease)
