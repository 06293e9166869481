"""The loop's look-around at a frontier stop: within the room the stops leave to turn, and
every direction within 1 rad of its center in two frames or more."""

from __future__ import annotations

import math

import numpy as np

from curiousbot.exploration import LoopConfig
from curiousbot.mapping.frontiers import FrontierConfig

FRONT_CAMERA_HFOV_RAD = math.radians(87.0)  # the sim's front camera (NOTES.md)


def test_the_look_around_turns_no_further_than_a_frontier_stop_allows() -> None:
    loop, frontiers = LoopConfig(), FrontierConfig()
    turn = (loop.viewpoint_headings - 1) / 2 * loop.viewpoint_step_rad
    assert turn <= frontiers.look_turn_rad + 1e-9


def test_every_direction_within_1_rad_shows_in_two_frames() -> None:
    # two_rooms seed 8: the low table lay 0.8-1.2 rad off the look-around's center at the
    # doorway stop; three views 0.5 rad apart showed it in one frame, and one detector
    # miss lost it for the run.
    loop = LoopConfig()
    headings = (np.arange(loop.viewpoint_headings) - (loop.viewpoint_headings - 1) / 2) * (
        loop.viewpoint_step_rad
    )
    half = FRONT_CAMERA_HFOV_RAD / 2
    directions = np.linspace(-1.0, 1.0, 201)
    frames = (np.abs(directions[:, None] - headings[None, :]) <= half).sum(axis=1)
    assert frames.min() >= 2
