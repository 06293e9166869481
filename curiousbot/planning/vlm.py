"""Optional 2D baseline: the current RGB image plus the same text prompt to a vision model.

As in the paper's VLM baselines, the model sees no object graph, only the image, the task
and what was done so far; it names a skill and the label of the object to act on. The
target is then resolved to a node of the graph passed in (nearest unexplored object with
that label the skill fits), standing in for the paper's assumption of perfect low-level
execution. Any OpenAI-compatible vision endpoint works; the image goes as a PNG data URL.
"""

from __future__ import annotations

import base64
import io
from collections.abc import Sequence
from typing import Any, Literal

import numpy as np
from pydantic import Field

from curiousbot.errors import PlannerReplyError
from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.planning.affordances import nearest_first
from curiousbot.planning.base import ExecutedStep, PlanContext, PlannerError
from curiousbot.planning.llm import ChatPlanner, LLMPlannerConfig
from curiousbot.planning.prompt import example_turns, format_history, system_prompt
from curiousbot.planning.reply import ParsedReply, match_node_id

VLM_INSTRUCTIONS = (
    "This time there is no object graph: you see the robot's current camera image. "
    'Name the skill and the object it acts on by its label in the field "object" '
    '(for example {"skill": "lift", "object": "cloth", "node_id": null, "reason": "..."}), '
    'or answer {"skill": "done", "node_id": null} when nothing is left to explore.'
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
        messages: list[dict[str, Any]] = [{"role": "system", "content": system_prompt()}]
        messages += example_turns(self.config.examples, self.affordances)
        query_text = (
            f"{VLM_INSTRUCTIONS}\nTask: {context.task}\n"
            f"Executed steps:\n{format_history(history)}\n"
            "What is the next step? Reply with one JSON object."
        )
        detail = self.vlm_config.image_detail
        image = {"type": "image_url", "image_url": {"url": url, "detail": detail}}
        messages.append({"role": "user", "content": [{"type": "text", "text": query_text}, image]})
        return messages

    def resolve(
        self,
        graph: ObjectGraph,
        reply: ParsedReply,
        history: Sequence[ExecutedStep],
        context: PlanContext,
    ) -> tuple[str, NodeId | None]:
        """A node id from the reply if valid, else the nearest fitting object of that label."""
        if reply.skill == "done" or match_node_id(graph, reply.node_id) is not None:
            return super().resolve(graph, reply, history, context)
        if not reply.object_label:
            raise PlannerReplyError(
                f'skill {reply.skill!r} needs the "object" it acts on (a label such as cabinet)'
            )
        category = self.affordances.category(reply.object_label)
        matches = [
            node
            for node in graph.non_root_nodes()
            if category is not None
            and self.affordances.category(node.label) == category
            and not node.explored
        ]
        if not matches:
            raise PlannerReplyError(
                f"no unexplored {reply.object_label!r} is there to {reply.skill}; "
                "name an object you can see"
            )
        target = nearest_first(matches, context.robot_xy_m)[0]
        resolved = ParsedReply(reply.skill, target.id, reply.reason, reply.object_label)
        return super().resolve(graph, resolved, history, context)
