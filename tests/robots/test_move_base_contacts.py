"""`move_base` stops soon after the base presses on fixed furniture, still pushes movable
furniture, and stops when a push stalls; the contact monitor sees each."""

from __future__ import annotations

import pytest

from curiousbot.robots.base import SE2Pose
from curiousbot.sim.contacts import ContactClass, RobotPart

from .helpers import SCENES, noiseless_robot

pytestmark = pytest.mark.sim


@pytest.fixture
def world_for():
    from curiousbot.sim import load_scene
    from curiousbot.sim.world import SimWorld

    worlds = []

    def make(name: str):
        worlds.append(SimWorld.from_scene(load_scene(SCENES / f"{name}.yaml", seed=0)))
        return worlds[-1]

    yield make
    for world in worlds:
        world.close()


def test_move_base_stops_soon_after_pressing_on_fixed_furniture(world_for):
    world = world_for("door")
    robot = noiseless_robot(world, width=32, height=24)
    result = robot.move_base(SE2Pose(3.6, 1.75, 0.0))  # the cabinet's front is at 3.475 m
    assert not result.success
    assert result.message.startswith("blocked: base pressed against 'cabinet' (fixed_furniture")
    (event,) = robot.contacts.events
    assert event.part is RobotPart.BASE and event.other == "cabinet"
    stopped_at = float(world.data.time)
    assert stopped_at - event.start_s < 0.5  # not the 20 s timeout
    held = robot.true_base_pose()
    for _ in range(50):  # 0.5 s later the base has not pressed on
        robot._tick()
    assert abs(robot.true_base_pose().x - held.x) < 0.02
    assert robot.move_base(SE2Pose(2.0, 1.75, 0.0)).success  # and it can drive away


def test_move_base_still_pushes_a_chair_and_stalls_when_it_is_stuck(world_for):
    world = world_for("chair")  # the chair at x = 2.6 m, the east wall at 4.5 m
    robot = noiseless_robot(world, width=32, height=24)
    before = world.body_pose("chair")[:2, 3].copy()
    chair = world.model.body("chair").id
    assert world.data.body_awake[chair] == 0  # at rest it sleeps (WorldConfig.sleep) ...
    result = robot.move_base(SE2Pose(2.6, 1.5, 0.0))
    assert result.success, result.message
    assert world.body_pose("chair")[0, 3] - before[0] > 0.3  # ... the base's push wakes it
    classes = {(e.part, e.other_class) for e in robot.contacts.events}
    assert (RobotPart.BASE, ContactClass.MOVABLE_FURNITURE) in classes
    assert not any(e.other_class.is_fixed for e in robot.contacts.events)
    # on towards the wall: the chair jams against it and the base stalls behind it
    result = robot.move_base(SE2Pose(4.2, 1.5, 0.0))
    assert not result.success
    assert result.message.startswith("blocked: base stalled against 'chair'"), result.message
    assert result.duration_s < 10.0


def test_move_base_stops_when_a_goal_just_behind_a_wall_leaves_it_pressing(world_for):
    """A goal 6 cm too close to the west wall: the setpoint stops 6 cm into the wall, so the
    base never trails far; it stands still against the wall, and that is blocked too."""
    world = world_for("door")
    robot = noiseless_robot(world, width=32, height=24)
    half_length = 0.55  # the body box meets the walls (the legs skip them)
    result = robot.move_base(SE2Pose(half_length - 0.06, 1.75, 0.0))
    assert not result.success
    assert result.message.startswith("blocked: base pressed against 'wall_west' (wall"), result
    assert result.duration_s < 3.0  # about 1 s of driving, not the 20 s timeout
    assert 0.04 < result.position_error_m < 0.08
