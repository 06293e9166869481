"""Label -> category -> skill resolution."""

from __future__ import annotations

import pytest

from curiousbot import categories
from curiousbot.planning import AFFORDANCES, SKILLS, SYNONYMS, Affordances
from curiousbot.planning.affordances import EXACT_SYNONYMS


def test_every_known_label_resolves_to_itself() -> None:
    affordances = Affordances()
    for label in categories.ALL_LABELS:
        assert affordances.category(label) == label


@pytest.mark.parametrize(
    ("label", "category"),
    [
        ("Cupboard", "cabinet"),
        ("chest of drawers", "drawer_unit"),
        ("knob", "handle"),
        ("towels", "cloth"),
        ("Office-Chair", "chair"),
        ("wooden cabinet", "cabinet"),
        ("big red stool", "chair"),
        ("boxes", "box"),
        ("cabinnet", "cabinet"),
        ("teddy bear", "toy"),
        ("shelves", "shelf"),
        ("bookshelves", "shelf"),
        ("Book Shelves", "shelf"),
        ("clothes", "cloth"),
        ("mugs", "cup"),
        ("wine glass", "cup"),
        ("glass", "cup"),
        ("can", "bottle"),
        ("soda can", "bottle"),
        ("trash can", None),
        ("garbage cans", None),
        ("glasses", None),
        ("magnifying glass", None),
        ("pull-up bar", None),
        ("baking sheet", None),
        ("bed sheet", "cloth"),
        ("spaceship", None),
        ("", None),
    ],
)
def test_unknown_labels_map_to_the_nearest_known_category(label, category) -> None:
    assert Affordances().category(label) == category


def test_skill_table_covers_every_skill_and_uses_known_names() -> None:
    assert set(AFFORDANCES.values()) == set(SKILLS)
    known = set(categories.ALL_LABELS)
    assert set(AFFORDANCES) <= known and set(SYNONYMS.values()) <= known
    assert set(EXACT_SYNONYMS.values()) <= known
    affordances = Affordances()
    assert affordances.skill_for("sofa") is None and affordances.skill_for("shelf") is None
    assert affordances.skill_for("large box") == "push"
    assert affordances.skill_for("dresser") == "open"


def test_a_trash_can_is_not_a_collect_target() -> None:
    affordances = Affordances()
    assert affordances.skill_for("trash can") is None
    assert affordances.skill_for("can") == "collect"
    assert affordances.skill_for("reading glasses") is None


def test_a_users_synonym_overrides_an_exact_only_word() -> None:
    affordances = Affordances(extra_synonyms={"glass": "bottle", "trash can": "box"})
    assert affordances.category("glass") == "bottle"
    assert affordances.skill_for("trash can") == "flip"
