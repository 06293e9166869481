"""Fixtures for the robot tests."""

from __future__ import annotations

import pytest


@pytest.fixture
def cabinet_world():
    from curiousbot.sim import load_scene
    from curiousbot.sim.world import SimWorld

    from .helpers import SCENES

    world = SimWorld.from_scene(load_scene(SCENES / "door.yaml", seed=0))
    yield world
    world.close()
