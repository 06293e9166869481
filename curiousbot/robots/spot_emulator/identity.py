"""The handshake services: robot id, the directory of services, and time sync.

The directory lists each service under the name, type and authority the SDK's clients
expect (`RobotStateClient.default_service_name` is "robot-state", its type
"bosdyn.api.RobotStateService", ...); the emulator serves them all on one port, so the
authority only has to match the server certificate (`*.spot.robot`). The emulator's
clock is the host's wall clock, so time sync finds a skew near zero, but the SDK still
needs a round trip answered with `STATUS_OK` before it sends timed commands.
"""

from __future__ import annotations

import uuid

import grpc
from bosdyn.api import (
    directory_pb2,
    directory_service_pb2_grpc,
    robot_id_pb2,
    robot_id_service_pb2_grpc,
    time_sync_pb2,
    time_sync_service_pb2_grpc,
)
from bosdyn.client.server_util import ResponseContext
from bosdyn.util import now_timestamp, seconds_to_duration, timestamp_to_nsec

SDK_VERSION = (5, 2, 0)

# name, type, authority: what a hello-spot, arm and image program looks up.
SERVICES = (
    ("robot-id", "bosdyn.api.RobotIdService", "id.spot.robot"),
    ("auth", "bosdyn.api.AuthService", "auth.spot.robot"),
    ("directory", "bosdyn.api.DirectoryService", "api.spot.robot"),
    ("time-sync", "bosdyn.api.TimeSyncService", "api.spot.robot"),
    ("estop", "bosdyn.api.EstopService", "estop.spot.robot"),
    ("lease", "bosdyn.api.LeaseService", "api.spot.robot"),
    ("power", "bosdyn.api.PowerService", "power.spot.robot"),
    ("robot-state", "bosdyn.api.RobotStateService", "state.spot.robot"),
    ("robot-command", "bosdyn.api.RobotCommandService", "command.spot.robot"),
    ("image", "bosdyn.api.ImageService", "api.spot.robot"),
)


class RobotIdServicer(robot_id_service_pb2_grpc.RobotIdServiceServicer):
    def __init__(self, serial_number: str, nickname: str) -> None:
        major, minor, patch = SDK_VERSION
        self._id = robot_id_pb2.RobotId(
            serial_number=serial_number,
            species="spot",
            version="V3",
            nickname=nickname,
            computer_serial_number=serial_number,
        )
        release = self._id.software_release
        release.version.major_version = major
        release.version.minor_version = minor
        release.version.patch_level = patch
        release.name = "curiousbot spot emulator"

    def GetRobotId(
        self, request: robot_id_pb2.RobotIdRequest, context: grpc.ServicerContext
    ) -> robot_id_pb2.RobotIdResponse:
        response = robot_id_pb2.RobotIdResponse()
        with ResponseContext(response, request):
            response.robot_id.CopyFrom(self._id)
        return response


class DirectoryServicer(directory_service_pb2_grpc.DirectoryServiceServicer):
    def __init__(self) -> None:
        self._entries = {
            name: directory_pb2.ServiceEntry(
                name=name,
                type=service_type,
                authority=authority,
                user_token_required=name not in ("robot-id", "auth"),
            )
            for name, service_type, authority in SERVICES
        }

    def ListServiceEntries(
        self, request: directory_pb2.ListServiceEntriesRequest, context: grpc.ServicerContext
    ) -> directory_pb2.ListServiceEntriesResponse:
        response = directory_pb2.ListServiceEntriesResponse()
        with ResponseContext(response, request):
            response.service_entries.extend(self._entries.values())
        return response

    def GetServiceEntry(
        self, request: directory_pb2.GetServiceEntryRequest, context: grpc.ServicerContext
    ) -> directory_pb2.GetServiceEntryResponse:
        response = directory_pb2.GetServiceEntryResponse()
        with ResponseContext(response, request):
            entry = self._entries.get(request.service_name)
            if entry is None:
                response.status = directory_pb2.GetServiceEntryResponse.STATUS_NONEXISTENT_SERVICE
            else:
                response.status = directory_pb2.GetServiceEntryResponse.STATUS_OK
                response.service_entry.CopyFrom(entry)
        return response


class TimeSyncServicer(time_sync_service_pb2_grpc.TimeSyncServiceServicer):
    """Estimates the client's clock skew from the round trip it reports (NTP's formula)."""

    def __init__(self) -> None:
        self._clock_identifier = f"curiousbot-emulator-{uuid.uuid4().hex[:8]}"

    def TimeSyncUpdate(
        self, request: time_sync_pb2.TimeSyncUpdateRequest, context: grpc.ServicerContext
    ) -> time_sync_pb2.TimeSyncUpdateResponse:
        response = time_sync_pb2.TimeSyncUpdateResponse()
        with ResponseContext(response, request):
            response.clock_identifier = self._clock_identifier
            trip = request.previous_round_trip
            known = request.clock_identifier == self._clock_identifier
            if not (known and request.HasField("previous_round_trip")):
                response.state.status = time_sync_pb2.TimeSyncState.STATUS_MORE_SAMPLES_NEEDED
                return response
            client_tx, client_rx = (timestamp_to_nsec(t) for t in (trip.client_tx, trip.client_rx))
            server_rx, server_tx = (timestamp_to_nsec(t) for t in (trip.server_rx, trip.server_tx))
            skew_ns = ((server_rx - client_tx) + (server_tx - client_rx)) // 2
            round_trip_ns = max(0, (client_rx - client_tx) - (server_tx - server_rx))
            estimate = time_sync_pb2.TimeSyncEstimate(
                round_trip_time=seconds_to_duration(round_trip_ns * 1e-9),
                clock_skew=seconds_to_duration(skew_ns * 1e-9),
            )
            response.previous_estimate.CopyFrom(estimate)
            response.state.best_estimate.CopyFrom(estimate)
            response.state.status = time_sync_pb2.TimeSyncState.STATUS_OK
            response.state.measurement_time.CopyFrom(now_timestamp())
        return response
