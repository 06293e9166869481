"""The registry of object kinds: one module per category, each record consistent."""

from __future__ import annotations

import importlib
import pkgutil

import pytest

from curiousbot import categories as cat
from curiousbot.errors import SceneError
from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import Skill
from curiousbot.sim import objects
from curiousbot.sim.objects import OBJECT_KINDS, object_kind
from curiousbot.sim.objects.kind import CategoryDefaults, ObjectKind, beneath
from curiousbot.sim.scene import HOSTS, SUPPORTS


def test_each_kind_is_the_module_named_after_its_category() -> None:
    modules = {}
    for info in pkgutil.iter_modules(objects.__path__):
        kind = getattr(importlib.import_module(f"{objects.__name__}.{info.name}"), "KIND", None)
        if kind is not None:
            modules[info.name] = kind.category
    assert modules == {category: category for category in OBJECT_KINDS}


def test_the_kinds_are_the_shared_vocabulary_in_its_order() -> None:
    assert tuple(OBJECT_KINDS) == cat.FURNITURE + cat.SMALL_OBJECTS
    assert tuple(c for c, kind in OBJECT_KINDS.items() if kind.small) == cat.SMALL_OBJECTS


def test_hosts_hide_by_the_relation_their_skill_reveals() -> None:
    revealing = {c: kind.revealed_by for c, kind in OBJECT_KINDS.items() if kind.hides}
    assert revealing == {
        cat.CABINET: Skill.OPEN,
        cat.DRAWER_UNIT: Skill.OPEN,
        cat.BOX: Skill.FLIP,
        cat.CLOTH: Skill.LIFT,
        cat.CHAIR: Skill.PUSH,
        cat.TABLE: Skill.SIT,
        cat.LARGE_BOX: Skill.PUSH,
    }
    assert HOSTS == {
        "inside": (cat.CABINET, cat.DRAWER_UNIT, cat.BOX),
        "under": (cat.CLOTH, cat.TABLE),
        "behind": (cat.CHAIR, cat.LARGE_BOX),
    }
    assert SUPPORTS == (cat.TABLE, cat.SHELF)


def _build(ctx, obj):  # never called: the records below are refused before any build
    raise AssertionError


DEFAULTS = CategoryDefaults((0.5, 0.5, 0.5), 1.0, (0.5, 0.5, 0.5))


def test_an_incomplete_or_inconsistent_host_record_is_refused() -> None:
    with pytest.raises(ValueError, match="needs hides, revealed_by, place_hidden and reveal"):
        ObjectKind("crate", DEFAULTS, _build, hides=Relation.INSIDE, revealed_by=Skill.OPEN)
    with pytest.raises(ValueError, match="open reveals what lies inside, not under"):
        ObjectKind(
            "crate",
            DEFAULTS,
            _build,
            hides=Relation.UNDER,
            revealed_by=Skill.OPEN,
            place_hidden=beneath,
            reveal=lambda world, host, hidden, config: None,  # type: ignore[arg-type,return-value]
        )


def test_an_unknown_kind_names_the_valid_ones() -> None:
    with pytest.raises(SceneError, match=r"no object kind 'fridge'; valid: cabinet, drawer_unit"):
        object_kind("fridge")


def test_parts_carry_their_labels() -> None:
    from curiousbot.sim.scene import load_scene

    dresser = next(o for o in load_scene("open_drawers").objects if o.category == cat.DRAWER_UNIT)
    kind = object_kind(dresser.category)
    assert kind.part_label(dresser, dresser.name) == cat.DRAWER_UNIT
    assert kind.part_label(dresser, f"{dresser.name}/drawer_1") == cat.DRAWER
    assert kind.part_label(dresser, f"{dresser.name}/drawer_1/handle") == cat.HANDLE
    with pytest.raises(KeyError, match="no part"):
        kind.part_label(dresser, f"{dresser.name}/drawer_9")


def test_what_a_robot_contact_counts_as_comes_from_the_kind_record(monkeypatch) -> None:
    """Fixed and movable furniture are fields of the records (adding a kind stays one
    file): the contact monitor classes a new kind by its record."""
    from curiousbot.sim.contacts import ContactClass, contact_class

    furniture = {c: kind.furniture for c, kind in OBJECT_KINDS.items() if kind.furniture}
    assert furniture == {
        cat.CABINET: "fixed",
        cat.DRAWER_UNIT: "fixed",
        cat.TABLE: "fixed",
        cat.SOFA: "fixed",
        cat.SHELF: "fixed",
        cat.BLANKET: "fixed",
        cat.CHAIR: "movable",
        cat.LARGE_BOX: "movable",
    }
    crate = ObjectKind("crate", DEFAULTS, _build, furniture="movable")
    monkeypatch.setitem(OBJECT_KINDS, "crate", crate)
    assert contact_class("crate") is ContactClass.MOVABLE_FURNITURE
    assert contact_class("toy") is ContactClass.OBJECT
