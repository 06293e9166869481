"""The LLM prompt: system text, worked examples and the query, as chat messages.

The system prompt (`prompts/system.md`) describes the robot, the skill library and the
serialization format. Each worked example (`prompts/examples/NN_*.yaml`) is a small graph
with the right next step; it is rendered with the same serializer and query template as
the real query, so examples and queries never drift apart. `examples=K` keeps the first
K files in name order (the paper's ablation: 7/5/3/1).
"""

from __future__ import annotations

import json
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from typing import Any

import yaml

from curiousbot.errors import CuriousbotError
from curiousbot.graph.node import ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.serialize import serialize
from curiousbot.planning.affordances import Affordances, xy_distance_m
from curiousbot.planning.base import ExecutedStep, PlanContext, PlanStep, Task

log = logging.getLogger(__name__)

PROMPTS_PACKAGE = "curiousbot.planning.prompts"


class PromptError(CuriousbotError):
    """A prompt or example file is malformed, or too many examples were asked for."""


@dataclass(frozen=True)
class PromptExample:
    """One worked example: a graph, the situation around it and the right next step."""

    name: str
    title: str
    graph: ObjectGraph
    answer: PlanStep
    task: Task = "explore"
    robot_xy_m: tuple[float, float] | None = None
    history: tuple[ExecutedStep, ...] = field(default_factory=tuple)
    object_reason: str | None = None
    """The answer's reason without node ids, for planners that see no graph (VLM)."""

    @property
    def context(self) -> PlanContext:
        return PlanContext(robot_xy_m=self.robot_xy_m, task=self.task)


def _example_from_dict(name: str, data: Any) -> PromptExample:
    try:
        graph = ObjectGraph()
        for entry in data["nodes"]:
            node = ObjectNode(
                id=entry["id"],
                label=entry["label"],
                obstruction=bool(entry.get("obstruction", False)),
                explored=bool(entry.get("explored", False)),
                centroid=entry.get("centroid"),
            )
            graph.add_node(node, entry.get("parent"), entry.get("relation", "on"))
        answer = data["answer"]
        history = tuple(
            ExecutedStep(PlanStep(h["skill"], h["node_id"]), bool(h.get("success", True)))
            for h in data.get("history", [])
        )
        xy = data.get("robot_xy_m")
        return PromptExample(
            name=name,
            title=str(data["title"]),
            graph=graph,
            answer=PlanStep(answer["skill"], answer["node_id"], str(answer.get("reason", ""))),
            task=data.get("task", "explore"),
            robot_xy_m=None if xy is None else (float(xy[0]), float(xy[1])),
            history=history,
            object_reason=None if "object_reason" not in answer else str(answer["object_reason"]),
        )
    except (KeyError, TypeError, ValueError, CuriousbotError) as exc:
        raise PromptError(f"prompt example {name}: malformed ({exc!r})") from None


@cache
def load_examples() -> tuple[PromptExample, ...]:
    """Every worked example shipped in `prompts/examples/`, in file-name order."""
    folder = resources.files(PROMPTS_PACKAGE).joinpath("examples")
    files = sorted((f for f in folder.iterdir() if f.name.endswith(".yaml")), key=lambda f: f.name)
    return tuple(
        _example_from_dict(f.name, yaml.safe_load(f.read_text(encoding="utf-8"))) for f in files
    )


def select_examples(k: int) -> tuple[PromptExample, ...]:
    """The first `k` examples; raises `PromptError` naming the valid range."""
    examples = load_examples()
    if not 0 <= k <= len(examples):
        raise PromptError(f"examples={k} is out of range; valid: 0 to {len(examples)}")
    return examples[:k]


@cache
def system_prompt() -> str:
    return resources.files(PROMPTS_PACKAGE).joinpath("system.md").read_text(encoding="utf-8")


def format_history(history: Sequence[ExecutedStep]) -> str:
    if not history:
        return "none"
    lines = []
    for index, past in enumerate(history, start=1):
        outcome = "success" if past.success else "failed"
        note = f" ({past.note})" if past.note else ""
        lines.append(f"{index}. {past.step.skill} node {past.step.node_id}: {outcome}{note}")
    return "\n".join(lines)


def _format_distances(graph: ObjectGraph, robot_xy_m: tuple[float, float] | None) -> str:
    entries = []
    for node in graph.non_root_nodes():
        if node.obstruction and not node.explored:
            distance = xy_distance_m(node, robot_xy_m)
            if math.isfinite(distance):
                entries.append(f"{node.label} (id={node.id}): {distance:.2f}")
    return ", ".join(entries) if entries else "none known"


def graph_text(graph: ObjectGraph, text: str | None, affordances: Affordances) -> str:
    """The serialized graph for the query, always with `actions:` annotations.

    The system prompt and the worked examples rely on the `actions:` lists, so a caller's
    `text` is used only when it already carries them; otherwise (e.g. plain
    `serialize(graph)`) the graph is serialized again with the affordance actions. The
    result ends with a newline.
    """
    if text is None or "actions:" not in text:
        if text is not None:
            log.debug("serialized graph without actions: serializing it again with them")
        text = serialize(graph, actions=affordances.actions)
    return text if text.endswith("\n") else text + "\n"


def render_query(
    graph: ObjectGraph,
    text: str | None,
    history: Sequence[ExecutedStep],
    context: PlanContext,
    affordances: Affordances,
) -> str:
    """The user message for one planning turn (`text`: see `graph_text`)."""
    return (
        f"Task: {context.task}\n"
        f"Executed steps:\n{format_history(history)}\n"
        f"Distances from the robot to obstructions (m): "
        f"{_format_distances(graph, context.robot_xy_m)}\n"
        f"Object graph:\n{graph_text(graph, text, affordances)}"
        "What is the next step? Reply with one JSON object."
    )


def render_answer(step: PlanStep) -> str:
    """An example's answer, in the exact JSON form the model is asked to produce."""
    return json.dumps({"skill": str(step.skill), "node_id": step.node_id, "reason": step.reason})


def example_turns(examples: int, affordances: Affordances) -> list[dict[str, Any]]:
    """The first `examples` worked examples as alternating user/assistant messages."""
    turns: list[dict[str, Any]] = []
    for example in select_examples(examples):
        query = render_query(example.graph, None, example.history, example.context, affordances)
        turns.append({"role": "user", "content": query})
        turns.append({"role": "assistant", "content": render_answer(example.answer)})
    return turns


def build_messages(
    graph: ObjectGraph,
    text: str | None,
    history: Sequence[ExecutedStep],
    context: PlanContext,
    affordances: Affordances,
    examples: int = 7,
) -> list[dict[str, Any]]:
    """System prompt, `examples` worked examples as user/assistant turns, then the query."""
    messages = [{"role": "system", "content": system_prompt()}]
    messages += example_turns(examples, affordances)
    messages.append(
        {"role": "user", "content": render_query(graph, text, history, context, affordances)}
    )
    return messages
