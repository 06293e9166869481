"""Reading a model's reply: find the JSON step in it, then check it against the graph.

Models wrap their answer in code fences or prose, think aloud first (`<think>...</think>`,
drafts), spell ids as strings, use other key names or Python dict syntax; `parse_reply`
accepts all of that. The answer is the last step a reply states: thinking blocks are
dropped, an object in a code fence wins over bare ones, and among bare objects the last
one counts (a final answer follows its drafts). `validate_step` then checks that the skill
exists, the node exists and the skill fits the node. Every problem raises
`PlannerReplyError` with a message that can be sent back to the model as is. A node the
robot already acted on (`explored`) is rejected too: the model would loop on it.
"""

from __future__ import annotations

import ast
import json
import re
from dataclasses import dataclass
from typing import Any

from curiousbot.errors import PlannerReplyError
from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph, id_sort_key
from curiousbot.graph.skill import Skill
from curiousbot.planning.affordances import Affordances, part_descendants
from curiousbot.planning.base import DONE, SKILLS, StepSkill

_FENCE = re.compile(r"```(?:json|JSON|python)?\s*(.*?)```", re.DOTALL)
_THINK = re.compile(r"<think(?:ing)?>.*?</think(?:ing)?>", re.DOTALL | re.IGNORECASE)
_THINK_END = re.compile(r"</think(?:ing)?>", re.IGNORECASE)
_LITERAL_MAX_CHARS = 2000  # Python-literal fallback only on reply-sized snippets
_SKILL_KEYS = ("skill", "action", "skill_name")
_NODE_KEYS = ("node_id", "node", "target", "target_id", "id", "object_id", "target_node")
_OBJECT_KEYS = ("object", "label", "target_label", "object_name")


@dataclass(frozen=True)
class ParsedReply:
    """The fields a reply carried, not yet checked against a graph."""

    skill: str
    node_id: Any
    reason: str
    object_label: str | None = None


def strip_thinking(text: str) -> str:
    """The reply without reasoning: closed `<think>` blocks removed, and everything up to
    a lone `</think>` (servers that drop the opening tag) cut off."""
    text = _THINK.sub(" ", text)
    ends = list(_THINK_END.finditer(text))
    return text[ends[-1].end() :] if ends else text


def _top_level_json(source: str) -> list[dict[str, Any]]:
    """The JSON objects of a text in order of appearance, nested ones left inside."""
    decoder = json.JSONDecoder()
    found: list[dict[str, Any]] = []
    index = source.find("{")
    while index != -1:
        try:
            value, end = decoder.raw_decode(source, index)
        except json.JSONDecodeError:
            index = source.find("{", index + 1)
            continue
        if isinstance(value, dict):
            found.append(value)
        index = source.find("{", end)
    return found


def _python_dicts(source: str) -> list[dict[str, Any]]:
    """Brace-balanced snippets that are Python dict literals (`{'skill': 'open'}`)."""
    found: list[dict[str, Any]] = []
    start, depth = -1, 0
    for i, ch in enumerate(source):
        if ch == "{":
            start, depth = (i, 1) if depth == 0 else (start, depth + 1)
        elif ch == "}" and depth:
            depth -= 1
            if depth == 0 and i - start < _LITERAL_MAX_CHARS:
                snippet = source[start : i + 1]
                for attempt in (snippet, _jsonish_to_python(snippet)):
                    try:
                        value = ast.literal_eval(attempt)
                    except Exception:  # literal_eval raises many kinds; a bad snippet is skipped
                        continue
                    if isinstance(value, dict):
                        found.append(value)
                        break
    return found


def _jsonish_to_python(snippet: str) -> str:
    return re.sub(
        r"\b(null|true|false)\b",
        lambda m: {"null": "None", "true": "True", "false": "False"}[m.group(1)],
        snippet,
    )


def _candidates(text: str) -> list[dict[str, Any]]:
    """Objects that may hold the step, most likely first: fenced (last fence first), then
    bare JSON (last first), then Python dict literals (last first)."""
    text = strip_thinking(text)
    fenced = [m.group(1) for m in _FENCE.finditer(text)]
    found: list[dict[str, Any]] = []
    for block in reversed(fenced):
        found += reversed(_top_level_json(block))
    found += reversed(_top_level_json(_FENCE.sub(" ", text)))
    if not found:
        for block in [*reversed(fenced), text]:
            found += reversed(_python_dicts(block))
    # One level down as well: {"step": {"skill": ...}} or {"answer": {...}}.
    nested = [v for data in found for v in data.values() if isinstance(v, dict)]
    return found + nested


def _first(data: dict[str, Any], keys: tuple[str, ...]) -> Any:
    lowered = {str(k).lower(): v for k, v in data.items()}
    for key in keys:
        if key in lowered and lowered[key] is not None:
            return lowered[key]
    return None


def parse_reply(text: str | None) -> ParsedReply:
    """The step a reply names; raises `PlannerReplyError` when there is none."""
    if text is None or not text.strip():
        raise PlannerReplyError("the reply was empty; answer with one JSON object")
    candidates = _candidates(text)
    for data in candidates:
        if data.get("done") is True:
            return ParsedReply(DONE, None, str(data.get("reason", "")))
        skill = _first(data, _SKILL_KEYS)
        if skill is None:
            continue
        return ParsedReply(
            skill=str(skill).strip().lower(),
            node_id=_first(data, _NODE_KEYS),
            reason=str(data.get("reason", "")),
            object_label=(None if (label := _first(data, _OBJECT_KEYS)) is None else str(label)),
        )
    if candidates:
        raise PlannerReplyError(
            'the reply has JSON but no "skill" field; answer like '
            '{"skill": "open", "node_id": 4, "reason": "..."}'
        )
    snippet = text.strip().replace("\n", " ")[:80]
    raise PlannerReplyError(f"no JSON object found in the reply {snippet!r}")


def match_node_id(graph: ObjectGraph, raw: Any) -> NodeId | None:
    """The graph id a reply meant (4, "4", "id=4" and "node 4" all find node 4)."""
    if raw is None or isinstance(raw, bool):
        return None
    if isinstance(raw, int) and raw in graph:
        return raw
    if isinstance(raw, float) and raw.is_integer() and int(raw) in graph:
        return int(raw)
    text = str(raw).strip()
    if text in graph:
        return text
    match = re.fullmatch(r"(?:id\s*=\s*|node\s*|#)?\s*(-?\d+)", text, flags=re.IGNORECASE)
    if match and int(match.group(1)) in graph:
        return int(match.group(1))
    return None


def validate_step(
    graph: ObjectGraph, reply: ParsedReply, affordances: Affordances
) -> tuple[StepSkill, NodeId | None]:
    """Check a parsed reply against the graph; returns (skill, node id).

    The node must exist, be unexplored and afford the skill.
    """
    if reply.skill == DONE:
        return DONE, None
    if reply.skill not in SKILLS:
        raise PlannerReplyError(
            f"unknown skill {reply.skill!r}; valid skills: {', '.join(SKILLS)}, or {DONE!r}"
        )
    if reply.node_id is None:
        raise PlannerReplyError(f'skill {reply.skill!r} needs a "node_id" from the graph')
    node_id = match_node_id(graph, reply.node_id)
    if node_id is None or node_id == graph.root_id:
        known = ", ".join(
            repr(n.id) for n in sorted(graph.non_root_nodes(), key=lambda n: id_sort_key(n.id))
        )
        raise PlannerReplyError(
            f"node_id {reply.node_id!r} is not an object in the graph; valid ids: {known}"
        )
    node = graph.node(node_id)
    if not affordances.fits(reply.skill, node):
        fitting = affordances.skill_for(node.label)
        affords = "no skill" if fitting is None else repr(fitting.value)
        hint = f"{node.label} affords {affords}"
        raise PlannerReplyError(
            f"skill {reply.skill!r} does not fit node {node_id!r} ({node.label}): {hint}"
        )
    if node.explored:
        raise PlannerReplyError(
            f"node {node_id!r} ({node.label}) is explored already (the robot acted on it)"
            f"{_unexplored_parts_hint(graph, node_id, reply.skill, affordances)}; "
            f"choose an unexplored node or answer {DONE!r}"
        )
    return Skill(reply.skill), node_id


def _unexplored_parts_hint(
    graph: ObjectGraph, node_id: NodeId, skill: str, affordances: Affordances
) -> str:
    """The innermost unexplored parts taking `skill` (a second door's handle), as a hint."""

    def fitting_parts(of: NodeId) -> list[Any]:
        return [p for p in part_descendants(graph, of) if affordances.fits(skill, p)]

    leaves = [
        repr(part.id)
        for part in fitting_parts(node_id)
        if not part.explored and not fitting_parts(part.id)
    ]
    return f"; its unexplored parts that take {skill!r}: {', '.join(leaves)}" if leaves else ""
