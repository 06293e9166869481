"""The paper's planner: the serialized graph and worked examples to an LLM, one step back.

Each turn sends the system prompt, the first `examples` worked examples and the query
(`prompt.build_messages`). The reply is parsed tolerantly and validated; an invalid
reply is sent back with the error up to `max_repairs` times. After that, or when the
endpoint fails, the planner falls back to the rule planner or stops cleanly
(`on_failure`). Every turn leaves a `PlanRecord` in `records` for the run files.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from curiousbot.errors import PlannerReplyError
from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.skill import Skill
from curiousbot.planning.affordances import OPENABLE, Affordances, open_target
from curiousbot.planning.base import (
    DONE,
    ExecutedStep,
    PlanContext,
    Planner,
    PlanStep,
    StepSkill,
    failure_count,
)
from curiousbot.planning.client import ChatEndpoint, EndpointConfig, EndpointError
from curiousbot.planning.prompt import PromptError, build_messages, load_examples
from curiousbot.planning.reply import ParsedReply, match_node_id, parse_reply, validate_step
from curiousbot.planning.rule import RulePlanner, RulePlannerConfig

log = logging.getLogger(__name__)

OnFailure = Literal["fallback", "stop"]


class LLMPlannerConfig(BaseModel):
    """Settings of the LLM planner (paper: GPT-4o, 7 examples)."""

    model_config = ConfigDict(extra="forbid")

    endpoint: EndpointConfig = Field(default_factory=EndpointConfig)
    examples: int = Field(7, ge=0, description="Worked examples in the prompt (first K).")
    max_repairs: int = Field(2, ge=0, description="Times an invalid reply is sent back.")
    on_failure: OnFailure = Field(
        "fallback", description="After the repairs: 'fallback' to the rules or 'stop'."
    )
    rules: RulePlannerConfig = Field(
        default_factory=RulePlannerConfig, description="Labels, and the fallback planner."
    )
    record_reply_chars: int = Field(2000, ge=0, description="Reply text kept per attempt.")


@dataclass
class PlanAttempt:
    """One request and what came of it."""

    reply: str | None
    error: str | None = None


@dataclass
class PlanRecord:
    """What happened in one planning turn (JSON-ready through `to_dict`; no secrets).

    `outcome`: `ok` (first reply valid), `repaired` (valid after feedback), `fallback`
    (the rule planner decided), `stopped` (gave up cleanly, step is done).
    """

    planner: str
    endpoint: dict[str, Any]
    examples: int
    query: str = ""
    attempts: list[PlanAttempt] = field(default_factory=list)
    outcome: str = ""
    failure: str | None = None
    step: dict[str, Any] | None = None
    elapsed_s: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _text_of(message: dict[str, Any]) -> str:
    """The text parts of a chat message (image parts are left out)."""
    content = message.get("content", "")
    if isinstance(content, str):
        return content
    return "\n".join(part.get("text", "") for part in content if part.get("type") == "text")


class ChatPlanner:
    """Shared loop of the LLM and VLM planners: ask, validate, repair, fall back."""

    name = "chat"

    def __init__(
        self,
        config: LLMPlannerConfig | None = None,
        fallback: Planner | None = None,
        endpoint: ChatEndpoint | None = None,
    ) -> None:
        self.config = config or LLMPlannerConfig()
        if self.config.examples > len(load_examples()):
            raise PromptError(
                f"examples={self.config.examples} is out of range; "
                f"valid: 0 to {len(load_examples())}"
            )
        self.affordances = Affordances(
            self.config.rules.extra_synonyms, self.config.rules.extra_affordances
        )
        self.fallback: Planner = fallback or RulePlanner(self.config.rules)
        self.endpoint = endpoint or ChatEndpoint(self.config.endpoint)
        self.records: list[PlanRecord] = []

    def __repr__(self) -> str:
        return f"{type(self).__name__}(endpoint={self.endpoint!r}, examples={self.config.examples})"

    @property
    def last_record(self) -> PlanRecord | None:
        return self.records[-1] if self.records else None

    # -- hooks for subclasses -----------------------------------------------------------
    def repair_message(self, error: str) -> str:
        """What is sent back after an invalid reply."""
        return (
            f"Your reply was not a valid step: {error}. Reply again with exactly one JSON "
            'object like {"skill": "open", "node_id": 4, "reason": "..."}, using a skill '
            "from the library and a node id from the graph."
        )

    def named_node(self, graph: ObjectGraph, reply: ParsedReply) -> NodeId | None:
        """The graph node the reply itself named (for the step's reason)."""
        return match_node_id(graph, reply.node_id)

    def messages(
        self,
        graph: ObjectGraph,
        text: str | None,
        history: Sequence[ExecutedStep],
        context: PlanContext,
    ) -> list[dict[str, Any]]:
        return build_messages(
            graph, text, history, context, self.affordances, examples=self.config.examples
        )

    def resolve(
        self,
        graph: ObjectGraph,
        reply: ParsedReply,
        history: Sequence[ExecutedStep],
        context: PlanContext,
    ) -> tuple[StepSkill, NodeId | None]:
        """Validated (skill, node id); `open` on a cabinet or door goes to a handle not
        opened or given up yet. A target that failed `rules.max_failures_per_node` times
        is given up: the reply is rejected, so the model moves on."""
        skill, node_id = validate_step(graph, reply, self.affordances)
        if node_id is None:
            return skill, node_id
        limit = self.config.rules.max_failures_per_node
        named = graph.node(node_id)
        if skill is Skill.OPEN and self.affordances.category(named.label) in OPENABLE:
            spent = {
                h.step.node_id
                for h in history
                if h.step.skill is Skill.OPEN
                and h.step.node_id is not None
                and (h.success or failure_count(history, Skill.OPEN, h.step.node_id) >= limit)
            }
            handle = open_target(graph, node_id, self.affordances, context.robot_xy_m, skip=spent)
            if handle is None:
                raise PlannerReplyError(
                    f"every handle of {named.label} {node_id!r} was opened or given up; "
                    f"choose another node or answer {DONE!r}"
                )
            node_id = handle
        failed = failure_count(history, skill, node_id)
        if failed >= limit:
            target = graph.node(node_id)
            raise PlannerReplyError(
                f"{skill} on node {node_id!r} ({target.label}) failed {failed} times and is "
                f"given up; choose another node or answer {DONE!r}"
            )
        return skill, node_id

    # -- the Planner protocol -----------------------------------------------------------
    def plan(
        self,
        graph: ObjectGraph,
        text: str | None = None,
        history: Sequence[ExecutedStep] = (),
        context: PlanContext | None = None,
    ) -> PlanStep:
        context = context or PlanContext()
        start = time.perf_counter()
        record = PlanRecord(
            planner=self.name, endpoint=self.endpoint.describe(), examples=self.config.examples
        )
        self.records.append(record)
        messages = self.messages(graph, text, history, context)
        record.query = _text_of(messages[-1])
        failure = "no attempt was made"
        for attempt_index in range(1 + self.config.max_repairs):
            try:
                reply = self.endpoint.complete(messages)
            except EndpointError as exc:
                record.attempts.append(PlanAttempt(reply=None, error=f"endpoint: {exc}"))
                failure = f"endpoint failed: {exc}"
                break
            kept = None if reply is None else self.endpoint.redact(reply)
            kept = None if kept is None else kept[: self.config.record_reply_chars]
            try:
                parsed = parse_reply(reply)
                skill, node_id = self.resolve(graph, parsed, history, context)
            except PlannerReplyError as exc:
                error = self.endpoint.redact(str(exc))
                record.attempts.append(PlanAttempt(reply=kept, error=error))
                log.info("%s reply %d invalid: %s", self.name, attempt_index + 1, error)
                messages = [
                    *messages,
                    {"role": "assistant", "content": reply or ""},
                    {"role": "user", "content": self.repair_message(error)},
                ]
                failure = f"invalid reply after {attempt_index + 1} attempt(s): {error}"
                continue
            record.attempts.append(PlanAttempt(reply=kept))
            record.outcome = "ok" if attempt_index == 0 else "repaired"
            reason = parsed.reason
            named = self.named_node(graph, parsed)
            if named is not None and named != node_id:
                label = graph.node(named).label
                reason += f" [{skill} {label} {named!r} goes through node {node_id!r}]"
            step = PlanStep(skill, node_id, reason.strip(), planner=self.name)
            return self._finish(record, step, start)
        return self._give_up(record, failure, graph, text, history, context, start)

    def _give_up(
        self,
        record: PlanRecord,
        failure: str,
        graph: ObjectGraph,
        text: str | None,
        history: Sequence[ExecutedStep],
        context: PlanContext,
        start: float,
    ) -> PlanStep:
        record.failure = failure
        if self.config.on_failure == "fallback":
            record.outcome = "fallback"
            log.warning("%s planner falls back to %s: %s", self.name, self.fallback.name, failure)
            decided = self.fallback.plan(graph, text, history, context)
            step = PlanStep(
                decided.skill,
                decided.node_id,
                f"{self.name} failed ({failure}); {decided.reason}",
                planner=f"{self.name}>{self.fallback.name}",
            )
        else:
            record.outcome = "stopped"
            log.warning("%s planner stops: %s", self.name, failure)
            step = PlanStep.finished(f"{self.name} planner stopped: {failure}", planner=self.name)
        return self._finish(record, step, start)

    def _finish(self, record: PlanRecord, step: PlanStep, start: float) -> PlanStep:
        record.step = step.to_dict()
        record.elapsed_s = round(time.perf_counter() - start, 3)
        return step


class LLMPlanner(ChatPlanner):
    """The paper's LLM task planner over the serialized graph (see module docstring)."""

    name = "llm"
