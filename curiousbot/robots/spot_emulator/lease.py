"""The body lease: who may command the robot.

One resource, "body", as in the SDK's default wallet. A lease is granted with a fresh
root sequence number; clients send sub-leases of it (the SDK's wallet advances its own
counter on every request). A command's lease is compared with the current one using the
SDK's own `Lease.compare`: an older lease (its holder was displaced by `TakeLease`) is
refused with `STATUS_OLDER`, a returned one with `STATUS_REVOKED`, one from another run
with `STATUS_WRONG_EPOCH`. An owner that neither uses nor retains its lease for
`stale_s` goes stale, and then `AcquireLease` may give it to someone else.
"""

from __future__ import annotations

import threading
import time
import uuid

import grpc
from bosdyn.api import lease_pb2, lease_service_pb2_grpc
from bosdyn.client.lease import Lease
from bosdyn.client.server_util import ResponseContext
from bosdyn.util import seconds_to_timestamp

RESOURCE = "body"


class LeaseKeeper:
    """The lease state, thread-safe."""

    def __init__(self, stale_s: float) -> None:
        self._stale_s = stale_s
        self._epoch = uuid.uuid4().hex
        self._sequence = 0
        self._current: Lease | None = None
        self._owner = lease_pb2.LeaseOwner()
        self._last_seen_s = 0.0
        self._lock = threading.Lock()

    # -- granting ----------------------------------------------------------------------
    def _grant_locked(self, client_name: str) -> Lease:
        self._sequence += 1
        proto = lease_pb2.Lease(
            resource=RESOURCE,
            epoch=self._epoch,
            sequence=[self._sequence],
            client_names=["root", client_name],
        )
        self._current = Lease(proto)
        self._owner = lease_pb2.LeaseOwner(client_name=client_name)
        self._last_seen_s = time.monotonic()
        return self._current

    def _stale_locked(self) -> bool:
        return time.monotonic() - self._last_seen_s > self._stale_s

    def acquire(self, client_name: str) -> tuple[Lease | None, lease_pb2.LeaseOwner]:
        """A new lease, or None and the owner if someone holds a fresh one."""
        with self._lock:
            if self._current is not None and not self._stale_locked():
                return None, lease_pb2.LeaseOwner(client_name=self._owner.client_name)
            return self._grant_locked(client_name), self._owner

    def take(self, client_name: str) -> Lease:
        """A new lease whoever holds the current one (they are displaced)."""
        with self._lock:
            return self._grant_locked(client_name)

    def give_back(self, lease: lease_pb2.Lease) -> bool:
        """Return `lease`; False if it is not the active lease."""
        with self._lock:
            if self._current is None or not Lease.is_valid_proto(lease):
                return False
            if Lease(lease).compare(self._current) not in (
                Lease.CompareResult.SAME,
                Lease.CompareResult.SUB_LEASE,
            ):
                return False
            self._current = None
            self._owner = lease_pb2.LeaseOwner()
            return True

    # -- using -------------------------------------------------------------------------
    def use(self, lease: lease_pb2.Lease) -> lease_pb2.LeaseUseResult:
        """Check a command's lease; OK also marks the owner as alive."""
        result = lease_pb2.LeaseUseResult(attempted_lease=lease)
        with self._lock:
            if self._current is not None:
                result.latest_known_lease.CopyFrom(self._current.lease_proto)
                result.owner.CopyFrom(self._owner)
            if not Lease.is_valid_proto(lease) or lease.resource != RESOURCE:
                result.status = lease_pb2.LeaseUseResult.STATUS_INVALID_LEASE
            elif lease.epoch != self._epoch:
                result.status = lease_pb2.LeaseUseResult.STATUS_WRONG_EPOCH
            elif self._current is None:
                result.status = lease_pb2.LeaseUseResult.STATUS_REVOKED
            else:
                compared = Lease(lease).compare(self._current)
                if (
                    compared
                    in (
                        Lease.CompareResult.SAME,
                        Lease.CompareResult.SUB_LEASE,
                        Lease.CompareResult.NEWER,
                    )
                    and lease.sequence[0] == self._current.lease_proto.sequence[0]
                ):
                    result.status = lease_pb2.LeaseUseResult.STATUS_OK
                    self._last_seen_s = time.monotonic()
                else:
                    result.status = lease_pb2.LeaseUseResult.STATUS_OLDER
        return result

    def resources(self) -> list[lease_pb2.LeaseResource]:
        with self._lock:
            resource = lease_pb2.LeaseResource(resource=RESOURCE)
            if self._current is not None:
                resource.lease.CopyFrom(self._current.lease_proto)
                resource.lease_owner.CopyFrom(self._owner)
                resource.is_stale = self._stale_locked()
                wall_now = time.time()
                stale_at = wall_now + self._stale_s - (time.monotonic() - self._last_seen_s)
                resource.stale_time.CopyFrom(seconds_to_timestamp(stale_at))
            return [resource]

    def holder(self) -> str:
        """The owner's client name, '' if nobody holds the lease."""
        with self._lock:
            return self._owner.client_name if self._current is not None else ""


class LeaseServicer(lease_service_pb2_grpc.LeaseServiceServicer):
    def __init__(self, keeper: LeaseKeeper) -> None:
        self._keeper = keeper

    def AcquireLease(
        self, request: lease_pb2.AcquireLeaseRequest, context: grpc.ServicerContext
    ) -> lease_pb2.AcquireLeaseResponse:
        response = lease_pb2.AcquireLeaseResponse()
        with ResponseContext(response, request):
            if request.resource != RESOURCE:
                response.status = lease_pb2.AcquireLeaseResponse.STATUS_INVALID_RESOURCE
                return response
            lease, owner = self._keeper.acquire(request.header.client_name)
            response.lease_owner.CopyFrom(owner)
            if lease is None:
                response.status = lease_pb2.AcquireLeaseResponse.STATUS_RESOURCE_ALREADY_CLAIMED
            else:
                response.status = lease_pb2.AcquireLeaseResponse.STATUS_OK
                response.lease.CopyFrom(lease.lease_proto)
        return response

    def TakeLease(
        self, request: lease_pb2.TakeLeaseRequest, context: grpc.ServicerContext
    ) -> lease_pb2.TakeLeaseResponse:
        response = lease_pb2.TakeLeaseResponse()
        with ResponseContext(response, request):
            if request.resource != RESOURCE:
                response.status = lease_pb2.TakeLeaseResponse.STATUS_INVALID_RESOURCE
                return response
            lease = self._keeper.take(request.header.client_name)
            response.status = lease_pb2.TakeLeaseResponse.STATUS_OK
            response.lease.CopyFrom(lease.lease_proto)
            response.lease_owner.client_name = request.header.client_name
        return response

    def ReturnLease(
        self, request: lease_pb2.ReturnLeaseRequest, context: grpc.ServicerContext
    ) -> lease_pb2.ReturnLeaseResponse:
        response = lease_pb2.ReturnLeaseResponse()
        with ResponseContext(response, request):
            if request.lease.resource != RESOURCE:
                response.status = lease_pb2.ReturnLeaseResponse.STATUS_INVALID_RESOURCE
            elif self._keeper.give_back(request.lease):
                response.status = lease_pb2.ReturnLeaseResponse.STATUS_OK
            else:
                response.status = lease_pb2.ReturnLeaseResponse.STATUS_NOT_ACTIVE_LEASE
        return response

    def RetainLease(
        self, request: lease_pb2.RetainLeaseRequest, context: grpc.ServicerContext
    ) -> lease_pb2.RetainLeaseResponse:
        response = lease_pb2.RetainLeaseResponse()
        with ResponseContext(response, request):
            response.lease_use_result.CopyFrom(self._keeper.use(request.lease))
        return response

    def ListLeases(
        self, request: lease_pb2.ListLeasesRequest, context: grpc.ServicerContext
    ) -> lease_pb2.ListLeasesResponse:
        response = lease_pb2.ListLeasesResponse()
        with ResponseContext(response, request):
            response.resources.extend(self._keeper.resources())
            response.resource_tree.resource = RESOURCE
        return response
