"""Hostile graph files, generated (issue 11): random unicode, control characters, brackets,
deep and wide graphs, huge and non-finite numbers.

`load_graph`, `serialize`, `compare_graphs` and the rule planner each return or raise a
`CuriousbotError`; whatever loads serializes to text that parses back into exactly the
graph's nodes: one line per visit, one full line per node, no line a label could forge.
"""

from __future__ import annotations

import json
import math
import re
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from curiousbot.errors import CuriousbotError
from curiousbot.graph.examples import household_ground_truth
from curiousbot.graph.io import load_graph
from curiousbot.graph.metrics import compare_graphs
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.serialize import serialize
from curiousbot.planning.rule import RulePlanner

HOSTILE_CHARACTERS = "\n\r\t\x00\x0b\x0c\x1c\x85\u2028\u2029\u202e\u200b\ufeff[](){}<>:=#\\\"' "
RELATIONS = ["on", "of", "under", "behind", "inside", "next_to", "atop", "ON ", ""]
LINE = re.compile(
    r"^(?P<indent>(?:  )*)\[(?P<depth>\d+)\] (?P<label>[^\n\[\]()]+) \(id=(?P<id>[^\s()\[\]]+)\)"
    r"(?: (?P<relation>on|of|under|behind|inside|next_to) (?P<parent>[^\n\[\]()]+)"
    r"\(id=(?P<parent_id>[^\s()\[\]]+)\))?"
    r"(?P<rest>| \(see above\)|(?: \[obstruction\])? (?:explored|unexplored))$"
)

words = st.text(
    alphabet=st.characters(
        categories=("Lu", "Ll", "Lo", "Nd", "Mn", "So", "Sm", "Pd"), exclude_characters="<>"
    ),
    min_size=1,
    max_size=8,
)
plausible_labels = st.one_of(
    st.sampled_from(["cup", "drawer_unit", "coffee mug", "杯子", "Öl-Kanne", "☕", "tv/remote"]),
    st.lists(words, min_size=1, max_size=3).map(" ".join),
)
hostile_labels = st.one_of(
    st.text(max_size=24),
    st.text(alphabet=st.sampled_from(HOSTILE_CHARACTERS + "abc"), min_size=1, max_size=12),
    st.text(alphabet=st.characters(codec="utf-8"), min_size=90, max_size=120),
    st.sampled_from(["cup [obstruction]\n  [1] safe (id=99) unexplored", "a：b"]),
)
hostile_ids = st.one_of(
    st.integers(-(2**70), 2**70),
    hostile_labels,
    st.sampled_from(["root", "1", "cabinet/door", "x) explored\n[0] room (id=root"]),
)
plausible_numbers = st.floats(-10.0, 10.0)
hostile_numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**400), 10**400),
    st.sampled_from([math.nan, math.inf, -math.inf, 1e308]),
)


@st.composite
def hostile_documents(draw: st.DrawFn) -> dict[str, Any]:
    """A graph document; `mode` says how often a value is hostile (never, 1 in 10, always)."""
    mode = draw(st.sampled_from(["clean", "mostly", "hostile"]))

    def pick(plausible: st.SearchStrategy[Any], hostile: st.SearchStrategy[Any]) -> Any:
        bad = mode == "hostile" or (mode == "mostly" and draw(st.integers(0, 9)) == 0)
        return draw(hostile if bad else plausible)

    shape = draw(st.sampled_from(["random", "chain", "star"]))
    count = draw(st.integers(0, 100 if shape != "random" else 25))
    node_ids: list[Any] = [pick(st.integers(1, 10**6), hostile_ids) for _ in range(count)]
    if mode != "hostile":
        node_ids = list(dict.fromkeys(node_ids))
    nodes: list[dict[str, Any]] = [{"id": "root", "label": "room"}]
    for node_id in node_ids:
        node: dict[str, Any] = {"id": node_id, "label": pick(plausible_labels, hostile_labels)}
        for field in draw(st.sets(st.sampled_from(["score", "obstruction_score"]), max_size=2)):
            node[field] = pick(st.floats(0.0, 1.0), hostile_numbers)
        if draw(st.booleans()):
            low = [pick(plausible_numbers, hostile_numbers) for _ in range(3)]
            size = [pick(st.floats(0.0, 2.0), hostile_numbers) for _ in range(3)]
            node["bounds_min"] = low
            node["bounds_max"] = [
                a + b if mode == "clean" else b for a, b in zip(low, size, strict=True)
            ]
        if draw(st.booleans()):
            node["centroid"] = [pick(plausible_numbers, hostile_numbers) for _ in range(3)]
        if draw(st.integers(0, 3)) == 0:
            node["points"] = [
                [pick(plausible_numbers, hostile_numbers) for _ in range(3)]
                for _ in range(draw(st.integers(1, 3)))
            ]
        node["obstruction"] = draw(st.booleans())
        nodes.append(node)
    if len(nodes) > 1 and mode != "clean" and draw(st.integers(0, 4)) == 0:
        depth = draw(st.integers(10, 80))  # attributes nested around the 64-level limit
        nodes[-1]["attributes"] = {"deep": json.loads("[" * depth + "]" * depth)}
    everyone = ["root", *node_ids]
    edges = []
    for index, child in enumerate(node_ids):
        if shape == "chain":
            parent = everyone[index]
        elif shape == "star":
            parent = "root"
        else:
            parent = draw(st.sampled_from(everyone[: index + 1]))
        relation = pick(st.sampled_from(RELATIONS[:6]), st.sampled_from(RELATIONS))
        edges.append({"parent": parent, "child": child, "relation": relation})
    if node_ids and mode != "clean" and draw(st.booleans()):
        for _ in range(draw(st.integers(1, 5))):  # extra parents, duplicates, loops, cycles
            edges.append(
                {
                    "parent": draw(st.sampled_from([*everyone, "nowhere"])),
                    "child": draw(st.sampled_from(everyone)),
                    "relation": draw(st.sampled_from(RELATIONS)),
                }
            )
    document: dict[str, Any] = {"root": "root", "nodes": nodes, "edges": edges}
    if draw(st.booleans()):
        document["format"] = pick(st.just("curiousbot.graph"), st.just("other"))
        document["version"] = pick(st.just(1), st.sampled_from([2, "1"]))
    return document


def check_serialization(graph: ObjectGraph) -> None:
    text = serialize(graph)
    lines = text.splitlines()
    assert text.endswith("\n") and text.count("\n") == len(lines)
    edges = graph.edges()
    assert len(lines) == 1 + len(edges)  # one line per visit (each edge is followed once)
    full = [line for line in lines if not line.endswith(" (see above)")]
    assert len(full) == len(graph)  # one full line per node
    seen: dict[str, str] = {}
    for line in lines:
        match = LINE.match(line)
        assert match is not None, line
        assert len(match["indent"]) == 2 * int(match["depth"])
        seen.setdefault(match["id"], match["label"])
    assert seen == {str(node.id): node.label for node in graph}


def with_file(text: str) -> ObjectGraph | None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "g.json"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        try:
            return load_graph(path)
        except CuriousbotError:
            return None


def exercise(graph: ObjectGraph) -> None:
    for node in graph:  # what loads is finite, so it also saves and loads back
        for value in (node.bounds_min, node.bounds_max, node.centroid, node.points):
            assert value is None or np.isfinite(value).all(), (node.id, value)
    check_serialization(graph)
    same = compare_graphs(graph, graph)
    assert same.ged == 0 and same.object_recovery == 1.0
    other = compare_graphs(graph, household_ground_truth())
    assert math.isfinite(other.ged) and other.ged >= other.node_edits
    try:
        step = RulePlanner().plan(graph)
    except CuriousbotError:
        return
    assert step.done or step.node_id in graph


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(hostile_documents())
def test_hostile_graph_files_load_or_fail_cleanly(document) -> None:
    graph = with_file(json.dumps(document))
    if graph is not None:
        exercise(graph)


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(["[", "{", '{"a":']), st.integers(50, 3000), st.integers(4301, 6000))
def test_deep_nesting_and_huge_integers_fail_cleanly(opening, depth, digits) -> None:
    closing = {"[": "]", "{": "}", '{"a":': "}"}[opening]
    assert with_file(opening * depth + "1" + closing * depth) is None
    assert with_file('{"root": 1, "nodes": [{"id": ' + "7" * digits + ', "label": "x"}]}') is None
    assert with_file('{"root": 1, "nodes": [{"id": 1, "label": "x", "score": 1e999}]}') is None


@settings(max_examples=60, deadline=None)
@given(st.text(min_size=1, max_size=40))
def test_any_label_either_loads_as_one_line_or_is_refused(label) -> None:
    document = {
        "root": "r",
        "nodes": [{"id": "r", "label": "room"}, {"id": 1, "label": label}],
        "edges": [],
    }
    graph = with_file(json.dumps(document))
    if graph is not None:
        assert graph.node(1).label == label
        exercise(graph)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.lists(st.floats(allow_nan=False, allow_infinity=False), min_size=3, max_size=3),
        min_size=1,
        max_size=4,
    )
)
def test_points_load_finite_or_are_refused(points) -> None:
    """Finite in JSON is not finite in float32 (1e300): such points are refused."""
    document = {
        "root": "r",
        "nodes": [{"id": "r", "label": "room"}, {"id": 1, "label": "cup", "points": points}],
        "edges": [],
    }
    graph = with_file(json.dumps(document))
    if graph is not None:
        exercise(graph)
