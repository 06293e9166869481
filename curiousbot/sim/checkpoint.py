"""Checkpoints of the simulated world: the complete physics state, to bytes and back.

`capture_world(world)` takes MuJoCo's full integration state (`mj_getState` with
`mjSTATE_INTEGRATION`: time, qpos, qvel, act, actuator history, warm start, ctrl, applied
forces, equality activations, mocap, userdata, plugin and plastic state) and the model
fields a run changes (the grasp welds' relative poses live in `model.eq_data`).
`restore_world(world, state)` writes them into a world built from the same scene and seed,
after which stepping continues exactly as the original would have (bit for bit).

`write_atomic(path, data)` writes a file through a temporary file and a rename, so a run
killed at any moment leaves either the old file or the new one, never half of one.
"""

from __future__ import annotations

import io
import json
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from curiousbot.errors import CuriousbotError
from curiousbot.sim.world import SimWorld

FORMAT_VERSION = 1
STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION


class CheckpointError(CuriousbotError):
    """A checkpoint that cannot be read or does not fit the world it is restored into."""


@dataclass(frozen=True)
class WorldState:
    """The physics state of one `SimWorld` and what identifies the world it came from."""

    physics: NDArray[np.float64]  # mj_getState(STATE_SPEC)
    eq_data: NDArray[np.float64]  # model.eq_data (neq x mjNEQDATA)
    meta: dict[str, Any]  # scene, seed, model sizes: checked on restore

    @property
    def time_s(self) -> float:
        return float(self.meta["time_s"])


def _identity(world: SimWorld) -> dict[str, Any]:
    model = world.model
    return {
        "scene": world.scene.name,
        "seed": world.scene.seed,
        "sizes": {k: int(getattr(model, k)) for k in ("nq", "nv", "nu", "na", "nbody", "neq")},
        "state_size": int(mujoco.mj_stateSize(model, STATE_SPEC)),
    }


def capture_world(world: SimWorld) -> WorldState:
    """The world's complete physics state now."""
    model, data = world.model, world.data
    physics = np.empty(mujoco.mj_stateSize(model, STATE_SPEC))
    mujoco.mj_getState(model, data, physics, STATE_SPEC)
    meta = {**_identity(world), "time_s": float(data.time), "version": FORMAT_VERSION}
    return WorldState(physics, model.eq_data.copy(), meta)


def restore_world(world: SimWorld, state: WorldState) -> None:
    """Put `state` into `world` (built from the same scene and seed); raises
    `CheckpointError` naming what differs if it was taken from another world."""
    expected = _identity(world)
    got = {k: state.meta.get(k) for k in expected}
    if got != expected:
        diff = {k: (got[k], expected[k]) for k in expected if got[k] != expected[k]}
        detail = ", ".join(f"{k}: checkpoint {a!r}, world {b!r}" for k, (a, b) in diff.items())
        raise CheckpointError(f"the checkpoint was taken in another world ({detail})")
    model, data = world.model, world.data
    model.eq_data[:] = state.eq_data
    mujoco.mj_setState(model, data, np.asarray(state.physics, dtype=np.float64), STATE_SPEC)
    mujoco.mj_forward(model, data)  # derived quantities (poses, contacts) for readers


def pack(arrays: dict[str, NDArray[Any]], meta: dict[str, Any]) -> bytes:
    """Arrays and a JSON-compatible dict as the bytes of one `.npz` file."""
    buffer = io.BytesIO()
    encoded = np.frombuffer(json.dumps(meta).encode("utf-8"), dtype=np.uint8)
    np.savez(buffer, allow_pickle=False, __meta__=encoded, **arrays)  # type: ignore[arg-type]
    return buffer.getvalue()


def unpack(blob: bytes) -> tuple[dict[str, NDArray[Any]], dict[str, Any]]:
    """The inverse of `pack`; raises `CheckpointError` if `blob` is not such a file."""
    try:
        with np.load(io.BytesIO(blob), allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
        meta = json.loads(arrays.pop("__meta__").tobytes().decode("utf-8"))
    except (OSError, ValueError, KeyError, UnicodeDecodeError) as exc:
        raise CheckpointError(f"not a curiousbot checkpoint ({exc})") from None
    if not isinstance(meta, dict):
        raise CheckpointError("not a curiousbot checkpoint (metadata is not a mapping)")
    return arrays, meta


def world_to_bytes(world: SimWorld) -> bytes:
    """`capture_world` as `.npz` bytes."""
    state = capture_world(world)
    return pack({"physics": state.physics, "eq_data": state.eq_data}, {"world": state.meta})


def world_from_bytes(world: SimWorld, blob: bytes) -> None:
    """Restore `world` from `world_to_bytes` output."""
    arrays, meta = unpack(blob)
    restore_world(world, state_from_arrays(arrays, meta))


def state_from_arrays(arrays: dict[str, NDArray[Any]], meta: dict[str, Any]) -> WorldState:
    try:
        return WorldState(arrays["physics"], arrays["eq_data"], dict(meta["world"]))
    except KeyError as exc:
        raise CheckpointError(f"the checkpoint has no world state (missing {exc})") from None


def write_atomic(path: str | Path, data: bytes) -> Path:
    """Write `data` to `path` through a temporary file in the same directory and a rename
    (flushed to disk first), so readers see the old file or the new one, never a part."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as file:
            file.write(data)
            file.flush()
            os.fsync(file.fileno())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path
