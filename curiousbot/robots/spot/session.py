"""`SpotSession`: connect, authenticate, sync clocks, lease, E-stop, power; and shut down.

The order is the one every Spot program follows: robot id (is anyone there, is the TLS
right), authenticate, time sync (commands carry robot-clock end times), arm present,
E-stop released, acquire the body lease and keep it alive, motors on, stand. `shutdown`
undoes it on every exit path: stop, sit, power off, return the lease; each step is tried
even if the one before failed, and a second call does nothing.

Credentials pass straight to the SDK's `authenticate` and are kept nowhere else; nothing
here logs them.
"""

from __future__ import annotations

import logging
import threading
import time
from pathlib import Path

import bosdyn.client
import bosdyn.client.robot_command
from bosdyn.api import estop_pb2
from bosdyn.client.estop import EstopClient
from bosdyn.client.image import ImageClient
from bosdyn.client.lease import LeaseClient, LeaseKeepAlive
from bosdyn.client.robot import Robot as BosdynRobot
from bosdyn.client.robot_command import RobotCommandBuilder, RobotCommandClient
from bosdyn.client.robot_id import RobotIdClient
from bosdyn.client.robot_state import RobotStateClient

from curiousbot.robots.spot.config import SpotConfig
from curiousbot.robots.spot.errors import (
    SpotConnectionError,
    SpotError,
    SpotEstopError,
    SpotNoArmError,
    translate,
)

log = logging.getLogger(__name__)
POLL_HZ = 10.0  # feedback polling of the SDK's blocking helpers (their default is 1 Hz)


class SpotSession:
    """An open, powered, standing connection to one Spot (see the module docstring)."""

    def __init__(self, robot: BosdynRobot, config: SpotConfig, address: str) -> None:
        self.robot = robot
        self.config = config
        self.address = address
        self.command_client: RobotCommandClient = robot.ensure_client(
            RobotCommandClient.default_service_name
        )
        self.state_client: RobotStateClient = robot.ensure_client(
            RobotStateClient.default_service_name
        )
        self.image_client: ImageClient = robot.ensure_client(ImageClient.default_service_name)
        self.lease_client: LeaseClient = robot.ensure_client(LeaseClient.default_service_name)
        self._keepalive: LeaseKeepAlive | None = None
        self._closed = False
        self._lock = threading.Lock()
        self.started_local_s = time.time()

    # -- opening ---------------------------------------------------------------------------
    @classmethod
    def open(
        cls,
        hostname: str,
        port: int | None,
        ca_file: Path | None,
        username: str,
        password: str,
        config: SpotConfig,
    ) -> SpotSession:
        address = hostname if port is None else f"{hostname}:{port}"
        if ca_file is not None and not Path(ca_file).is_file():
            raise SpotConnectionError(f"CA file {str(ca_file)!r} does not exist")
        try:
            sdk = bosdyn.client.create_standard_sdk(
                config.client_name,
                cert_resource_glob=None if ca_file is None else str(ca_file),
            )
            robot = sdk.create_robot(hostname)
        except Exception as exc:
            raise SpotConnectionError(f"cannot set up the SDK for {address}: {exc}") from None
        if port is not None:
            robot.update_secure_channel_port(port)
        step = f"connecting to {address}"
        try:
            robot.ensure_client(RobotIdClient.default_service_name).get_id(
                timeout=config.rpc_timeout_s
            )
            step = f"authenticating on {address}"
            robot.authenticate(username, password, timeout=config.rpc_timeout_s)
            step = f"syncing clocks with {address}"
            robot.time_sync.wait_for_sync(timeout_sec=config.time_sync_timeout_s)
        except Exception as exc:
            robot.shutdown()
            raise translate(exc, step) from None
        session = cls(robot, config, address)
        try:
            session._bring_up()
        except BaseException:
            session.shutdown()
            raise
        return session

    def _bring_up(self) -> None:
        robot, config = self.robot, self.config
        step = "reading the robot state"
        try:
            if not robot.has_arm(timeout=config.rpc_timeout_s):
                raise SpotNoArmError(
                    f"{self.address} reports no arm (no manipulator_state); curiousbot needs "
                    "Spot with the arm"
                )
            step = "listing the image sources"
            self.check_cameras()
            step = "checking the E-stop"
            self.check_estop()
            step = "acquiring the body lease"
            self.lease_client.acquire()
            self._keepalive = LeaseKeepAlive(
                self.lease_client, must_acquire=False, return_at_exit=True
            )
            step = "powering on the motors"
            robot.power_on(timeout_sec=config.power_timeout_s, update_frequency=POLL_HZ)
            step = "standing up"
            bosdyn.client.robot_command.blocking_stand(
                self.command_client, timeout_sec=config.body_timeout_s, update_frequency=POLL_HZ
            )
        except SpotError:
            raise
        except Exception as exc:
            raise translate(exc, step) from None
        log.info("connected to Spot at %s: lease held, motors on, standing", self.address)

    def check_cameras(self) -> None:
        """`SpotError` listing the robot's sources if a configured camera source is missing."""
        wanted = {
            name
            for camera in self.config.cameras.values()
            if camera.source == "image_service"
            for name in (camera.color_source, camera.depth_source)
        }
        if not wanted:
            return
        sources = self.image_client.list_image_sources(timeout=self.config.rpc_timeout_s)
        available = sorted(source.name for source in sources)
        missing = sorted(wanted - set(available))
        if missing:
            raise SpotError(
                f"{self.address} has no image source {', '.join(missing)}; it has: "
                f"{', '.join(available)} (set SpotConfig.cameras, see docs/spot.md)"
            )

    def check_estop(self) -> None:
        """`SpotEstopError` naming the engaged endpoint, if the E-stop stops the robot."""
        client: EstopClient = self.robot.ensure_client(EstopClient.default_service_name)
        status = client.get_status(timeout=self.config.rpc_timeout_s)
        if status.stop_level != estop_pb2.ESTOP_LEVEL_NONE:
            details = status.stop_level_details or "no released E-stop endpoint"
            raise SpotEstopError(
                f"the E-stop of {self.address} is engaged ({details}); release it from the "
                "tablet or your E-stop client, then retry"
            )

    # -- clocks ------------------------------------------------------------------------------
    def robot_seconds_to_local(self, robot_s: float) -> float:
        """A robot-clock time in local seconds (time sync's skew removed)."""
        skew = self.robot.time_sync.endpoint.clock_skew
        skew_s = 0.0 if skew is None else skew.seconds + skew.nanos * 1e-9
        return robot_s - skew_s

    # -- closing ---------------------------------------------------------------------------
    @property
    def closed(self) -> bool:
        return self._closed

    def shutdown(self) -> None:
        """Stop, sit, power off, return the lease; best effort, safe to call twice."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
        steps = (
            ("stop", self._stop),
            ("sit", self._sit),
            ("power off", self._power_off),
            ("return the lease", self._return_lease),
        )
        for name, step in steps:
            try:
                step()
            except Exception as exc:
                log.warning("shutdown of %s: %s failed: %s", self.address, name, exc)
        try:
            self.robot.time_sync.stop()
            self.robot.shutdown()
        except Exception as exc:
            log.debug("closing the SDK robot: %s", exc)
        log.info("Spot at %s: stopped, sat down, powered off, lease returned", self.address)

    def _holding_lease(self) -> bool:
        return self._keepalive is not None

    def _stop(self) -> None:
        if self._holding_lease():
            self.command_client.robot_command(
                RobotCommandBuilder.stop_command(), timeout=self.config.rpc_timeout_s
            )

    def _sit(self) -> None:
        if self._holding_lease() and self.robot.is_powered_on(timeout=self.config.rpc_timeout_s):
            bosdyn.client.robot_command.blocking_sit(
                self.command_client,
                timeout_sec=self.config.body_timeout_s,
                update_frequency=POLL_HZ,
            )

    def _power_off(self) -> None:
        if self._holding_lease() and self.robot.is_powered_on(timeout=self.config.rpc_timeout_s):
            self.robot.power_off(
                cut_immediately=False,
                timeout_sec=self.config.power_timeout_s,
                update_frequency=POLL_HZ,
            )

    def _return_lease(self) -> None:
        if self._keepalive is not None:
            keepalive, self._keepalive = self._keepalive, None
            keepalive.shutdown()  # returns the lease (return_at_exit)
