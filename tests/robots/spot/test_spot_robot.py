"""`SpotRobot` against the emulator: the Robot contract, frames, errors and safe shutdown."""

from __future__ import annotations

import math

import numpy as np
import pytest

from .conftest import PASSWORD, USERNAME, emulator_config, sdk_robot

pytestmark = pytest.mark.sim


def _connect(emulator, **kwargs):
    from curiousbot.robots.spot import connect

    settings = {"username": USERNAME, "password": PASSWORD}
    settings.update(kwargs)
    return connect("127.0.0.1", emulator.port, emulator.ca_file, **settings)


def test_spot_robot_passes_check_robot(emulator):
    from curiousbot.robots.check import check_robot

    with _connect(emulator) as robot:
        ran = check_robot(robot)
    assert {"observe", "move_base", "move_arm", "gripper", "sit_stand", "stow_arm"} <= set(ran)


def test_frames_over_grpc_match_the_simulator(emulator):
    """The same camera pose, intrinsics and depth (to the millimetre) as the sim robot's."""
    with _connect(emulator, config=_raw_color()) as robot:
        frame = robot.observe("front")
        sim = emulator.spot.worker.call(lambda sim_robot: sim_robot.observe("front"))
    assert frame.intrinsics == sim.intrinsics
    np.testing.assert_allclose(frame.world_T_camera_odom, sim.world_T_camera_odom, atol=1e-6)
    np.testing.assert_array_equal(frame.rgb, sim.rgb)
    assert np.max(np.abs(frame.depth_m - sim.depth_m)) <= 0.0005 + 1e-6
    assert frame.camera == "front" and frame.t >= 0.0


def _raw_color():
    from curiousbot.robots.spot import SpotConfig

    return SpotConfig(color_format="raw")


def test_move_base_arrives_within_5_cm_and_the_session_shuts_down_safely(emulator):
    from curiousbot.robots.base import SE2Pose

    with _connect(emulator) as robot:
        start = robot.odometry()
        goal = SE2Pose(start.x + 0.3, start.y - 0.2, start.yaw + 0.4)
        result = robot.move_base(goal)
        here = robot.odometry()
        assert result.success, result.message
        assert math.hypot(here.x - goal.x, here.y - goal.y) < 0.05
        assert result.position_error_m < 0.05
        back = robot.move_base(start)
        assert back.success, back.message
    assert not emulator.spot.motors_on()
    assert emulator.spot.lease.holder() == ""
    assert emulator.spot.worker.call(lambda sim: sim.body_height_m) < -0.2  # sat down


def test_ctrl_c_inside_the_block_still_sits_powers_off_and_returns_the_lease(emulator):
    with pytest.raises(KeyboardInterrupt), _connect(emulator) as robot:
        assert emulator.spot.motors_on()
        raise KeyboardInterrupt
    assert robot.session.closed
    assert not emulator.spot.motors_on()
    assert emulator.spot.lease.holder() == ""


def test_wrong_password_is_a_clear_error(emulator):
    from curiousbot.robots.spot import SpotAuthError

    with pytest.raises(SpotAuthError, match="refused the credentials"):
        _connect(emulator, password="wrong")


def test_an_unreachable_robot_is_a_clear_error(emulator):
    import socket

    from curiousbot.robots.spot import SpotConfig, SpotConnectionError, connect

    with socket.socket() as probe:  # a port nobody listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    with pytest.raises(SpotConnectionError, match="did not answer"):
        connect(
            "127.0.0.1",
            port,
            emulator.ca_file,
            USERNAME,
            PASSWORD,
            config=SpotConfig(rpc_timeout_s=2.0),
        )


def test_a_missing_ca_file_is_a_clear_error(tmp_path, emulator):
    from curiousbot.robots.spot import SpotConnectionError, connect

    with pytest.raises(SpotConnectionError, match="does not exist"):
        connect("127.0.0.1", emulator.port, tmp_path / "nope.pem", USERNAME, PASSWORD)


def test_a_lease_held_by_someone_else_is_a_clear_error(emulator):
    from bosdyn.client.lease import LeaseClient

    from curiousbot.robots.spot import SpotLeaseError

    other = sdk_robot(emulator, "tablet")
    other.authenticate(USERNAME, PASSWORD)
    leases = other.ensure_client(LeaseClient.default_service_name)
    lease = leases.acquire()
    try:
        with pytest.raises(SpotLeaseError, match="tablet"):
            _connect(emulator)
    finally:
        leases.return_lease(lease)


def test_losing_the_lease_mid_run_raises_and_names_the_new_holder(emulator):
    from bosdyn.client.lease import LeaseClient

    from curiousbot.robots.spot import SpotLeaseError

    with _connect(emulator) as robot:
        other = sdk_robot(emulator, "intruder")
        other.authenticate(USERNAME, PASSWORD)
        taken = other.ensure_client(LeaseClient.default_service_name).take()
        with pytest.raises(SpotLeaseError, match="intruder"):
            robot.sit()
    other.ensure_client(LeaseClient.default_service_name).return_lease(taken)
    emulator.spot.cut_power("test cleanup")


def test_an_engaged_estop_is_a_clear_error(emulator):
    from bosdyn.client.estop import EstopClient, EstopEndpoint

    from curiousbot.robots.spot import SpotEstopError

    other = sdk_robot(emulator, "estop-holder")
    other.authenticate(USERNAME, PASSWORD)
    endpoint = EstopEndpoint(
        other.ensure_client(EstopClient.default_service_name), "operator-estop", 9.0
    )
    endpoint.force_simple_setup()  # checked in at CUT
    try:
        with pytest.raises(SpotEstopError, match="operator-estop"):
            _connect(emulator)
    finally:
        endpoint.allow()
        endpoint.deregister()
    assert emulator.spot.lease.holder() == ""  # the failed connect gave the lease back


def test_a_robot_without_an_arm_is_a_clear_error(tmp_path):
    from curiousbot.robots.spot import SpotNoArmError, connect
    from curiousbot.robots.spot_emulator import SpotEmulator

    with SpotEmulator(emulator_config(arm=False), tmp_path / "ca.pem") as armless:
        with pytest.raises(SpotNoArmError, match="no arm"):
            connect("127.0.0.1", armless.port, armless.ca_file, USERNAME, PASSWORD)
        assert armless.spot.lease.holder() == ""


def test_unknown_camera_is_refused_with_the_valid_names(emulator):
    from curiousbot.errors import RobotError

    with _connect(emulator) as robot, pytest.raises(RobotError, match="valid: front, hand"):
        robot.observe("rear")


def test_a_realsense_camera_without_pyrealsense2_is_a_clear_error(emulator):
    pytest.importorskip("bosdyn.client")
    try:
        import pyrealsense2  # noqa: F401

        pytest.skip("pyrealsense2 is installed")
    except ImportError:
        pass
    from curiousbot.errors import MissingDependencyError
    from curiousbot.robots.spot import SpotCamera, SpotConfig

    config = SpotConfig(
        cameras={"front": SpotCamera(source="realsense", body_T_camera=tuple(np.eye(4).ravel()))}
    )
    with (
        _connect(emulator, config=config) as robot,
        pytest.raises(MissingDependencyError, match="pip install pyrealsense2"),
    ):
        robot.observe("front")


def _truth(frame):
    return frame.truth if getattr(frame, "truth", None) is not None else frame


def test_emulator_frames_carry_the_sims_segmentation_for_the_sim_detector(emulator):
    from curiousbot.robots.spot_emulator.truth import connect_to_emulator

    try:  # where the simulated detector lives moved with the Frame.truth rewiring
        from curiousbot.robots.sim.detector import SimDetector, SimDetectorConfig
    except ImportError:
        from curiousbot.perception import SimDetector, SimDetectorConfig

    with connect_to_emulator(emulator.port, emulator.ca_file, USERNAME, PASSWORD) as robot:
        frame = robot.observe("front")
        sim = emulator.spot.worker.call(lambda sim_robot: sim_robot.observe("front"))
    truth, sim_truth = _truth(frame), _truth(sim)  # on Frame itself, or on Frame.truth
    np.testing.assert_array_equal(truth.segmentation, sim_truth.segmentation)
    assert dict(truth.segment_labels) == dict(sim_truth.segment_labels)
    labels = {d.label for d in SimDetector(SimDetectorConfig(noise=False)).detect(frame.rgb, frame)}
    assert "toy" in labels


def test_a_camera_source_the_robot_lacks_is_named_at_connect(emulator):
    from curiousbot.robots.spot import SpotCamera, SpotConfig, SpotError

    config = SpotConfig(
        cameras={"front": SpotCamera(color_source="frontleft_fisheye_image", depth_source="x")}
    )
    with pytest.raises(SpotError, match="no image source frontleft_fisheye_image, x; it has"):
        _connect(emulator, config=config)
    assert emulator.spot.lease.holder() == ""


def test_sigterm_inside_the_block_shuts_down_like_ctrl_c(emulator):
    import os
    import signal

    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(KeyboardInterrupt), _connect(emulator):
        os.kill(os.getpid(), signal.SIGTERM)
    assert not emulator.spot.motors_on()
    assert emulator.spot.lease.holder() == ""
    assert signal.getsignal(signal.SIGTERM) is before  # the handler is put back
