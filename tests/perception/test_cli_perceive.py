"""`curiousbot perceive SCENE`: builds and writes the graph of a few rendered views."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from curiousbot.cli import app
from curiousbot.graph.io import load_graph

pytestmark = pytest.mark.sim


def test_perceive_writes_the_graph_and_prints_it(tmp_path):
    result = CliRunner().invoke(
        app, ["perceive", "check_underneath", "--out", str(tmp_path), "--views", "2", "--no-noise"]
    )
    assert result.exit_code == 0, result.output
    graph = load_graph(tmp_path / "graph.json")
    labels = sorted(n.label for n in graph.non_root_nodes())
    assert labels == ["book", "cup", "table"]
    assert "cup (id=" in result.output and "on table" in result.output
    assert (tmp_path / "graph.txt").read_text() == result.output


def test_perceive_rejects_an_unknown_scene(tmp_path):
    result = CliRunner().invoke(app, ["perceive", "no_such_scene", "--out", str(tmp_path)])
    assert result.exit_code == 2
    assert "unknown scene" in result.output
