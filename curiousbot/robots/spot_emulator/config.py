"""Settings of the Spot emulator (one pydantic model; SI units, wall-clock seconds)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, SecretStr

from curiousbot.robots.sim import SimRobotConfig


class EmulatorConfig(BaseModel):
    """What the emulator serves, on which port, to whom.

    It listens on 127.0.0.1 only; `port` 0 picks a free port (read it back from
    `SpotEmulator.port`). The password is a
    `SecretStr` so that it never shows in a log line or a repr.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)
    scene: str = "household"
    seed: int = Field(0, ge=0)
    port: int = Field(0, ge=0, le=65535)
    username: str = Field("user", min_length=1)
    password: SecretStr = SecretStr("password")
    robot: SimRobotConfig = SimRobotConfig()
    serial_number: str = "curiousbot-emulator-0001"
    nickname: str = "curiousbot-emulator"
    max_speed: float | None = Field(None, gt=0.0)  # sim s per wall s; None = as fast as it goes
    power_on_s: float = Field(0.2, ge=0.0)  # wall time a power-on takes
    lease_stale_s: float = Field(5.0, gt=0.0)  # unretained lease may be acquired after this
    image_jpeg_quality: int = Field(90, ge=1, le=100)  # when JPEG is asked without a quality
    arm: bool = True  # False: a Spot without an arm (no manipulator state, no hand camera)
    segmentation_sources: bool = True  # extra image sources with the sim's segmentation
    max_workers: int = Field(8, ge=2)  # gRPC server threads
