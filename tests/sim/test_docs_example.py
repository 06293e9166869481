"""The worked example in docs/scenes.md is a valid scene that builds and renders."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from curiousbot.sim.ground_truth import reveals
from curiousbot.sim.scene import load_scene

DOC = Path(__file__).parents[2] / "docs" / "scenes.md"


def example(tmp_path: Path) -> Path:
    (block,) = re.findall(r"```yaml\n(.*?)```", DOC.read_text(), flags=re.S)
    path = tmp_path / "my_scene.yaml"
    path.write_text(block)
    return path


def test_docs_example_loads_and_hides_what_it_says(tmp_path):
    scene = load_scene(example(tmp_path), seed=3)
    assert scene.object("mug").on == "low_table"
    assert scene.object("teddy").host in ("cupboard", "crate")
    assert {r.skill for r in reveals(scene).values()} >= {"sit"}


@pytest.mark.sim
def test_docs_example_renders(tmp_path):
    from curiousbot.sim.world import FRONT_CAMERA, SimWorld

    with SimWorld.from_scene(load_scene(example(tmp_path), seed=3)) as world:
        view = world.render(FRONT_CAMERA, 160, 120)
        seen = {view.segment_names[i] for i in np.unique(view.segmentation) if i >= 0}
        assert {"cupboard/door", "cupboard/door/handle", "crate", "low_table", "mug"} <= seen
