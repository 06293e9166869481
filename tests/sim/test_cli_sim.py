"""`curiousbot scenes` and `curiousbot render`."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from curiousbot.cli import app
from curiousbot.graph.io import load_graph
from curiousbot.sim.scene import Scene, list_scenes, load_scene

runner = CliRunner()


def test_scenes_lists_every_builtin_scene_with_its_task():
    result = runner.invoke(app, ["scenes", "--json"])
    assert result.exit_code == 0, result.output
    rows = json.loads(result.output)
    assert [r["scene"] for r in rows] == list_scenes()
    household = next(r for r in rows if r["scene"] == "household")
    assert household["task"] == "household" and "sit coffee_table" in household["skills_seed0"]
    table = runner.invoke(app, ["scenes"])
    assert table.exit_code == 0 and "flip_boxes" in table.output


@pytest.mark.sim
def test_render_writes_rgb_depth_and_segmentation(tmp_path):
    out = tmp_path / "view"
    args = [
        "render",
        "open_drawers",
        "--seed",
        "2",
        "--out",
        str(out),
        "--width",
        "160",
        "--height",
        "120",
    ]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    rgb = np.asarray(Image.open(out / "rgb.png"))
    depth = np.load(out / "depth.npy")
    segmentation = np.asarray(Image.open(out / "segmentation.png"))
    assert rgb.shape == (120, 160, 3) and depth.shape == (120, 160)
    assert depth.dtype == np.float32 and 0.3 < depth[depth > 0].min() < depth.max() < 10.0
    assert segmentation.shape == (120, 160, 3) and segmentation.any()
    assert np.asarray(Image.open(out / "depth.png")).shape == (120, 160, 3)
    segments = json.loads((out / "segments.json").read_text())
    labels = {segments["segments"][str(i)]["label"] for i in segments["visible"]}
    assert {"drawer_unit", "drawer", "handle"} <= labels
    scene = Scene.model_validate_json((out / "scene.json").read_text())
    assert scene == load_scene("open_drawers", seed=2)
    assert len(load_graph(out / "gt.json")) == 1 + len(segments["segments"])


def test_render_of_an_unknown_scene_fails_cleanly(tmp_path):
    result = runner.invoke(app, ["render", "no_such_scene", "--out", str(tmp_path)])
    assert result.exit_code == 2
    assert "unknown scene 'no_such_scene'" in result.output
    assert not any(tmp_path.iterdir())
