"""What `curiousbot spot-emulator` runs: settings from the options, serve until Ctrl-C."""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path

from pydantic import SecretStr, ValidationError

from curiousbot.errors import RobotError
from curiousbot.robots.sim import SimRobotConfig
from curiousbot.robots.spot_emulator.config import EmulatorConfig
from curiousbot.robots.spot_emulator.server import HOST, serve

log = logging.getLogger(__name__)


def run_emulator(
    *,
    scene: str,
    seed: int,
    port: int,
    ca_file: Path,
    username: str,
    password: str,
    width: int,
    height: int,
    max_speed: float | None,
    noise: bool,
    say: Callable[[str], None],
    judge_out: Path | None = None,
) -> None:
    """Build the settings (errors name the bad option), serve, report readiness via `say`."""
    try:
        robot = (
            SimRobotConfig(width=width, height=height)
            if noise
            else SimRobotConfig.noiseless(width=width, height=height)
        )
        config = EmulatorConfig(
            scene=scene,
            seed=seed,
            port=port,
            username=username,
            password=SecretStr(password),
            robot=robot,
            max_speed=max_speed,
        )
    except ValidationError as exc:
        problems = "; ".join(
            f"{'.'.join(str(p) for p in e['loc'])}: {e['msg']}" for e in exc.errors()
        )
        raise RobotError(f"invalid spot-emulator settings: {problems}") from None

    def ready(bound_port: int) -> None:
        say(
            f"Spot emulator ready on {HOST}:{bound_port} (scene {scene}, seed {seed}); "
            f"CA certificate in {ca_file}. Ctrl-C stops it."
        )

    serve(config, ca_file, ready, judge_out)
