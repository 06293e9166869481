"""Checkpoints of the sim robot with its world, for `curiousbot explore --resume`.

A checkpoint holds everything that decides how a run goes on: the world's complete
physics state (`curiousbot.sim.checkpoint`: MuJoCo's integration state and the grasp
welds), the robot's odometry drift state, the state of its random generator (odometry
and depth noise draw from it), and the contact and reveal records evaluation reads. The
controllers keep no state between commands beyond the actuator setpoints, which are part
of the physics state (`ctrl`). Restored into a robot on a fresh world built from the same
scene, seed and robot config, the run continues exactly as the original would have.

The format is one `.npz` file (arrays plus a JSON metadata entry, no pickles).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

from curiousbot.sim.checkpoint import (
    FORMAT_VERSION,
    CheckpointError,
    capture_world,
    pack,
    restore_world,
    state_from_arrays,
    unpack,
    write_atomic,
)

if TYPE_CHECKING:
    from curiousbot.robots.sim.robot import SimRobot

KIND = "curiousbot.sim_robot"


def robot_to_bytes(robot: SimRobot) -> bytes:
    """The robot and its world as `.npz` bytes."""
    world = capture_world(robot.world)
    meta: dict[str, Any] = {
        "kind": KIND,
        "version": FORMAT_VERSION,
        "world": world.meta,
        "config": json.loads(robot.config.model_dump_json()),
        "odometry": robot._odometry.state_dict(),
        "rng": robot._rng.bit_generator.state,
        "contacts": robot.contacts.state_dict(),
        "reveals": robot.reveals.state_dict(),
    }
    return pack({"physics": world.physics, "eq_data": world.eq_data}, meta)


def robot_from_bytes(robot: SimRobot, blob: bytes) -> None:
    """Restore `robot` (and its world) from `robot_to_bytes` output.

    Raises `CheckpointError` if the bytes are not a sim-robot checkpoint, or were taken in
    another scene or seed, or with another robot config.
    """
    arrays, meta = unpack(blob)
    if meta.get("kind") != KIND:
        raise CheckpointError(f"not a sim robot checkpoint (kind {meta.get('kind')!r})")
    if meta.get("version") != FORMAT_VERSION:
        raise CheckpointError(
            f"checkpoint format {meta.get('version')!r}; this version reads {FORMAT_VERSION}"
        )
    config = json.loads(robot.config.model_dump_json())
    if meta["config"] != config:
        keys = sorted(k for k in config if meta["config"].get(k) != config[k])
        raise CheckpointError(
            f"the checkpoint was taken with another robot config (differs in {', '.join(keys)})"
        )
    generator = robot._rng.bit_generator
    if meta["rng"].get("bit_generator") != generator.state["bit_generator"]:
        raise CheckpointError(
            f"the checkpoint's generator is {meta['rng'].get('bit_generator')!r}, the robot's"
            f" is {generator.state['bit_generator']!r}"
        )
    restore_world(robot.world, state_from_arrays(arrays, meta))
    generator.state = meta["rng"]
    robot._odometry.load_state_dict(meta["odometry"])
    robot.contacts.load_state_dict(meta["contacts"])
    robot.reveals.load_state_dict(meta["reveals"])


def save_checkpoint(robot: SimRobot, path: str | Path) -> Path:
    """Write the robot's checkpoint to `path` atomically (temporary file and rename)."""
    return write_atomic(path, robot_to_bytes(robot))


def load_checkpoint(robot: SimRobot, path: str | Path) -> None:
    """Restore `robot` from a file written by `save_checkpoint`."""
    try:
        blob = Path(path).read_bytes()
    except OSError as exc:
        raise CheckpointError(f"{path}: cannot read the checkpoint ({exc})") from None
    robot_from_bytes(robot, blob)
