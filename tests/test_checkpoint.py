"""Run checkpoints: round trip, keyframes stored once, refusals with clear messages."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

from curiousbot.checkpoint import CheckpointError, RunCheckpoint
from curiousbot.robots.base import CameraIntrinsics, Frame
from curiousbot.slam import SlamConfig
from curiousbot.slam.registration import prepare


class Restorable:
    """A robot stand-in that can checkpoint itself (as the sim robot does)."""

    def __init__(self, value: int) -> None:
        self.value = value

    def checkpoint(self) -> bytes:
        return pickle.dumps(self.value)

    def restore(self, checkpoint: bytes) -> None:
        self.value = pickle.loads(checkpoint)


def frame(seed: int) -> Frame:
    rng = np.random.default_rng(seed)
    intrinsics = CameraIntrinsics.from_fov(64, 48, 1.2)
    depth = rng.uniform(1.0, 2.0, (48, 64)).astype(np.float32)
    rgb = rng.integers(0, 255, (48, 64, 3), dtype=np.uint8)
    return Frame(rgb, depth, intrinsics, 0.0, np.eye(4))


IDENTITY = {"scene": "s", "seed": 0}


def test_state_and_robot_come_back(tmp_path: Path) -> None:
    store = RunCheckpoint(tmp_path)
    assert not store.exists()
    store.save({"steps": 3, "records": [{"index": 1}]}, Restorable(7), IDENTITY)
    robot = Restorable(0)
    state = RunCheckpoint(tmp_path).load(robot, IDENTITY)
    assert state == {"steps": 3, "records": [{"index": 1}]}
    assert robot.value == 7


def test_keyframes_are_written_once_and_shared(tmp_path: Path) -> None:
    config = SlamConfig().registration
    keyframes = [prepare(frame(i), config) for i in range(3)]
    store = RunCheckpoint(tmp_path)
    store.save({"keyframes": keyframes[:2]}, object(), IDENTITY)
    files = sorted((tmp_path / "checkpoint" / "keyframes").iterdir())
    assert len(files) == 2
    stamps = {f.name: f.stat().st_mtime_ns for f in files}
    store.save({"keyframes": keyframes}, object(), IDENTITY)  # one more, two known
    files = sorted((tmp_path / "checkpoint" / "keyframes").iterdir())
    assert len(files) == 3
    assert all(f.stat().st_mtime_ns == stamps[f.name] for f in files if f.name in stamps)
    state_size = (tmp_path / "checkpoint" / "state.pkl").stat().st_size
    assert state_size < 10_000  # the state holds references, not the keyframes
    loaded = RunCheckpoint(tmp_path).load(object(), IDENTITY)["keyframes"]
    assert len(loaded) == 3
    np.testing.assert_array_equal(loaded[2].depth_m, keyframes[2].depth_m)


def test_other_settings_are_refused(tmp_path: Path) -> None:
    RunCheckpoint(tmp_path).save({}, object(), IDENTITY)
    with pytest.raises(CheckpointError, match=r"seed: 0 != 1"):
        RunCheckpoint(tmp_path).load(object(), {"scene": "s", "seed": 1})


def test_missing_and_broken_checkpoints_are_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(CheckpointError, match="no checkpoint to resume from"):
        RunCheckpoint(tmp_path).load(object(), IDENTITY)
    (tmp_path / "checkpoint").mkdir()
    (tmp_path / "checkpoint" / "state.pkl").write_bytes(b"not a pickle")
    with pytest.raises(CheckpointError, match="not a readable checkpoint"):
        RunCheckpoint(tmp_path).load(object(), IDENTITY)


def test_robot_state_needs_a_robot_that_takes_it(tmp_path: Path) -> None:
    RunCheckpoint(tmp_path).save({}, Restorable(1), IDENTITY)
    with pytest.raises(CheckpointError, match="cannot take"):
        RunCheckpoint(tmp_path).load(object(), IDENTITY)
