"""Errors of the Spot backend, and the translation of the SDK's exceptions into them.

Every message names the robot and says what to do: a Spot owner reads these first.
"""

from __future__ import annotations

from bosdyn.client.auth import InvalidLoginError, InvalidTokenError
from bosdyn.client.exceptions import (
    InvalidClientCertificateError,
    LeaseUseError,
    NonexistentAuthorityError,
    ProxyConnectionError,
    ResponseError,
    RpcError,
    TimedOutError,
    UnableToConnectToRobotError,
    UnauthenticatedError,
)
from bosdyn.client.lease import (
    LeaseNotOwnedByWallet,
    NoSuchLease,
    NotActiveLeaseError,
    ResourceAlreadyClaimedError,
)
from bosdyn.client.power import EstoppedError
from bosdyn.client.robot_command import NotPoweredOnError

from curiousbot.errors import RobotError


class SpotError(RobotError):
    """The Spot backend cannot go on."""


class SpotConnectionError(SpotError):
    """The robot does not answer, or its TLS certificate does not match the CA given."""


class SpotAuthError(SpotError):
    """Wrong or missing credentials, or a token the robot no longer accepts."""


class SpotLeaseError(SpotError):
    """Someone else holds the body lease, or took it from us."""


class SpotEstopError(SpotError):
    """The E-stop is engaged (or no E-stop endpoint is released), so the motors stay off."""


class SpotPowerError(SpotError):
    """The motors are off or would not power on."""


class SpotNoArmError(SpotError):
    """The robot has no arm; curiousbot needs one."""


def translate(exc: Exception, where: str) -> SpotError:
    """The `SpotError` for an SDK exception raised while doing `where` on the robot."""
    name = type(exc).__name__
    if isinstance(exc, InvalidLoginError | InvalidTokenError | UnauthenticatedError):
        return SpotAuthError(
            f"{where}: the robot refused the credentials ({name}); check "
            "BOSDYN_CLIENT_USERNAME and BOSDYN_CLIENT_PASSWORD"
        )
    if isinstance(exc, LeaseUseError):
        result = exc.lease_use_result
        owner = result.owner.client_name or "another client"
        from bosdyn.api import lease_pb2

        status = lease_pb2.LeaseUseResult.Status.Name(result.status)
        return SpotLeaseError(
            f"{where}: the robot refused our lease ({status}); {owner} holds the body lease now"
        )
    if isinstance(exc, ResourceAlreadyClaimedError):
        owner = exc.response.lease_owner.client_name or "another client"
        return SpotLeaseError(
            f"{where}: {owner} holds the body lease; return it from that client (or the "
            "tablet) first"
        )
    if isinstance(exc, LeaseNotOwnedByWallet | NoSuchLease | NotActiveLeaseError):
        return SpotLeaseError(f"{where}: we no longer hold the body lease ({exc})")
    if isinstance(exc, EstoppedError):
        return SpotEstopError(
            f"{where}: the E-stop is engaged; release it (tablet or E-stop client) and retry"
        )
    if isinstance(exc, NotPoweredOnError):
        return SpotPowerError(f"{where}: the motors are off (E-stop, or powered off elsewhere)")
    if isinstance(exc, InvalidClientCertificateError | NonexistentAuthorityError):
        return SpotConnectionError(
            f"{where}: TLS failed ({name}); is --ca-file the robot's CA certificate?"
        )
    if isinstance(exc, UnableToConnectToRobotError | ProxyConnectionError | TimedOutError):
        return SpotConnectionError(f"{where}: the robot did not answer ({name})")
    if isinstance(exc, ResponseError | RpcError):
        return SpotError(f"{where}: {name}: {exc}")
    return SpotError(f"{where}: {name}: {exc}")
