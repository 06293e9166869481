"""A short rendered sequence with drifting odometry, shared by the SLAM tests."""

from __future__ import annotations

import pytest

from curiousbot.robots.base import Frame


@pytest.fixture(scope="session")
def room_sequence() -> list[Frame]:
    """80 frames (320x240) through a textured MuJoCo room, odometry drifting (seed 0)."""
    from synthetic_room import SyntheticRoom, frames

    room = SyntheticRoom(seed=0, width=320, height=240)
    try:
        return list(frames(room, n_frames=80, seed=0))
    finally:
        room.close()
