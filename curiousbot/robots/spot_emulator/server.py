"""`SpotEmulator`: the gRPC server a stock `bosdyn-client` program can drive.

It builds the MuJoCo world and sim robot in the simulator thread, makes a CA and a
server certificate, serves every service on one TLS port on 127.0.0.1, and only then
writes the CA certificate to `ca_file` (so a file that exists means "ready"). A client
needs that CA file and the port and nothing else:

    sdk = bosdyn.client.create_standard_sdk("me", cert_resource_glob=CA_FILE)
    robot = sdk.create_robot("127.0.0.1")
    robot.update_secure_channel_port(PORT)
    robot.authenticate(USERNAME, PASSWORD)
"""

from __future__ import annotations

import json
import logging
import os
import signal
import tempfile
import threading
from collections.abc import Callable
from concurrent import futures
from pathlib import Path
from types import FrameType

import grpc
import numpy as np
from bosdyn.api import (
    auth_service_pb2_grpc,
    directory_service_pb2_grpc,
    estop_service_pb2_grpc,
    image_service_pb2_grpc,
    lease_service_pb2_grpc,
    power_service_pb2_grpc,
    robot_command_service_pb2_grpc,
    robot_id_service_pb2_grpc,
    robot_state_service_pb2_grpc,
    time_sync_service_pb2_grpc,
)

from curiousbot.errors import RobotError
from curiousbot.robots.sim import SimRobot
from curiousbot.robots.spot_emulator.auth import Authenticator, AuthServicer, TokenInterceptor
from curiousbot.robots.spot_emulator.certificates import make_server_credentials
from curiousbot.robots.spot_emulator.command_service import RobotCommandServicer
from curiousbot.robots.spot_emulator.config import EmulatorConfig
from curiousbot.robots.spot_emulator.estop import EstopServicer
from curiousbot.robots.spot_emulator.identity import (
    DirectoryServicer,
    RobotIdServicer,
    TimeSyncServicer,
)
from curiousbot.robots.spot_emulator.images import ImageServicer
from curiousbot.robots.spot_emulator.lease import LeaseServicer
from curiousbot.robots.spot_emulator.power import PowerServicer
from curiousbot.robots.spot_emulator.robot import EmulatedSpot
from curiousbot.robots.spot_emulator.sim_worker import SimWorker
from curiousbot.robots.spot_emulator.state import RobotStateServicer
from curiousbot.sim.world import SimWorld

log = logging.getLogger(__name__)
HOST = "127.0.0.1"
MAX_MESSAGE_BYTES = 100 * 1024 * 1024  # the SDK's default limit for images


def _robot_factory(config: EmulatorConfig) -> Callable[[Callable[..., SimWorld]], SimRobot]:
    def build(make_world: Callable[..., SimWorld]) -> SimRobot:
        from curiousbot.sim import load_scene

        world = make_world(load_scene(config.scene, seed=config.seed))
        robot = SimRobot(world, config.robot, np.random.default_rng(config.seed))
        robot.sit()  # a Spot with its motors off rests on the ground
        return robot

    return build


def _write_atomically(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(handle, "wb") as out:
            out.write(data)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


class SpotEmulator:
    """The emulator; use as a context manager or call `start()` and `stop()`."""

    def __init__(self, config: EmulatorConfig, ca_file: Path | None = None) -> None:
        self.config = config
        self.ca_file = ca_file
        self.port = 0
        self.ca_certificate_pem = b""
        self._worker = SimWorker(_robot_factory(config), max_speed=config.max_speed)
        self._server: grpc.Server | None = None
        self.spot: EmulatedSpot | None = None

    def start(self) -> SpotEmulator:
        self._worker.start()
        spot = EmulatedSpot(
            self._worker, self.config.lease_stale_s, self.config.power_on_s, self.config.arm
        )
        self.spot = spot
        authenticator = Authenticator(self.config.username, self.config.password)
        server = grpc.server(
            futures.ThreadPoolExecutor(
                max_workers=self.config.max_workers, thread_name_prefix="spot-emulator-rpc"
            ),
            interceptors=[TokenInterceptor(authenticator)],
            options=[
                ("grpc.max_send_message_length", MAX_MESSAGE_BYTES),
                ("grpc.max_receive_message_length", MAX_MESSAGE_BYTES),
            ],
        )
        cameras = self._worker.call(lambda robot: robot.cameras())
        if not self.config.arm:
            cameras = [c for c in cameras if c != "hand"]
        robot_config = self.config.robot
        add = [
            (auth_service_pb2_grpc.add_AuthServiceServicer_to_server, AuthServicer(authenticator)),
            (
                robot_id_service_pb2_grpc.add_RobotIdServiceServicer_to_server,
                RobotIdServicer(self.config.serial_number, self.config.nickname),
            ),
            (
                directory_service_pb2_grpc.add_DirectoryServiceServicer_to_server,
                DirectoryServicer(),
            ),
            (time_sync_service_pb2_grpc.add_TimeSyncServiceServicer_to_server, TimeSyncServicer()),
            (
                estop_service_pb2_grpc.add_EstopServiceServicer_to_server,
                EstopServicer(spot.estop, spot.motors_on),
            ),
            (lease_service_pb2_grpc.add_LeaseServiceServicer_to_server, LeaseServicer(spot.lease)),
            (power_service_pb2_grpc.add_PowerServiceServicer_to_server, PowerServicer(spot)),
            (
                robot_state_service_pb2_grpc.add_RobotStateServiceServicer_to_server,
                RobotStateServicer(spot),
            ),
            (
                robot_command_service_pb2_grpc.add_RobotCommandServiceServicer_to_server,
                RobotCommandServicer(spot),
            ),
            (
                image_service_pb2_grpc.add_ImageServiceServicer_to_server,
                ImageServicer(
                    self._worker,
                    cameras,
                    robot_config.width,
                    robot_config.height,
                    self.config.image_jpeg_quality,
                    self.config.segmentation_sources,
                ),
            ),
        ]
        for add_to_server, servicer in add:
            add_to_server(servicer, server)
        credentials = make_server_credentials()
        server_credentials = grpc.ssl_server_credentials(
            [(credentials.server_key_pem, credentials.server_certificate_pem)]
        )
        port = server.add_secure_port(f"{HOST}:{self.config.port}", server_credentials)
        if port == 0:
            self._worker.stop()
            raise RobotError(f"cannot listen on {HOST}:{self.config.port} (in use?)")
        server.start()
        self._server, self.port = server, port
        self.ca_certificate_pem = credentials.ca_certificate_pem
        if self.ca_file is not None:
            _write_atomically(self.ca_file, credentials.ca_certificate_pem)
        log.info(
            "Spot emulator serving scene %r on %s:%d (CA in %s)",
            self.config.scene,
            HOST,
            port,
            self.ca_file,
        )
        return self

    def stop(self) -> None:
        if self._server is not None:
            self._server.stop(grace=1.0).wait(5.0)
            self._server = None
        if self.spot is not None:
            self.spot.close()
        self._worker.stop()

    def write_judgement(self, path: Path) -> None:
        """The physics' verdict on the run so far (`curiousbot.eval.judge`), as JSON."""
        from curiousbot.eval.judge import judge

        verdict = self._worker.call(lambda robot: judge(robot).to_dict())
        _write_atomically(path, (json.dumps(verdict, indent=2) + "\n").encode("utf-8"))

    def wait(self, stop: threading.Event) -> None:
        """Serve until `stop` is set."""
        while not stop.wait(0.5):
            pass

    def __enter__(self) -> SpotEmulator:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()


def serve(
    config: EmulatorConfig,
    ca_file: Path,
    on_ready: Callable[[int], None],
    judge_out: Path | None = None,
) -> None:
    """Run the emulator until SIGINT or SIGTERM (the `curiousbot spot-emulator` command).

    With `judge_out`, the physics' verdict on what the client did (hosts revealed, contacts:
    `curiousbot.eval.judge`) is written there as JSON when the emulator stops: a client
    over gRPC cannot read the simulator, so this is how an exploration run is scored.
    """
    stop = threading.Event()

    def request_stop(signum: int, frame: FrameType | None) -> None:
        log.info("signal %d: shutting down", signum)
        stop.set()

    previous = {s: signal.signal(s, request_stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        with SpotEmulator(config, ca_file) as emulator:
            on_ready(emulator.port)
            emulator.wait(stop)
            if judge_out is not None:
                emulator.write_judgement(judge_out)
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
