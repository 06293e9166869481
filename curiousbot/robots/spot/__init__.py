"""The Spot backend: `SpotRobot` implements the `Robot` protocol with bosdyn-client.

    from curiousbot.robots.spot import connect
    with connect("192.168.80.3") as robot:  # credentials from BOSDYN_CLIENT_* or a prompt
        frame = robot.observe("hand")

Needs the `spot` extra (`pip install 'curiousbot[spot]'`). Modules: `config`, `connect`
(credentials and the factory), `session` (authenticate, time sync, lease, E-stop, power,
safe shutdown), `robot` (the protocol), `images` (decoding), `realsense` (an external
RealSense through pyrealsense2), `frames` (hand and gripper frames), `errors`.
See docs/spot.md.
"""

try:
    import bosdyn.client  # noqa: F401
except ImportError as exc:  # pragma: no cover - depends on the install
    from curiousbot.errors import MissingDependencyError

    raise MissingDependencyError(
        "bosdyn-client (the Spot SDK)", "pip install 'curiousbot[spot]'"
    ) from exc

from curiousbot.robots.spot.config import SpotCamera, SpotConfig
from curiousbot.robots.spot.connect import connect, resolve_credentials
from curiousbot.robots.spot.errors import (
    SpotAuthError,
    SpotConnectionError,
    SpotError,
    SpotEstopError,
    SpotLeaseError,
    SpotNoArmError,
    SpotPowerError,
)
from curiousbot.robots.spot.robot import SpotRobot
from curiousbot.robots.spot.session import SpotSession

__all__ = [
    "SpotAuthError",
    "SpotCamera",
    "SpotConfig",
    "SpotConnectionError",
    "SpotError",
    "SpotEstopError",
    "SpotLeaseError",
    "SpotNoArmError",
    "SpotPowerError",
    "SpotRobot",
    "SpotSession",
    "connect",
    "resolve_credentials",
]
