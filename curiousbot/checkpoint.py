"""Checkpoints of an exploration run: everything needed to continue it after a crash or kill.

One checkpoint is one file, `checkpoint/state.pkl`, written atomically after every loop
step: the loop state (counters, step records, the robot's path), the explorer's graph
constructor (graph, tracks, voxel map), pose estimator (SLAM keyframes and pose graph),
planner history and last perception step, the navigator's memory (where the robot has
been, which viewpoints it was given), the loop's random generator, and the robot's own
state when the robot can checkpoint itself (`SupportsCheckpoint`: the simulator saves its
whole physics state; a real robot cannot be put back, so it continues from where it is).

The SLAM keyframes dominate the size (about 2 MB each) and never change once made: they
are pickled once each into `checkpoint/keyframes/<n>.pkl` and referenced from the state
(pickle's persistent ids), so a checkpoint after every step costs a few MB, not the whole
map. The planner and detector are rebuilt from the configuration on resume (they hold no
state worth keeping, and an LLM client does not pickle).

Pickle runs code on load: only resume from checkpoints your own runs wrote.
"""

from __future__ import annotations

import io
import logging
import pickle
from pathlib import Path
from typing import Any

from curiousbot.errors import CuriousbotError
from curiousbot.outputs import make_dir, write_bytes
from curiousbot.robots.base import SupportsCheckpoint
from curiousbot.slam.registration import PreparedFrame

log = logging.getLogger(__name__)

FORMAT = "curiousbot-checkpoint"
VERSION = 1
STATE_FILE = "state.pkl"


class CheckpointError(CuriousbotError):
    """A checkpoint that is missing, unreadable, or from a different run."""


class _Pickler(pickle.Pickler):
    def __init__(self, file: io.BytesIO, store: _KeyframeStore) -> None:
        super().__init__(file, protocol=pickle.HIGHEST_PROTOCOL)
        self.store = store

    def persistent_id(self, obj: Any) -> str | None:
        if isinstance(obj, PreparedFrame):
            return self.store.key_of(obj)
        return None


class _Unpickler(pickle.Unpickler):
    def __init__(self, file: io.BytesIO, store: _KeyframeStore) -> None:
        super().__init__(file)
        self.store = store

    def persistent_load(self, pid: Any) -> Any:
        return self.store.load(str(pid))


class _KeyframeStore:
    """Immutable large objects (SLAM keyframes), one file each, written once."""

    def __init__(self, directory: Path) -> None:
        self.directory = directory
        self._keys: dict[int, tuple[str, Any]] = {}  # id(obj) -> (key, obj kept alive)
        self._next = 0

    def key_of(self, obj: Any) -> str:
        known = self._keys.get(id(obj))
        if known is not None and known[1] is obj:
            return known[0]
        while (self.directory / f"{self._next}.pkl").exists():
            self._next += 1
        key = str(self._next)
        self._next += 1
        make_dir(self.directory)
        write_bytes(self.directory / f"{key}.pkl", pickle.dumps(obj, pickle.HIGHEST_PROTOCOL))
        self._keys[id(obj)] = (key, obj)
        return key

    def load(self, key: str) -> Any:
        path = self.directory / f"{key}.pkl"
        try:
            obj = pickle.loads(path.read_bytes())
        except (OSError, pickle.UnpicklingError, EOFError) as exc:
            raise CheckpointError(f"{path}: cannot read the keyframe ({exc})") from None
        self._keys[id(obj)] = (key, obj)
        return obj


class RunCheckpoint:
    """Saves and loads the checkpoint of one run folder (`DIR/checkpoint/`)."""

    def __init__(self, run_dir: Path) -> None:
        self.directory = Path(run_dir) / "checkpoint"
        self._store = _KeyframeStore(self.directory / "keyframes")

    @property
    def path(self) -> Path:
        return self.directory / STATE_FILE

    def exists(self) -> bool:
        return self.path.is_file()

    def save(self, state: dict[str, Any], robot: object, identity: dict[str, Any]) -> None:
        """Write `state` (picklable values) with the robot's own state, atomically.

        `identity` (scene, seed, planner, ...) is checked on load so that a checkpoint is
        never continued under other settings.
        """
        payload = {
            "format": FORMAT,
            "version": VERSION,
            "identity": identity,
            "state": state,
            "robot": robot.checkpoint() if isinstance(robot, SupportsCheckpoint) else None,
        }
        buffer = io.BytesIO()
        _Pickler(buffer, self._store).dump(payload)
        make_dir(self.directory)
        write_bytes(self.path, buffer.getvalue())

    def load(self, robot: object, identity: dict[str, Any]) -> dict[str, Any]:
        """The saved state; restores the robot's own state into `robot` when it has one."""
        try:
            blob = self.path.read_bytes()
        except FileNotFoundError:
            raise CheckpointError(f"{self.path}: no checkpoint to resume from") from None
        except OSError as exc:
            raise CheckpointError(f"{self.path}: cannot read ({exc})") from None
        try:
            payload = _Unpickler(io.BytesIO(blob), self._store).load()
        except CheckpointError:
            raise
        except Exception as exc:  # a truncated or foreign file: pickle raises many kinds
            raise CheckpointError(f"{self.path}: not a readable checkpoint ({exc})") from None
        if not isinstance(payload, dict) or payload.get("format") != FORMAT:
            raise CheckpointError(f"{self.path}: not a curiousbot checkpoint")
        if payload.get("version") != VERSION:
            raise CheckpointError(
                f"{self.path}: checkpoint version {payload.get('version')!r}; "
                f"this curiousbot reads version {VERSION}"
            )
        saved = payload["identity"]
        differing = sorted(k for k in {*saved, *identity} if saved.get(k) != identity.get(k))
        if differing:
            what = ", ".join(f"{k}: {saved.get(k)!r} != {identity.get(k)!r}" for k in differing)
            raise CheckpointError(
                f"{self.path}: the run was started with other settings ({what}); "
                "resume with the same ones or use a new --out"
            )
        blob_robot = payload["robot"]
        if blob_robot is not None:
            if not isinstance(robot, SupportsCheckpoint):
                raise CheckpointError(f"{self.path}: holds robot state this robot cannot take")
            robot.restore(blob_robot)
        state = payload["state"]
        assert isinstance(state, dict)
        return state
