"""Optional 2D baseline: the current RGB image plus the same text prompt to a vision model.

As in the paper's VLM baselines, the model sees no object graph, only the image, the task
and what was done so far (by object label); it names a skill and the label of the object
to act on. The target is then resolved to a node of the graph passed in (the nearest
unexplored, not given-up object of that category), standing in for the paper's
assumption of perfect low-level execution. A node id in the reply is ignored: the model
never saw one. The worked examples are given in the same object form, each with its
scene described in words where the image would be. Any OpenAI-compatible vision endpoint
works; the image goes as a PNG data URL.
"""

from __future__ import annotations

import base64
import io
import json
from collections.abc import Sequence
from typing import Any, Literal

import numpy as np
from pydantic import Field

from curiousbot import categories as cat
from curiousbot.errors import PlannerReplyError
from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.planning.affordances import nearest_first
from curiousbot.planning.base import (
    DONE,
    ExecutedStep,
    PlanContext,
    PlannerError,
    StepSkill,
    failure_count,
)
from curiousbot.planning.llm import ChatPlanner, LLMPlannerConfig
from curiousbot.planning.prompt import PromptExample, select_examples, system_prompt
from curiousbot.planning.reply import ParsedReply

VLM_SYSTEM_NOTE = """

## This run: no object graph
Each query shows the robot's current camera image instead of an object graph, so there
are no node ids. Name the object to act on by its label in the field "object":
{"skill": "<skill>", "object": "<label, e.g. cloth>", "reason": "<one sentence>"}
or {"skill": "done", "object": null, "reason": "<one sentence>"} when nothing is left.
"""

VLM_INSTRUCTIONS = (
    "This time there is no object graph: you see the robot's current camera image. "
    'Name the skill and the object it acts on by its label in the field "object" '
    '(for example {"skill": "lift", "object": "cloth", "reason": "..."}), '
    'or answer {"skill": "done", "object": null} when nothing is left to explore.'
)


class VLMPlannerConfig(LLMPlannerConfig):
    """LLM settings plus how the image is sent."""

    image_max_side_px: int = Field(640, ge=32, description="Longer image side is scaled to this.")
    image_detail: Literal["low", "high", "auto"] = "low"


def rgb_to_data_url(rgb: np.ndarray, max_side_px: int = 640) -> str:
    """An HxWx3 uint8 image as a `data:image/png;base64,...` URL, downscaled if large."""
    from PIL import Image

    array = np.asarray(rgb)
    if array.ndim != 3 or array.shape[2] != 3 or array.dtype != np.uint8:
        raise PlannerError(
            f"rgb must be an HxWx3 uint8 image, got shape {array.shape} dtype {array.dtype}"
        )
    image = Image.fromarray(array)
    if max(image.size) > max_side_px:
        image.thumbnail((max_side_px, max_side_px))
    buffer = io.BytesIO()
    image.save(buffer, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")


def format_object_history(history: Sequence[ExecutedStep], graph: ObjectGraph) -> str:
    """Executed steps by object label ("1. lift cloth: success"): the VLM sees no ids."""
    if not history:
        return "none"
    lines = []
    for index, past in enumerate(history, start=1):
        node_id = past.step.node_id
        label = graph.node(node_id).label if node_id is not None and node_id in graph else "object"
        outcome = "success" if past.success else "failed"
        note = f" ({past.note})" if past.note else ""
        lines.append(f"{index}. {past.step.skill} {label}: {outcome}{note}")
    return "\n".join(lines)


def describe_scene(graph: ObjectGraph) -> str:
    """The objects of an example's scene in words, standing in for its image."""
    words = []
    for node in graph.non_root_nodes():
        if node.explored:
            words.append(f"{node.label} (already acted on)")
        elif node.obstruction:
            words.append(f"{node.label} (hides unseen space)")
        elif any(graph.node(p).label == cat.BLANKET for p, _ in graph.parents(node.id)):
            words.append(f"{node.label} (on the blanket)")
        else:
            words.append(node.label)
    return ", ".join(words) if words else "an empty room"


def render_vlm_query(
    task: str, history: Sequence[ExecutedStep], graph: ObjectGraph, scene: str | None = None
) -> str:
    """The text of a VLM turn; `scene` describes an example's image in words."""
    seen = "" if scene is None else f"The image (described in words): {scene}.\n"
    return (
        f"{VLM_INSTRUCTIONS}\nTask: {task}\n"
        f"Executed steps:\n{format_object_history(history, graph)}\n"
        f"{seen}What is the next step? Reply with one JSON object."
    )


def render_object_answer(example: PromptExample) -> str:
    """An example's answer in the object form: the label of its target, no node id."""
    answer = example.answer
    label = None if answer.node_id is None else example.graph.node(answer.node_id).label
    reason = example.object_reason or answer.reason
    return json.dumps({"skill": str(answer.skill), "object": label, "reason": reason})


def vlm_example_turns(examples: int) -> list[dict[str, Any]]:
    """The first `examples` worked examples as object-form user/assistant messages."""
    turns: list[dict[str, Any]] = []
    for example in select_examples(examples):
        query = render_vlm_query(
            example.task, example.history, example.graph, describe_scene(example.graph)
        )
        turns.append({"role": "user", "content": query})
        turns.append({"role": "assistant", "content": render_object_answer(example)})
    return turns


class VLMPlanner(ChatPlanner):
    """2D baseline over one camera image (see module docstring)."""

    name = "vlm"

    def __init__(self, config: VLMPlannerConfig | None = None, **kwargs: Any) -> None:
        self.vlm_config = config or VLMPlannerConfig()
        super().__init__(self.vlm_config, **kwargs)

    def messages(
        self,
        graph: ObjectGraph,
        text: str | None,
        history: Sequence[ExecutedStep],
        context: PlanContext,
    ) -> list[dict[str, Any]]:
        if context.rgb is None:
            raise PlannerError("the VLM planner needs the current image in context.rgb")
        url = rgb_to_data_url(context.rgb, self.vlm_config.image_max_side_px)
        system = system_prompt() + VLM_SYSTEM_NOTE
        messages: list[dict[str, Any]] = [{"role": "system", "content": system}]
        messages += vlm_example_turns(self.config.examples)
        query_text = render_vlm_query(context.task, history, graph)
        detail = self.vlm_config.image_detail
        image = {"type": "image_url", "image_url": {"url": url, "detail": detail}}
        messages.append({"role": "user", "content": [{"type": "text", "text": query_text}, image]})
        return messages

    def repair_message(self, error: str) -> str:
        return (
            f"Your reply was not a valid step: {error}. Reply again with exactly one JSON "
            'object like {"skill": "lift", "object": "cloth", "reason": "..."}, using a '
            "skill from the library and the label of an object in the image."
        )

    def named_node(self, graph: ObjectGraph, reply: ParsedReply) -> NodeId | None:
        return None  # the model names labels, never nodes

    def resolve(
        self,
        graph: ObjectGraph,
        reply: ParsedReply,
        history: Sequence[ExecutedStep],
        context: PlanContext,
    ) -> tuple[StepSkill, NodeId | None]:
        """The nearest unexplored, not given-up object of the named label's category.

        A `node_id` in the reply is ignored: the model never saw the graph, so an id it
        gives is a guess that may hit any node.
        """
        if reply.skill == DONE:
            return super().resolve(graph, ParsedReply(DONE, None, reply.reason), history, context)
        if not reply.object_label:
            raise PlannerReplyError(
                f'skill {reply.skill!r} needs the "object" it acts on (a label such as cabinet)'
            )
        category = self.affordances.category(reply.object_label)
        limit = self.config.rules.max_failures_per_node
        matches = [
            node
            for node in graph.non_root_nodes()
            if category is not None
            and self.affordances.category(node.label) == category
            and not node.explored
            and failure_count(history, reply.skill, node.id) < limit
        ]
        if not matches:
            raise PlannerReplyError(
                f"no unexplored {reply.object_label!r} is there to {reply.skill}; "
                "name an object you can see"
            )
        target = nearest_first(matches, context.robot_xy_m)[0]
        resolved = ParsedReply(reply.skill, target.id, reply.reason, reply.object_label)
        return super().resolve(graph, resolved, history, context)
