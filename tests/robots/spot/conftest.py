"""An emulator per test module (started once, on a free port on 127.0.0.1), and SDK helpers.

The emulator runs in this process (its simulator and gRPC threads); clients talk to it
over TLS through the real network stack, exactly as they would to a Spot.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from pydantic import SecretStr

SCENES = Path(__file__).parents[1] / "scenes"
USERNAME, PASSWORD = "operator", "s3cret-pass"


def emulator_config(**overrides):
    from curiousbot.robots.sim import SimRobotConfig
    from curiousbot.robots.spot_emulator import EmulatorConfig

    settings = {
        "scene": str(SCENES / "pick.yaml"),
        "seed": 0,
        "username": USERNAME,
        "password": SecretStr(PASSWORD),
        "robot": SimRobotConfig.noiseless(width=80, height=60),
        "power_on_s": 0.05,
    }
    settings.update(overrides)
    return EmulatorConfig(**settings)


@pytest.fixture(scope="module")
def emulator(tmp_path_factory) -> Iterator:
    from curiousbot.robots.spot_emulator import SpotEmulator

    ca_file = tmp_path_factory.mktemp("spot") / "ca.pem"
    with SpotEmulator(emulator_config(), ca_file) as running:
        yield running


def sdk_robot(emulator, name: str = "owner-script"):
    """An unauthenticated bosdyn Robot pointed at the emulator (CA file and port only)."""
    import bosdyn.client

    sdk = bosdyn.client.create_standard_sdk(name, cert_resource_glob=str(emulator.ca_file))
    robot = sdk.create_robot("127.0.0.1")
    robot.update_secure_channel_port(emulator.port)
    return robot
