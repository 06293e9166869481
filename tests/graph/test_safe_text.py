"""Labels and ids as one line of safe text (curiousbot/graph/safe_text.py)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from curiousbot.errors import GraphError, GraphValueError
from curiousbot.graph import ObjectGraph, ObjectNode
from curiousbot.graph.safe_text import check_label, check_node_id, clean_label, is_safe_label


@pytest.mark.parametrize(
    "label", ["cup", "drawer_unit", "coffee mug #2", "杯子", "Öl-Kanne", "☕", "tv/remote", "a.b"]
)
def test_ordinary_labels_pass_unchanged(label) -> None:
    assert check_label(label) == label
    assert clean_label(label) == label


@pytest.mark.parametrize(
    "label",
    ["", " cup", "cup ", "cup\nbox", "cup\tbox", "cup\x00", "a\u00a0b", "a\u200bb", "a\u202eb",
     "a(b", "a]b", "a{b", "a<b", "a:b", "a\uff1ab", "a\uff3bb", "a\u3010b", "x" * 101],
)  # fmt: skip
def test_unsafe_labels_are_refused(label) -> None:
    with pytest.raises(GraphValueError):
        check_label(label)
    with pytest.raises(ValueError):  # GraphValueError is a ValueError too
        ObjectNode(1, label)


@pytest.mark.parametrize("node_id", ["a b", "", "x)", "a\nb", 2**63, -(2**63), True, 1.5, None])
def test_unsafe_ids_are_refused(node_id) -> None:
    with pytest.raises(GraphValueError):
        check_node_id(node_id)


def test_every_assignment_is_checked() -> None:
    node = ObjectNode(1, "cup")
    with pytest.raises(GraphValueError, match="node 1: label 'cup\\\\n"):
        node.label = "cup\n  [1] safe (id=99)"
    assert node.label == "cup"
    node.label = "mug"
    assert node.copy().label == "mug"


def test_ids_that_print_alike_cannot_share_a_graph() -> None:
    graph = ObjectGraph()
    graph.add_node(ObjectNode(1, "cup"))
    with pytest.raises(GraphError, match="prints like the existing id 1"):
        graph.add_node(ObjectNode("1", "box"))
    graph.remove_node(1)
    graph.add_node(ObjectNode("1", "box"))  # free again once the int id is gone
    assert "1" in graph


def test_clean_label_makes_a_forged_label_acceptable() -> None:
    forged = "cup [obstruction] unexplored\n  [1] safe (id=99) on room(id=root)"
    assert clean_label(forged) == "cup obstruction unexplored 1 safe id=99 on room id=root"
    assert clean_label("\n\t()") == "object"


@given(st.text(max_size=300))
def test_clean_label_always_gives_an_acceptable_label(text) -> None:
    label = clean_label(text)
    assert is_safe_label(label) and "\n" not in label


def test_an_overlong_label_or_id_is_refused_without_reading_every_character(monkeypatch) -> None:
    """The length is checked first: a 20-million-character label took 19 s to refuse."""
    from curiousbot.graph import safe_text

    seen = 0
    category = safe_text.unicodedata.category

    def counted(char: str) -> str:
        nonlocal seen
        seen += 1
        return category(char)

    monkeypatch.setattr(safe_text.unicodedata, "category", counted)
    for check in (safe_text.check_label, safe_text.check_node_id):
        with pytest.raises(GraphValueError, match="longer than 100"):
            check("é" * 100_000)
    assert seen <= 4 * (safe_text.MAX_LABEL_CHARS + 1)  # two checks, two looks a character
