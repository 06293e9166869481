"""Who may talk to the emulator: one username and password, bearer tokens after that.

`GetAuthToken` trades the configured credentials (or a valid token) for a new token;
every other RPC except `GetRobotId` must carry `authorization: Bearer <token>` or is
refused with gRPC's UNAUTHENTICATED, which the SDK raises as `UnauthenticatedError`.
Credentials and tokens are never logged.
"""

from __future__ import annotations

import hmac
import logging
import secrets
import threading
from collections.abc import Callable
from typing import Any

import grpc
from bosdyn.api import auth_pb2, auth_service_pb2_grpc
from bosdyn.client.server_util import ResponseContext
from pydantic import SecretStr

log = logging.getLogger(__name__)

# Methods a client calls before it has a token (the SDK's bootstrap services).
OPEN_METHODS = (
    "/bosdyn.api.AuthService/GetAuthToken",
    "/bosdyn.api.RobotIdService/GetRobotId",
)


class Authenticator:
    """Checks credentials and issues tokens (kept in memory for this run only)."""

    def __init__(self, username: str, password: SecretStr) -> None:
        self._username = username.encode()
        self._password = password.get_secret_value().encode()
        self._tokens: set[str] = set()
        self._lock = threading.Lock()

    def login(self, username: str, password: str) -> str | None:
        ok_user = hmac.compare_digest(username.encode(), self._username)
        ok_password = hmac.compare_digest(password.encode(), self._password)
        if not (ok_user and ok_password):
            log.warning("refused a login (wrong username or password)")
            return None
        return self._issue()

    def refresh(self, token: str) -> str | None:
        return self._issue() if self.valid(token) else None

    def valid(self, token: str) -> bool:
        with self._lock:
            return token in self._tokens

    def _issue(self) -> str:
        token = secrets.token_urlsafe(32)
        with self._lock:
            self._tokens.add(token)
        return token


class AuthServicer(auth_service_pb2_grpc.AuthServiceServicer):
    def __init__(self, authenticator: Authenticator) -> None:
        self._auth = authenticator

    def GetAuthToken(
        self, request: auth_pb2.GetAuthTokenRequest, context: grpc.ServicerContext
    ) -> auth_pb2.GetAuthTokenResponse:
        response = auth_pb2.GetAuthTokenResponse()
        with ResponseContext(response, request):
            if request.token:
                token = self._auth.refresh(request.token)
                failure = auth_pb2.GetAuthTokenResponse.STATUS_INVALID_TOKEN
            else:
                token = self._auth.login(request.username, request.password)
                failure = auth_pb2.GetAuthTokenResponse.STATUS_INVALID_LOGIN
            if token is None:
                response.status = failure
            else:
                response.status = auth_pb2.GetAuthTokenResponse.STATUS_OK
                response.token = token
        return response


class TokenInterceptor(grpc.ServerInterceptor):
    """Refuses every RPC outside `OPEN_METHODS` that lacks a valid bearer token."""

    def __init__(self, authenticator: Authenticator) -> None:
        self._auth = authenticator

        def refuse(request: Any, context: grpc.ServicerContext) -> Any:
            context.abort(grpc.StatusCode.UNAUTHENTICATED, "a valid user token is required")

        self._refusal = grpc.unary_unary_rpc_method_handler(refuse)

    def intercept_service(
        self,
        continuation: Callable[[grpc.HandlerCallDetails], grpc.RpcMethodHandler | None],
        handler_call_details: grpc.HandlerCallDetails,
    ) -> grpc.RpcMethodHandler | None:
        if handler_call_details.method in OPEN_METHODS:
            return continuation(handler_call_details)
        for key, value in handler_call_details.invocation_metadata or ():
            token = value.removeprefix("Bearer ") if isinstance(value, str) else ""
            if key == "authorization" and value != token and self._auth.valid(token):
                return continuation(handler_call_details)
        return self._refusal
