"""Robot contacts as events: the classes of what is touched, and debouncing."""

from __future__ import annotations

from pathlib import Path

import mujoco
import pytest

from curiousbot.sim.contacts import ContactClass, RobotPart, contact_class

SCENES = Path(__file__).parents[1] / "robots" / "scenes"

pytestmark = pytest.mark.sim


@pytest.fixture
def world_for():
    from curiousbot.sim import load_scene
    from curiousbot.sim.world import SimWorld

    worlds = []

    def make(name: str, seed: int = 0):
        path = SCENES / f"{name}.yaml" if (SCENES / f"{name}.yaml").exists() else name
        worlds.append(SimWorld.from_scene(load_scene(path, seed=seed)))
        return worlds[-1]

    yield make
    for world in worlds:
        world.close()


def test_fixed_furniture_is_what_has_no_free_joint(world_for):
    from curiousbot.sim.contacts import ContactMonitor

    for scene in ("household", "push_boxes", "open_drawers", "lift_cloth"):
        world = world_for(scene)
        classes = ContactMonitor(world).classes()
        for obj in world.objects.values():
            kind = classes[obj.name]
            assert kind == contact_class(obj.category)
            if kind is ContactClass.FIXED_FURNITURE:
                assert obj.free_joint is None, obj.name
            if kind is ContactClass.MOVABLE_FURNITURE:
                assert obj.free_joint is not None, obj.name
        assert classes["floor"] is ContactClass.FLOOR
        walls = [n for n, k in classes.items() if k is ContactClass.WALL]
        assert walls and all(n.startswith(("wall_", "partition_")) for n in walls)
    assert contact_class("sofa").is_fixed and contact_class("chair").is_furniture
    assert not contact_class("chair").is_fixed and not contact_class("toy").is_furniture


def test_a_flickering_contact_is_one_event_and_a_new_touch_another(world_for):
    """The base is placed against the cabinet and away again (no stepping): apart for less
    than the debounce time continues the event, longer starts a new one."""
    from curiousbot.sim.contacts import ContactMonitor

    world = world_for("door")  # cabinet front at x = 3.475 m, robot base at x = 1.0 m
    model, data = world.model, world.data
    base_x = model.joint("robot/base_x").qposadr[0]
    monitor = ContactMonitor(world)
    debounce = monitor.config.debounce_s

    def base_events():
        return [e for e in monitor.events if e.part is RobotPart.BASE]

    def at(time_s: float, offset_m: float) -> None:
        data.time = time_s
        data.qpos[base_x] = offset_m
        mujoco.mj_forward(model, data)
        monitor.update()

    at(1.0, 0.0)
    assert monitor.events == [] and monitor.touching() == {}
    at(1.1, 2.0)  # legs and body into the cabinet's front
    assert set(monitor.touching(RobotPart.BASE)) == {"cabinet"}
    fixed = (ContactClass.FIXED_FURNITURE, ContactClass.WALL)
    assert set(monitor.touching(classes=fixed)) == {"cabinet"}
    assert monitor.touching(classes=(ContactClass.OBJECT,)) == {}
    at(1.1 + debounce / 2, 0.0)  # apart, briefly
    at(1.1 + debounce, 2.0)  # back: the same event
    assert len(base_events()) == 1
    at(1.2 + debounce, 0.0)
    at(1.3 + 3 * debounce, 0.0)  # apart long enough: the event has ended
    at(1.4 + 3 * debounce, 2.0)
    assert len(base_events()) == 2
    first, second = base_events()
    assert (first.part, first.other, first.other_class) == (
        RobotPart.BASE,
        "cabinet",
        ContactClass.FIXED_FURNITURE,
    )
    assert first.end_s == pytest.approx(1.1 + debounce) and second.start_s > first.end_s
    assert first.peak_force_n > 0
    summary = monitor.summary()
    assert summary.count(RobotPart.BASE, ContactClass.FIXED_FURNITURE) == 2
    assert summary.by_other["cabinet"]["base"] == 2
    assert summary.total == len(monitor.events) == 2 + summary.count(RobotPart.ARM)
    state = monitor.state_dict()
    again = ContactMonitor(world)
    again.load_state_dict(state)
    assert again.events == monitor.events and again.touching() == monitor.touching()
