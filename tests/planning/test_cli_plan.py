"""`curiousbot plan G.json` prints the next step as JSON; bad input exits with code 2."""

from __future__ import annotations

import base64
import io
import json

import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from curiousbot.cli import app
from curiousbot.graph.io import save_graph

from . import graphs
from .conftest import SECRET_KEY
from .fake_llm_server import Turn

runner = CliRunner()


def test_plan_prints_the_rule_step(tmp_path) -> None:
    path = save_graph(graphs.household(), tmp_path / "g.json")
    result = runner.invoke(app, ["plan", str(path)])
    assert result.exit_code == 0, result.output
    step = json.loads(result.stdout)
    assert (step["skill"], step["node_id"], step["planner"]) == ("push", 5, "rule")
    result = runner.invoke(app, ["plan", str(path), "--planner", "heuristic"])
    assert json.loads(result.stdout)["node_id"] == 10
    result = runner.invoke(app, ["plan", str(path), "--robot-xy=-0.3,-1.8"])
    assert json.loads(result.stdout)["node_id"] == 11


def test_plan_with_llm_prints_step_and_record(tmp_path, llm_server, monkeypatch) -> None:
    server = llm_server([Turn('{"skill": "sit", "node_id": 3, "reason": "table"}')])
    monkeypatch.setenv("CURIOUSBOT_LLM_API_KEY", SECRET_KEY)
    path = save_graph(graphs.household(), tmp_path / "g.json")
    args = [
        "plan",
        str(path),
        "--planner",
        "llm",
        "--base-url",
        server.base_url,
        "--model",
        "m",
        "--examples",
        "2",
    ]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert (out["skill"], out["node_id"], out["planner"]) == ("sit", 3, "llm")
    assert out["record"]["outcome"] == "ok" and out["record"]["examples"] == 2
    assert len(server.requests[0]["messages"]) == 1 + 2 * 2 + 1
    assert SECRET_KEY not in result.output


def test_plan_bad_input_is_a_one_line_error(tmp_path, monkeypatch) -> None:
    for name in (
        "CURIOUSBOT_LLM_BASE_URL",
        "OPENAI_BASE_URL",
        "CURIOUSBOT_LLM_API_KEY",
        "OPENAI_API_KEY",
    ):
        monkeypatch.delenv(name, raising=False)
    path = save_graph(graphs.household(), tmp_path / "g.json")
    cases = [
        (["--planner", "oracle"], "unknown planner 'oracle'"),
        (["--robot-xy", "near"], "is not 'X,Y'"),
        (["--task", "clean"], "unknown task 'clean'"),
        (["--planner", "llm"], "CURIOUSBOT_LLM_API_KEY"),
        (
            ["--planner", "llm", "--base-url", "http://127.0.0.1:9/v1", "--examples", "9"],
            "examples=9 is out of range",
        ),
    ]
    for extra, message in cases:
        result = runner.invoke(app, ["plan", str(path), *extra])
        assert result.exit_code == 2, (extra, result.output)
        assert message in result.output.replace("\n", " ")
    result = runner.invoke(app, ["plan", str(tmp_path / "missing.json")])
    assert result.exit_code == 2 and "file not found" in result.output


@pytest.mark.parametrize("xy", ["nan,1", "1,inf", "-inf,0", "1e400,1"])
def test_plan_refuses_a_robot_position_that_is_not_finite(tmp_path, xy) -> None:
    """NaN or an infinite coordinate was taken and planned as "no position"."""
    path = save_graph(graphs.household(), tmp_path / "g.json")
    result = runner.invoke(app, ["plan", str(path), "--robot-xy", xy])
    assert result.exit_code == 2, result.output
    assert f"robot position '{xy}' is not 'X,Y'" in result.output.replace("\n", " ")


def test_plan_with_vlm_sends_the_image_file(tmp_path, llm_server, monkeypatch) -> None:
    server = llm_server([Turn('{"skill": "lift", "object": "cloth", "reason": "cloth"}')])
    monkeypatch.setenv("CURIOUSBOT_LLM_API_KEY", SECRET_KEY)
    path = save_graph(graphs.household(), tmp_path / "g.json")
    picture = tmp_path / "view.jpg"
    Image.fromarray(np.full((60, 80, 3), (200, 30, 30), dtype=np.uint8)).save(picture)
    args = [
        "plan",
        str(path),
        "--planner",
        "vlm",
        "--image",
        str(picture),
        "--base-url",
        server.base_url,
        "--examples",
        "1",
    ]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert (out["skill"], out["node_id"], out["planner"]) == ("lift", 11, "vlm")
    url = server.requests[0]["messages"][-1]["content"][1]["image_url"]["url"]
    sent = Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1])))
    assert sent.size == (80, 60) and sent.getpixel((5, 5))[0] > 150  # the file's red image


def test_plan_vlm_and_memoryless_need_what_a_graph_file_lacks(tmp_path) -> None:
    path = save_graph(graphs.household(), tmp_path / "g.json")
    not_an_image = tmp_path / "notes.png"
    not_an_image.write_text("not an image")
    cases = [
        (["--planner", "vlm"], "pass --image PATH"),
        (["--planner", "vlm", "--image", str(tmp_path / "none.png")], "file not found"),
        (["--planner", "vlm", "--image", str(not_an_image)], "cannot be read as a PNG or JPEG"),
        (["--planner", "memoryless"], "plans from one frame's detections"),
    ]
    for extra, message in cases:
        result = runner.invoke(app, ["plan", str(path), *extra])
        assert result.exit_code == 2, (extra, result.output)
        assert message in result.output.replace("\n", " ")
