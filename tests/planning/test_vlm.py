"""The optional VLM baseline: image as a data URL, label targets resolved in the graph."""

from __future__ import annotations

import base64
import io
import json

import numpy as np
import pytest
from PIL import Image

from curiousbot.planning import (
    ExecutedStep,
    PlanContext,
    PlannerError,
    PlanStep,
    VLMPlanner,
    VLMPlannerConfig,
)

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


def test_vlm_ignores_a_node_id_and_resolves_the_named_object(llm_server) -> None:
    # node 5 exists (a chair) but the model never saw ids: the label decides
    reply = '{"skill": "lift", "object": "cloth", "node_id": 5, "reason": "cloth"}'
    server = llm_server([Turn(reply)])
    step = vlm(server).plan(graphs.household(), context=PlanContext(rgb=image()))
    assert (step.skill, step.node_id, step.planner) == ("lift", 11, "vlm")
    assert "goes through" not in step.reason


def test_vlm_without_an_object_is_repaired_even_with_a_valid_node_id(llm_server) -> None:
    server = llm_server(
        [Turn('{"skill": "push", "node_id": 5}'), Turn('{"skill": "push", "object": "chair"}')]
    )
    planner = vlm(server)
    step = planner.plan(graphs.household(), context=PlanContext(rgb=image()))
    assert (step.skill, step.node_id) == ("push", 5)
    assert 'needs the "object"' in planner.last_record.attempts[0].error
    assert '"object": "cloth"' in server.requests[1]["messages"][-1]["content"]


def test_vlm_examples_and_history_are_in_object_form(llm_server) -> None:
    server = llm_server([Turn('{"skill": "done", "object": null}')])
    planner = vlm(server, examples=7)
    lifted = ExecutedStep(PlanStep("lift", 11), success=True)
    planner.plan(graphs.household(), history=[lifted], context=PlanContext(rgb=image()))
    messages = server.requests[0]["messages"]
    answers = [json.loads(m["content"]) for m in messages if m["role"] == "assistant"]
    assert len(answers) == 7
    assert all("node_id" not in a and "object" in a for a in answers)
    assert [a["object"] for a in answers][:3] == ["handle", "box", "cloth"]
    texts = [m["content"] for m in messages[1:-1]] + [messages[-1]["content"][0]["text"]]
    assert not any("(id=" in t or "node " in t for t in texts)  # no graph, no ids
    assert "1. lift cloth: success" in messages[-1]["content"][0]["text"]
    assert "The image (described in words): cabinet (hides unseen space)" in messages[1]["content"]
    assert '"object"' in messages[0]["content"] and "no object graph" in messages[0]["content"]


def test_vlm_skips_objects_given_up_after_failures(llm_server) -> None:
    server = llm_server([Turn('{"skill": "lift", "object": "cloth"}')])
    fail = ExecutedStep(PlanStep("lift", 1), success=False)
    step = vlm(server).plan(
        graphs.lift_cloth(), history=[fail, fail], context=PlanContext(rgb=image())
    )
    assert step.node_id == 2  # cloth 1 is nearer but was given up
