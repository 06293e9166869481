import json
from pathlib import Path

import numpy as np
import pytest

from curiousbot.errors import GraphFormatError
from curiousbot.graph import ObjectGraph, ObjectNode
from curiousbot.graph.examples import household_ground_truth
from curiousbot.graph.io import graph_from_dict, graph_to_dict, load_graph, save_graph


def test_round_trip_is_exact(tmp_path) -> None:
    rng = np.random.default_rng(0)
    g = household_ground_truth()
    g.add_node(
        ObjectNode(
            7,
            "ball",
            score=0.123456789,
            points=rng.normal(size=(50, 3)),
            normal=[0.0, 0.0, 1.0],
            obstruction=True,
            obstruction_score=0.4,
            unknown_volume_m3=0.0125,
            num_observations=4,
            attributes={"color": "red", "seen_at": [1.5, 2.5]},
        ),
        "table",
        "on",
    )
    path = save_graph(g, tmp_path / "g.json")
    loaded = load_graph(path)
    assert graph_to_dict(loaded) == graph_to_dict(g)
    np.testing.assert_array_equal(loaded.node(7).points, g.node(7).points)
    assert loaded.node(7).points.dtype == np.float32
    assert isinstance(loaded.node(7).id, int) and loaded.node("table").id == "table"
    assert not list(tmp_path.glob(".*tmp"))  # atomic write left no temp file


def test_points_are_stored_compactly(tmp_path) -> None:
    g = ObjectGraph()
    g.add_node(ObjectNode(1, "box", points=np.zeros((1000, 3))))
    size = save_graph(g, tmp_path / "g.json").stat().st_size
    assert size < 1000 * 3 * 4 * 1.5  # base64 float32, not decimal text


def test_plain_lists_and_unknown_fields_are_accepted() -> None:
    data = {
        "root": 0,
        "generator": "another tool",
        "nodes": [
            {"id": 0, "label": "room"},
            {"id": 1, "label": "cup", "points": [[0, 0, 0], [1, 1, 1]], "colour": "blue"},
        ],
        "edges": [{"parent": 0, "child": 1, "relation": "ON", "weight": 3}],
    }
    g = graph_from_dict(data)
    assert g.node(1).attributes["colour"] == "blue"
    assert len(g.node(1).points) == 2 and g.parents(1)[0][0] == 0


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ([], "expected a JSON object"),
        ({"nodes": []}, "root: Field required"),
        ({"root": "r", "nodes": [{"id": "r"}]}, r"nodes\[0\].label: Field required"),
        ({"root": "r", "nodes": [{"id": "x", "label": "room"}]}, "root: no node with id 'r'"),
        (
            {"root": "r", "nodes": [{"id": "r", "label": "room"}, {"id": "r", "label": "cup"}]},
            r"nodes\[1\].id: duplicate",
        ),
        (
            {"root": "r", "nodes": [{"id": "r", "label": "room", "explored": "maybe"}]},
            r"nodes\[0\].explored",
        ),
        (
            {
                "root": "r",
                "nodes": [{"id": "r", "label": "room"}],
                "edges": [{"parent": "r", "child": "q", "relation": "on"}],
            },
            r"edges\[0\].child: no node with id 'q'",
        ),
        (
            {
                "root": "r",
                "nodes": [{"id": "r", "label": "room"}, {"id": 1, "label": "cup"}],
                "edges": [{"parent": "r", "child": 1, "relation": "atop"}],
            },
            r"edges\[0\].relation: unknown relation 'atop'; valid: on, of, under",
        ),
        (
            {
                "root": "r",
                "nodes": [
                    {"id": "r", "label": "room"},
                    {"id": 1, "label": "cup", "points": {"shape": [2, 3], "data": "AAAA"}},
                ],
            },
            r"nodes\[1\].points.data: 3 bytes do not hold 2x3",
        ),
        (
            {
                "root": "r",
                "nodes": [
                    {"id": "r", "label": "room"},
                    {"id": 1, "label": "a"},
                    {"id": 2, "label": "b"},
                ],
                "edges": [
                    {"parent": 1, "child": 2, "relation": "on"},
                    {"parent": 2, "child": 1, "relation": "on"},
                ],
            },
            r"edges\[1\]: .*cycle",
        ),
    ],
)
def test_malformed_input_names_the_field(data, message) -> None:
    with pytest.raises(GraphFormatError, match=message):
        graph_from_dict(data)


def test_load_errors_name_the_file(tmp_path) -> None:
    with pytest.raises(GraphFormatError, match="file not found"):
        load_graph(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(GraphFormatError, match=r"bad.json: not valid JSON \(line 1"):
        load_graph(bad)
    bad.write_text(json.dumps({"root": 1, "nodes": [{"id": 1}]}))
    with pytest.raises(GraphFormatError, match=r"bad.json: nodes\[0\].label"):
        load_graph(bad)


def test_a_graph_file_over_the_size_limit_is_refused_unread(tmp_path, monkeypatch) -> None:
    """Graph files are read up to `MAX_GRAPH_FILE_BYTES` (`serialize /dev/zero` read until
    memory ran out); beyond it, one error naming the file."""
    import curiousbot.graph.io as graph_io

    path = save_graph(
        graph_from_dict({"root": 0, "nodes": [{"id": 0, "label": "room"}]}), tmp_path / "g.json"
    )
    monkeypatch.setattr(graph_io, "MAX_GRAPH_FILE_BYTES", len(path.read_bytes()))
    assert len(load_graph(path)) == 1  # at the limit: read
    limit = graph_io.MAX_GRAPH_FILE_BYTES
    path.write_text(path.read_text() + " ")
    with pytest.raises(GraphFormatError, match=rf"g.json: larger than {limit} bytes; not a graph"):
        load_graph(path)
    if Path("/dev/zero").exists():
        with pytest.raises(GraphFormatError, match=rf"^/dev/zero: larger than {limit} bytes"):
            load_graph("/dev/zero")
