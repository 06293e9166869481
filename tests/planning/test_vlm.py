"""The optional VLM baseline: image as a data URL, label targets resolved in the graph."""

from __future__ import annotations

import base64
import io

import numpy as np
import pytest
from PIL import Image

from curiousbot.planning import PlanContext, PlannerError, VLMPlanner, VLMPlannerConfig

from . import graphs
from .conftest import endpoint_for
from .fake_llm_server import Turn


def vlm(server, **overrides) -> VLMPlanner:
    return VLMPlanner(VLMPlannerConfig(endpoint=endpoint_for(server), **overrides))


def image() -> np.ndarray:
    rng = np.random.default_rng(0)
    return rng.integers(0, 255, size=(480, 640, 3), dtype=np.uint8)


def test_vlm_sends_the_image_and_resolves_a_label(llm_server) -> None:
    server = llm_server([Turn('{"skill": "open", "object": "cupboard", "reason": "closed"}')])
    planner = vlm(server, image_max_side_px=320)
    context = PlanContext(robot_xy_m=(0.0, 0.0), rgb=image())
    step = planner.plan(graphs.household(), context=context)
    assert (step.skill, step.node_id, step.planner) == ("open", 10, "vlm")
    last = server.requests[0]["messages"][-1]
    text, picture = last["content"]
    assert "no object graph" in text["text"] and "Object graph" not in text["text"]
    url = picture["image_url"]["url"]
    assert url.startswith("data:image/png;base64,")
    decoded = Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1])))
    assert decoded.size == (320, 240)


def test_vlm_label_not_in_view_is_repaired_then_falls_back(llm_server) -> None:
    server = llm_server([Turn('{"skill": "lift", "object": "unicorn"}')] * 2)
    planner = vlm(server, max_repairs=1)
    step = planner.plan(graphs.lift_cloth(), context=PlanContext(rgb=image()))
    assert step.planner == "vlm>rule" and step.skill == "lift"
    assert "no unexplored 'unicorn'" in planner.last_record.attempts[0].error


def test_vlm_needs_an_image(llm_server) -> None:
    planner = vlm(llm_server([]))
    with pytest.raises(PlannerError, match=r"context\.rgb"):
        planner.plan(graphs.lift_cloth())
    with pytest.raises(PlannerError, match="HxWx3 uint8"):
        planner.plan(graphs.lift_cloth(), context=PlanContext(rgb=np.zeros((4, 4))))
