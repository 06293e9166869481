"""Retrieval through the graph (the paper's Figure 1c): find an object, clear its way, fetch it.

`GoalPlanner` wraps any planner. While no node of the goal's category is in the graph, it
lets the wrapped planner explore (resolve obstructions). Once one is, it walks the graph
from that node up to the root: every ancestor that hides it (`inside`, `under`, `behind`,
or the whole that such a parent is part of) and has not been acted on yet must be opened,
flipped, lifted or pushed first, the top-most first (a toy inside a box inside a cabinet:
the cabinet, then the box). With the way clear it collects the object onto the blanket;
after a successful `collect` of it the run is done.

Goals are written as `collect <label>` (or just `<label>`): `--goal "collect toy"`.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, replace

from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import Skill
from curiousbot.planning.affordances import Affordances, nearest_first, open_target
from curiousbot.planning.base import (
    ExecutedStep,
    PlanContext,
    Planner,
    PlannerError,
    PlanStep,
    TurnRecord,
    failure_count,
)

HIDING = frozenset({Relation.INSIDE, Relation.UNDER, Relation.BEHIND})

_GOAL = re.compile(
    r"^\s*(?:(?:collect|fetch|retrieve|find|get|bring)\s+)?(?:(?:the|a|an)\s+)?(.+?)\s*$",
    re.IGNORECASE,
)


@dataclass(frozen=True)
class Goal:
    """What to retrieve: the goal text as given and the category it names."""

    text: str
    category: str

    @classmethod
    def parse(cls, text: str, affordances: Affordances | None = None) -> Goal:
        """`collect toy` -> Goal(category="toy"); the object must be one `collect` takes."""
        affordances = affordances or Affordances()
        match = _GOAL.match(text or "")
        words = match.group(1) if match else ""
        category = affordances.category(words) if words else None
        if category is None or affordances.skill_for(category) is not Skill.COLLECT:
            collectable = sorted(
                c for c, s in affordances.affordances.items() if s is Skill.COLLECT
            )
            raise PlannerError(
                f"goal {text!r}: name a small object to collect, e.g. 'collect toy'; "
                f"valid objects: {', '.join(collectable)}"
            )
        return cls(text.strip(), category)


class GoalPlanner:
    """Explores with `inner` until the goal object is known, then clears its way and collects it."""

    def __init__(
        self,
        inner: Planner,
        goal: Goal,
        affordances: Affordances | None = None,
        max_failures: int = 2,
    ) -> None:
        self.inner = inner
        self.goal = goal
        self.affordances = affordances or Affordances()
        self.max_failures = max_failures
        self.name = f"goal>{inner.name}"
        self.last_record: TurnRecord | None = None

    def plan(
        self,
        graph: ObjectGraph,
        text: str | None = None,
        history: Sequence[ExecutedStep] = (),
        context: PlanContext | None = None,
    ) -> PlanStep:
        context = context or PlanContext()
        self.last_record = None
        if any(
            h.success and h.step.skill == Skill.COLLECT and self._is_goal(graph, h.step.node_id)
            for h in history
        ):
            return PlanStep.finished(f"{self.goal.category} collected", planner=self.name)
        targets = [
            node
            for node in graph.non_root_nodes()
            if self.affordances.category(node.label) == self.goal.category
            and failure_count(history, Skill.COLLECT, node.id) < self.max_failures
        ]
        for target in nearest_first(targets, context.robot_xy_m):
            step = self._clear_way(graph, target, history, context)
            if step is not None:
                return step
        # Not found yet (or every known one given up): explore with the wrapped planner, for
        # exploring only: collecting every other small object (a rule planner's `collect`
        # task) does not bring the goal nearer.
        step = self.inner.plan(graph, text, history, replace(context, task="explore"))
        self.last_record = self.inner.last_record
        if step.done or (step.skill == Skill.COLLECT and not self._is_goal(graph, step.node_id)):
            reason = self._not_found(graph, history, step.reason)
            return PlanStep.finished(reason, planner=self.name)
        return PlanStep(step.skill, step.node_id, step.reason, planner=f"{self.name}")

    def _not_found(self, graph: ObjectGraph, history: Sequence[ExecutedStep], reason: str) -> str:
        """Why the run ends without the goal: none found, or the known ones given up."""
        given_up = [
            node.id
            for node in graph.non_root_nodes()
            if self.affordances.category(node.label) == self.goal.category
        ]
        if not given_up:
            return f"no {self.goal.category} found: {reason}"
        last = next(
            (
                h.note
                for h in reversed(history)
                if h.step.skill == Skill.COLLECT and h.step.node_id in given_up and not h.success
            ),
            "",
        )
        found = ", ".join(repr(node_id) for node_id in given_up)
        return (
            f"{self.goal.category} {found} found but not collected"
            + (f" ({last})" if last else "")
            + f"; nothing else to explore: {reason}"
        )

    def _is_goal(self, graph: ObjectGraph, node_id: NodeId | None) -> bool:
        if node_id is None or node_id not in graph:
            return False
        return self.affordances.category(graph.node(node_id).label) == self.goal.category

    def _clear_way(
        self,
        graph: ObjectGraph,
        target: ObjectNode,
        history: Sequence[ExecutedStep],
        context: PlanContext,
    ) -> PlanStep | None:
        """The next step towards `target`: an unresolved hider first, else collect it."""
        for hider in self._hiders_top_down(graph, target.id):
            node = graph.node(hider)
            skill = self.affordances.skill_for(node.label)
            if node.explored or skill is None or not skill.explores:
                continue
            acted_on: NodeId | None = hider
            if skill is Skill.OPEN:
                acted_on = open_target(graph, hider, self.affordances, context.robot_xy_m)
            if acted_on is None or failure_count(history, skill, acted_on) >= self.max_failures:
                return None  # the way cannot be cleared: try another target or explore
            reason = (
                f"{target.label} {target.id!r} is {self._relation(graph, target.id, hider)} "
                f"{node.label} {hider!r}: {skill.value} it first"
            )
            return PlanStep(skill, acted_on, reason, planner=self.name)
        return PlanStep(
            Skill.COLLECT,
            target.id,
            f"{target.label} {target.id!r} is in reach: put it on the blanket",
            planner=self.name,
        )

    def _hiders_top_down(self, graph: ObjectGraph, node_id: NodeId) -> list[NodeId]:
        """Ancestors that hide `node_id`, nearest the root first (the order to clear them)."""
        chain: list[NodeId] = []
        seen: set[NodeId] = set()
        current, hidden = node_id, False
        while current not in seen:
            seen.add(current)
            parents = graph.parents(current)
            if not parents:
                break
            parent, relation = parents[0]
            if parent == graph.root_id:
                break
            hidden = relation in HIDING or (hidden and relation is Relation.OF)
            if hidden:
                chain.append(parent)
            current = parent
        return list(reversed(chain))

    @staticmethod
    def _relation(graph: ObjectGraph, child: NodeId, ancestor: NodeId) -> str:
        for parent, relation in graph.parents(child):
            if parent == ancestor:
                return relation.value
        return "hidden by"
