"""`connect`: the one call that gives a ready `SpotRobot` (lease held, powered, standing)."""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Callable, Mapping
from pathlib import Path

from curiousbot.robots.spot.config import SpotConfig
from curiousbot.robots.spot.errors import SpotAuthError
from curiousbot.robots.spot.robot import FrameHook, SpotRobot
from curiousbot.robots.spot.session import SpotSession

log = logging.getLogger(__name__)
USERNAME_VARIABLE = "BOSDYN_CLIENT_USERNAME"
PASSWORD_VARIABLE = "BOSDYN_CLIENT_PASSWORD"


def _prompt() -> tuple[str, str]:
    from bosdyn.client.util import cli_login_prompt

    username, password = cli_login_prompt()
    return str(username), str(password)


def resolve_credentials(
    username: str | None,
    password: str | None,
    prompt: Callable[[], tuple[str, str]] | None = None,
) -> tuple[str, str]:
    """Credentials from the arguments, else the environment, else a terminal prompt.

    Raises `SpotAuthError` naming the environment variables when none is available (no
    terminal to ask on). The values are returned, never logged or stored.
    """
    username = username or os.environ.get(USERNAME_VARIABLE) or None
    password = password or os.environ.get(PASSWORD_VARIABLE) or None
    if username and password:
        return username, password
    if prompt is None:
        if not sys.stdin.isatty():
            raise SpotAuthError(
                f"no Spot credentials: set {USERNAME_VARIABLE} and {PASSWORD_VARIABLE} "
                "(or run in a terminal to be asked)"
            )
        prompt = _prompt
    asked_username, asked_password = prompt()
    return username or asked_username, password or asked_password


def connect(
    hostname: str,
    port: int | None = None,
    ca_file: str | Path | None = None,
    username: str | None = None,
    password: str | None = None,
    config: SpotConfig | None = None,
    frame_hook: FrameHook | None = None,
    extra_sources: Mapping[str, tuple[str, ...]] | None = None,
) -> SpotRobot:
    """Connect to a Spot (or the emulator) and make it ready; see `SpotSession`.

    `port` None is Spot's 443; `ca_file` None trusts the Boston Dynamics root CA the SDK
    ships. Raises a `SpotError` that says what to fix (unreachable, bad credentials,
    lease held by someone else, E-stop engaged, no arm). Use the result in a `with`
    block so the robot sits, powers off and gives the lease back however the block ends.
    """
    user, secret = resolve_credentials(username, password)
    session = SpotSession.open(
        hostname,
        port,
        None if ca_file is None else Path(ca_file),
        user,
        secret,
        config or SpotConfig(),
    )
    return SpotRobot(session, frame_hook=frame_hook, extra_sources=extra_sources)
