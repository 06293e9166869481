import json

from typer.testing import CliRunner

from curiousbot.cli import app
from curiousbot.graph.examples import household_ground_truth, household_prediction
from curiousbot.graph.io import save_graph

runner = CliRunner()


def test_serialize_and_metrics_commands(tmp_path) -> None:
    pred = save_graph(household_prediction(), tmp_path / "pred.json")
    gt = save_graph(household_ground_truth(), tmp_path / "gt.json")
    result = runner.invoke(app, ["serialize", str(pred)])
    assert result.exit_code == 0
    assert result.output.splitlines()[0] == "[0] room (id=root)"
    assert "  [1] table (id=5) on room(id=root) [obstruction] unexplored" in result.output
    result = runner.invoke(app, ["metrics", "--pred", str(pred), "--gt", str(gt)])
    assert result.exit_code == 0
    data = json.loads(result.output)
    assert data["ged"] == 3 and data["object_recovery"] == 0.9


def test_bad_files_give_one_line_and_exit_2(tmp_path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"root": 1, "nodes": [{"id": 1, "label": "room"}], "edges": [{"parent": 1}]}')
    for args in (["serialize", str(bad)], ["metrics", "--pred", str(bad), "--gt", str(bad)]):
        result = runner.invoke(app, args)
        assert result.exit_code == 2
        assert "Traceback" not in result.output
        lines = result.output.strip().splitlines()
        assert len(lines) == 1 and "edges[0].child: Field required" in lines[0]
    result = runner.invoke(app, ["serialize", str(tmp_path / "missing.json")])
    assert result.exit_code == 2 and "file not found" in result.output


def test_demo_writes_its_files(tmp_path) -> None:
    result = runner.invoke(app, ["demo", "--out", str(tmp_path)])
    assert result.exit_code == 0
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["ged"] == 3
    assert (tmp_path / "graph.txt").read_text().startswith("[0] room (id=root)")
