"""The software E-stop: endpoints that must keep checking in, or the motors are cut.

As on Spot: a configuration lists endpoints (role, name, timeout); a client registers
one (`EstopEndpoint.force_simple_setup()` in the SDK) and checks in with a stop level and
the answer to the last challenge (its bitwise complement). The system's stop level is the
most severe of the registered endpoints' levels, and an endpoint that has not checked in
within its timeout counts as CUT. The emulator starts with an empty configuration (the E-stop
released, as if a released operator E-stop were attached) so a plain script can run;
any registered endpoint can then stop the robot. Every change of level is reported to
`on_engaged`, which cuts motor power.
"""

from __future__ import annotations

import ctypes
import logging
import random
import threading
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass

import grpc
from bosdyn.api import estop_pb2, estop_service_pb2_grpc
from bosdyn.client.server_util import ResponseContext
from bosdyn.util import seconds_to_duration

log = logging.getLogger(__name__)

NONE = estop_pb2.ESTOP_LEVEL_NONE
CUT = estop_pb2.ESTOP_LEVEL_CUT
# Higher is more severe (the enum's numbers run the other way: NONE is 4, CUT is 1).
SEVERITY = {NONE: 0, estop_pb2.ESTOP_LEVEL_SETTLE_THEN_CUT: 1, CUT: 2}


def expected_response(challenge: int) -> int:
    """What a client must answer to `challenge` (the SDK's `response_from_challenge`)."""
    return ctypes.c_ulonglong(~challenge).value


@dataclass
class _Endpoint:
    proto: estop_pb2.EstopEndpoint
    registered: bool = False
    level: int = CUT
    challenge: int = 0
    last_check_in_s: float = 0.0


class EstopKeeper:
    """Configuration, endpoints and the resulting stop level; thread-safe."""

    def __init__(self, on_engaged: Callable[[str], None]) -> None:
        self._on_engaged = on_engaged
        self._lock = threading.Lock()
        self._config_id = uuid.uuid4().hex
        self._endpoints: dict[str, _Endpoint] = {}
        self._engaged_reason = ""
        self._watch_stop = threading.Event()
        self._watch = threading.Thread(target=self._watch_timeouts, daemon=True, name="estop")
        self._watch.start()

    def close(self) -> None:
        self._watch_stop.set()

    # -- configuration -------------------------------------------------------------------
    def config(self) -> estop_pb2.EstopConfig:
        with self._lock:
            return self._config_locked()

    def _config_locked(self) -> estop_pb2.EstopConfig:
        config = estop_pb2.EstopConfig(unique_id=self._config_id)
        config.endpoints.extend(e.proto for e in self._endpoints.values())
        return config

    def set_config(
        self, config: estop_pb2.EstopConfig, target_id: str, motors_on: bool
    ) -> tuple[int, estop_pb2.EstopConfig]:
        with self._lock:
            if target_id != self._config_id:
                return estop_pb2.SetEstopConfigResponse.STATUS_INVALID_ID, self._config_locked()
            if motors_on:
                return estop_pb2.SetEstopConfigResponse.STATUS_MOTORS_ON, self._config_locked()
            self._config_id = uuid.uuid4().hex
            self._endpoints = {}
            for endpoint in config.endpoints:
                proto = estop_pb2.EstopEndpoint()
                proto.CopyFrom(endpoint)
                proto.unique_id = uuid.uuid4().hex
                self._endpoints[proto.unique_id] = _Endpoint(proto)
            return estop_pb2.SetEstopConfigResponse.STATUS_SUCCESS, self._config_locked()

    def register(
        self, target_id: str, target: estop_pb2.EstopEndpoint, new: estop_pb2.EstopEndpoint
    ) -> tuple[int, estop_pb2.EstopEndpoint]:
        status = estop_pb2.RegisterEstopEndpointResponse
        with self._lock:
            if target_id != self._config_id:
                return status.STATUS_CONFIG_MISMATCH, new
            # The slot: the target's unique id if it names one, else the first of its role.
            slot = self._endpoints.get(target.unique_id)
            if slot is None and not target.unique_id:
                slot = next(
                    (e for e in self._endpoints.values() if e.proto.role == target.role), None
                )
            if slot is None or slot.proto.role != target.role:
                return status.STATUS_ENDPOINT_MISMATCH, new
            proto = estop_pb2.EstopEndpoint()
            proto.CopyFrom(new)
            proto.unique_id = slot.proto.unique_id
            proto.role = slot.proto.role
            self._endpoints[proto.unique_id] = _Endpoint(
                proto, registered=True, last_check_in_s=time.monotonic()
            )
        self._level_changed()
        return status.STATUS_SUCCESS, proto

    def deregister(self, target_id: str, target: estop_pb2.EstopEndpoint, motors_on: bool) -> int:
        status = estop_pb2.DeregisterEstopEndpointResponse
        with self._lock:
            if target_id != self._config_id:
                return status.STATUS_CONFIG_MISMATCH
            if target.unique_id not in self._endpoints:
                return status.STATUS_ENDPOINT_MISMATCH
            if motors_on:
                return status.STATUS_MOTORS_ON
            del self._endpoints[target.unique_id]
        self._level_changed()
        return status.STATUS_SUCCESS

    # -- check-ins -----------------------------------------------------------------------
    def check_in(
        self, endpoint: estop_pb2.EstopEndpoint, challenge: int, response: int, level: int
    ) -> tuple[int, int]:
        """(status, new challenge). A wrong answer still gets a challenge to retry with."""
        status = estop_pb2.EstopCheckInResponse
        with self._lock:
            slot = self._endpoints.get(endpoint.unique_id)
            if slot is None or not slot.registered:
                return status.STATUS_ENDPOINT_UNKNOWN, 0
            correct = challenge == slot.challenge and response == expected_response(challenge)
            slot.challenge = random.getrandbits(63)
            if not correct:
                return status.STATUS_INCORRECT_CHALLENGE_RESPONSE, slot.challenge
            slot.level = level
            slot.last_check_in_s = time.monotonic()
            new_challenge = slot.challenge
        self._level_changed()
        return status.STATUS_OK, new_challenge

    def status(self) -> estop_pb2.EstopSystemStatus:
        now = time.monotonic()
        with self._lock:
            result = estop_pb2.EstopSystemStatus()
            for slot in self._endpoints.values():
                item = result.endpoints.add()
                item.endpoint.CopyFrom(slot.proto)
                item.stop_level = self._effective_level(slot, now)
                item.time_since_valid_response.CopyFrom(
                    seconds_to_duration(now - slot.last_check_in_s)
                )
            level, reason = self._level_locked(now)
            result.stop_level = level
            result.stop_level_details = reason
            return result

    def engaged(self) -> str:
        """Why the E-stop stops the robot, '' when it is released."""
        with self._lock:
            return self._level_locked(time.monotonic())[1]

    # -- internals -----------------------------------------------------------------------
    @staticmethod
    def _effective_level(slot: _Endpoint, now: float) -> int:
        if not slot.registered:
            return CUT
        timeout = slot.proto.timeout.seconds + slot.proto.timeout.nanos * 1e-9
        if timeout > 0 and now - slot.last_check_in_s > timeout:
            return CUT
        return slot.level

    def _level_locked(self, now: float) -> tuple[int, str]:
        worst, reason = NONE, ""
        for slot in self._endpoints.values():
            level = self._effective_level(slot, now)
            if SEVERITY.get(level, SEVERITY[CUT]) > SEVERITY.get(worst, SEVERITY[CUT]):
                worst = level
                name = slot.proto.name or slot.proto.role or slot.proto.unique_id
                if not slot.registered:
                    reason = f"E-stop endpoint {name!r} is configured but not registered"
                elif level != slot.level:
                    reason = f"E-stop endpoint {name!r} stopped checking in"
                else:
                    reason = (
                        f"E-stop endpoint {name!r} is at {estop_pb2.EstopStopLevel.Name(level)}"
                    )
        return worst, reason

    def _level_changed(self) -> None:
        reason = self.engaged()
        if reason:
            log.warning("E-stop engaged: %s", reason)
            self._on_engaged(reason)

    def _watch_timeouts(self) -> None:
        was_engaged = False
        while not self._watch_stop.wait(0.1):
            engaged = bool(self.engaged())
            if engaged and not was_engaged:
                self._level_changed()
            was_engaged = engaged


class EstopServicer(estop_service_pb2_grpc.EstopServiceServicer):
    def __init__(self, keeper: EstopKeeper, motors_on: Callable[[], bool]) -> None:
        self._keeper = keeper
        self._motors_on = motors_on

    def GetEstopConfig(
        self, request: estop_pb2.GetEstopConfigRequest, context: grpc.ServicerContext
    ) -> estop_pb2.GetEstopConfigResponse:
        response = estop_pb2.GetEstopConfigResponse()
        with ResponseContext(response, request):
            response.active_config.CopyFrom(self._keeper.config())
        return response

    def SetEstopConfig(
        self, request: estop_pb2.SetEstopConfigRequest, context: grpc.ServicerContext
    ) -> estop_pb2.SetEstopConfigResponse:
        response = estop_pb2.SetEstopConfigResponse()
        with ResponseContext(response, request):
            status, config = self._keeper.set_config(
                request.config, request.target_config_id, self._motors_on()
            )
            response.status = status
            response.active_config.CopyFrom(config)
        return response

    def RegisterEstopEndpoint(
        self, request: estop_pb2.RegisterEstopEndpointRequest, context: grpc.ServicerContext
    ) -> estop_pb2.RegisterEstopEndpointResponse:
        response = estop_pb2.RegisterEstopEndpointResponse()
        with ResponseContext(response, request):
            status, endpoint = self._keeper.register(
                request.target_config_id, request.target_endpoint, request.new_endpoint
            )
            response.status = status
            response.new_endpoint.CopyFrom(endpoint)
        return response

    def DeregisterEstopEndpoint(
        self, request: estop_pb2.DeregisterEstopEndpointRequest, context: grpc.ServicerContext
    ) -> estop_pb2.DeregisterEstopEndpointResponse:
        response = estop_pb2.DeregisterEstopEndpointResponse()
        with ResponseContext(response, request):
            response.status = self._keeper.deregister(
                request.target_config_id, request.target_endpoint, self._motors_on()
            )
        return response

    def EstopCheckIn(
        self, request: estop_pb2.EstopCheckInRequest, context: grpc.ServicerContext
    ) -> estop_pb2.EstopCheckInResponse:
        response = estop_pb2.EstopCheckInResponse()
        with ResponseContext(response, request):
            status, challenge = self._keeper.check_in(
                request.endpoint, request.challenge, request.response, request.stop_level
            )
            response.status = status
            response.challenge = challenge
        return response

    def GetEstopSystemStatus(
        self, request: estop_pb2.GetEstopSystemStatusRequest, context: grpc.ServicerContext
    ) -> estop_pb2.GetEstopSystemStatusResponse:
        response = estop_pb2.GetEstopSystemStatusResponse()
        with ResponseContext(response, request):
            response.status.CopyFrom(self._keeper.status())
        return response
