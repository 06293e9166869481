"""The built-in planner: resolve the nearest obstruction with the skill its category affords.

Needs nothing external, so it is the default and the fallback of the LLM planner. Order:
an obstruction hidden under/inside/behind another obstruction waits for that one (push
the chair before opening the cabinet behind it); resting `on` an obstruction or being a
part `of` one does not make a node wait (a box on a table is flipped without sitting
first). Among the rest the nearest to the robot goes first. Parts resolve to what
opens: a cabinet is opened through its handle, a stack of drawers from the bottom up.
With `task="collect"`, small objects are gathered onto the blanket once nothing is left
to explore (an object counts as collected when it hangs on the blanket or is explored).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Collection, Sequence

from pydantic import BaseModel, ConfigDict, Field

from curiousbot import categories as cat
from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.object_graph import ObjectGraph, id_sort_key
from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import EXPLORATION_SKILLS, Skill
from curiousbot.planning.affordances import (
    Affordances,
    nearest_first,
    node_center,
    open_targets,
    part_descendants,
    xy_distance_m,
)
from curiousbot.planning.base import (
    ExecutedStep,
    PlanContext,
    PlanStep,
    TurnRecord,
    failure_count,
)

log = logging.getLogger(__name__)

HIDING_RELATIONS = frozenset({Relation.INSIDE, Relation.UNDER, Relation.BEHIND})
"""Relations by which a parent hides its child from view."""

UNREACHABLE = "unreachable"
"""How the note of a step starts that failed for want of a reach (the value of
`curiousbot.skills.FailureReason.UNREACHABLE`, a layer above)."""

NO_WAY = ("no way", "no path", "no pose within", "no free")
"""Words of such a note that say the base found no way to a place to stand, or no free
floor to act on (the navigator's and the skills' messages), not that the arm fell short."""

_SKILL_PHRASES: dict[Skill, str] = {
    Skill.OPEN: "open it",
    Skill.FLIP: "flip it over",
    Skill.LIFT: "lift it",
    Skill.PUSH: "push it aside",
    Skill.SIT: "sit down in front of it to look under it",
}
"""How a step's reason says each exploration skill."""


class RulePlannerConfig(BaseModel):
    """Settings of the rule planner (and of the baselines built on its logic)."""

    model_config = ConfigDict(extra="forbid")

    extra_synonyms: dict[str, str] = Field(
        default_factory=dict, description="Extra label -> known category entries."
    )
    extra_affordances: dict[str, str | None] = Field(
        default_factory=dict, description="Category -> skill overrides (None: never act)."
    )
    max_failures_per_node: int = Field(
        2, ge=1, description="Failed attempts on one target before it is given up."
    )
    max_attempts_per_node: int = Field(
        4,
        ge=1,
        description="Attempts on one target in all, failures forgiven after a change included.",
    )
    stack_radius_m: float = Field(
        0.25, ge=0.0, description="Handles this near from above are one stack (bottom first)."
    )


def no_way_there(note: str) -> bool:
    """Whether a failed step's note says the robot found no way to a place to act from."""
    return note.startswith(UNREACHABLE) and any(words in note for words in NO_WAY)


def counted_failures(history: Sequence[ExecutedStep], skill: Skill, node_id: NodeId | None) -> int:
    """The failures of `skill` on `node_id` that count against it: a failure to get there
    (`no_way_there`: no way to a place to stand) is forgiven once a later step succeeded on
    another node, since that changed the room (a box flipped out of the corridor the robot
    needed); other failures always count, an arm that fell short included (retried after
    a push elsewhere, a flip on a carton bumped the carton: push_boxes seed 0)."""
    counted = 0
    unreachable = 0  # of the counted failures, those since the room last changed
    for h in history:
        if h.step.node_id == node_id and h.step.skill == skill:
            if not h.success:
                counted += 1
                unreachable += no_way_there(h.note)
        elif h.success and h.step.node_id is not None:
            counted -= unreachable
            unreachable = 0
    return counted


class RulePlanner:
    """Affordance-table planner over the graph's obstructions (see module docstring)."""

    name = "rule"
    last_record: TurnRecord | None = None  # nothing to record: the rules decide alone

    def __init__(self, config: RulePlannerConfig | None = None) -> None:
        self.config = config or RulePlannerConfig()
        self.affordances = Affordances(self.config.extra_synonyms, self.config.extra_affordances)

    # -- the Planner protocol ---------------------------------------------------------
    def plan(
        self,
        graph: ObjectGraph,
        text: str | None = None,
        history: Sequence[ExecutedStep] = (),
        context: PlanContext | None = None,
    ) -> PlanStep:
        context = context or PlanContext()
        step = self._clear_the_way(graph, history)
        if step is not None:
            return step
        step = self._next_exploration(graph, history, context)
        if step is not None:
            return step
        if context.task == "collect":
            step = self._next_collection(graph, history, context)
            if step is not None:
                return step
            return PlanStep.finished(
                "no obstruction left and nothing left to collect", planner=self.name
            )
        return PlanStep.finished("no obstruction left to explore", planner=self.name)

    # -- bookkeeping over the history -------------------------------------------------
    def is_spent(
        self, graph: ObjectGraph, node: ObjectNode, skill: Skill, history: Sequence[ExecutedStep]
    ) -> bool:
        """True when `skill` already succeeded on `node`, or failed too often on it (see
        `counted_failures`)."""
        if failure_count(history, skill, node.id) >= self.config.max_attempts_per_node:
            return True
        if counted_failures(history, skill, node.id) >= self.config.max_failures_per_node:
            return True
        return any(
            h.success and h.step.skill == skill and h.step.node_id == node.id for h in history
        )

    # -- what stood in a skill's way ----------------------------------------------------
    def _clear_the_way(
        self, graph: ObjectGraph, history: Sequence[ExecutedStep]
    ) -> PlanStep | None:
        """Push aside what the last step found standing where the robot had to be (a
        chair pushed into the place to stand at a cabinet), so that the step can be tried
        again; at most `max_failures_per_node` times a node, only what pushing moves (a
        chair, a carton), never the target."""
        if not history or history[-1].success or not history[-1].blocked_by:
            return None
        last = history[-1]
        for node_id in last.blocked_by:
            if node_id not in graph or node_id == last.step.node_id:
                continue
            node = graph.node(node_id)
            if self.affordances.skill_for(node.label) is not Skill.PUSH:
                continue
            if failure_count(history, Skill.PUSH, node_id) >= self.config.max_failures_per_node:
                continue
            cleared = sum(
                1
                for index, h in enumerate(history)
                if index > 0
                and h.step.skill == Skill.PUSH
                and h.step.node_id == node_id
                and node_id in history[index - 1].blocked_by
            )
            if cleared >= self.config.max_failures_per_node:  # pushed aside often enough
                continue
            target = last.step.node_id
            reason = (
                f"{node.label} {node_id!r} stands where the robot must stand to "
                f"{last.step.skill} {target!r}; push it aside"
            )
            return PlanStep(skill=Skill.PUSH, node_id=node_id, reason=reason, planner=self.name)
        return None

    # -- exploration --------------------------------------------------------------------
    def _exploration_candidates(
        self, graph: ObjectGraph, history: Sequence[ExecutedStep], context: PlanContext
    ) -> dict[NodeId, tuple[Skill, NodeId]]:
        """Obstruction id -> (skill, target id) for every obstruction still to resolve."""
        skills: dict[NodeId, Skill] = {}
        for node in graph.non_root_nodes():
            if not node.obstruction or node.explored:
                continue
            skill = self.affordances.skill_for(node.label)
            if skill is None or skill not in EXPLORATION_SKILLS:
                log.debug("obstruction %r (%s) affords no exploration skill", node.id, node.label)
                continue
            skills[node.id] = skill
        opening = [node_id for node_id, skill in skills.items() if skill is Skill.OPEN]
        handles: dict[NodeId, NodeId | None] = {}
        if opening:
            spent_parts = {  # handles etc. already opened or given up
                part.id
                for part in graph.non_root_nodes()
                if self.is_spent(graph, part, Skill.OPEN, history)
            }
            handles = open_targets(
                graph, opening, self.affordances, context.robot_xy_m, skip=spent_parts
            )
        found: dict[NodeId, tuple[Skill, NodeId]] = {}
        for node_id, skill in skills.items():
            target_id: NodeId | None = handles[node_id] if skill is Skill.OPEN else node_id
            if target_id is None:
                log.debug("obstruction %r: every handle was opened or given up", node_id)
                continue
            if self.is_spent(graph, graph.node(target_id), skill, history):
                log.debug("obstruction %r: %s on %r done or failed", node_id, skill, target_id)
                continue
            found[node_id] = (skill, target_id)
        return found

    def _blocked(self, graph: ObjectGraph, candidates: Collection[NodeId]) -> set[NodeId]:
        """The candidates hidden by another candidate, which must be resolved first.

        A parent by inside/under/behind hides its child, and so does the whole that
        parent is part of (a toy inside a drawer waits for the closed drawer unit). What
        hides a node also hides what rests on it or is part of it, so the walk goes up
        every edge, but an `on` or `of` parent is not a hider by itself. One pass over the
        nodes in topological order (O(V + E), also on a 5000-deep chain): for each node
        and each way of being reached (through a hiding edge or not), whether a candidate
        hides it.
        """
        hidden: dict[tuple[NodeId, bool], bool] = {}
        for node_id in graph.topological_order():
            parents = graph.parents(node_id) if node_id != graph.root_id else []
            for current_hides in (False, True):
                found = False
                for parent, relation in parents:
                    if parent == graph.root_id:
                        continue
                    hides = relation in HIDING_RELATIONS or (
                        current_hides and relation is Relation.OF
                    )
                    if (hides and parent in candidates) or hidden[(parent, hides)]:
                        found = True
                        break
                hidden[(node_id, current_hides)] = found
        return {node_id for node_id in candidates if hidden[(node_id, False)]}

    def _next_exploration(
        self, graph: ObjectGraph, history: Sequence[ExecutedStep], context: PlanContext
    ) -> PlanStep | None:
        candidates = self._exploration_candidates(graph, history, context)
        if not candidates:
            return None
        # A DAG always has a candidate with no candidate above it, so this is never empty.
        hidden = self._blocked(graph, candidates.keys())
        free = [graph.node(node_id) for node_id in candidates if node_id not in hidden]

        # Distance to what the skill acts on: for `open`, the handle the robot walks to.
        # A target whose skill was blocked before comes after those that were not: it may
        # work once the others are done (a carton boxed in by obstructions still to push).
        def key(node: ObjectNode) -> tuple[int, float, float, tuple[int, int, str]]:
            skill, target_id = candidates[node.id]
            target = graph.node(target_id)
            target_m = xy_distance_m(target, context.robot_xy_m)
            host_m = xy_distance_m(node, context.robot_xy_m)
            blocked = sum(
                1
                for h in history
                if not h.success
                and h.step.skill == skill
                and h.step.node_id == target_id
                and h.note.startswith("blocked")
            )
            near_m = target_m if math.isfinite(target_m) else host_m
            return (blocked, near_m, host_m, id_sort_key(node.id))

        host = min(free, key=key)
        skill, target_id = candidates[host.id]
        distance = key(host)[1]
        if skill is Skill.OPEN:
            # What may go first: the other open candidates' handles, the host's own.
            options = {t for n, (s, t) in candidates.items() if s is Skill.OPEN and n not in hidden}
            options |= {part.id for part in part_descendants(graph, host.id)}
            target_id = self._lowest_in_stack(graph, target_id, options, history)
        where = f"{distance:.2f} m away" if distance != float("inf") else "no position"
        reason = f"{host.label} {host.id!r} is the nearest unresolved obstruction ({where})"
        reason += f"; {_SKILL_PHRASES[skill]}"
        if target_id != host.id:
            target = graph.node(target_id)
            reason += f" through {target.label} {target_id!r}"
        blocked = len(candidates) - len(free)
        if blocked:
            reason += f"; {blocked} obstruction(s) wait behind others"
        return PlanStep(skill=skill, node_id=target_id, reason=reason, planner=self.name)

    def _lowest_in_stack(
        self,
        graph: ObjectGraph,
        handle_id: NodeId,
        options: Collection[NodeId],
        history: Sequence[ExecutedStep],
    ) -> NodeId:
        """The lowest handle of `options` still to open in the stack `handle_id` is in
        (handles within `stack_radius_m` of it, seen from above): drawers open bottom-up,
        since one pulled out stands in the way of the robot's body and arm to those below."""
        handle = graph.node(handle_id)
        center = node_center(handle)
        if center is None or self.affordances.category(handle.label) != cat.HANDLE:
            return handle_id
        best, best_z = handle_id, center[2]
        for node_id in options:
            node = graph.node(node_id)
            if node.explored or self.affordances.category(node.label) != cat.HANDLE:
                continue
            other = node_center(node)
            if other is None or other[2] >= best_z - 0.05:
                continue
            if math.hypot(other[0] - center[0], other[1] - center[1]) > self.config.stack_radius_m:
                continue
            if self.is_spent(graph, node, Skill.OPEN, history):
                continue
            best, best_z = node.id, other[2]
        return best

    # -- collection ---------------------------------------------------------------------
    def _collected(self, graph: ObjectGraph, node: ObjectNode) -> bool:
        return any(
            self.affordances.category(graph.node(parent).label) == cat.BLANKET
            for parent, _relation in graph.parents(node.id)
        )

    def _next_collection(
        self, graph: ObjectGraph, history: Sequence[ExecutedStep], context: PlanContext
    ) -> PlanStep | None:
        items = [
            node
            for node in graph.non_root_nodes()
            if self.affordances.skill_for(node.label) is Skill.COLLECT
            and not node.explored  # a skill acted on it: collected already
            and not self._collected(graph, node)
            and not self.is_spent(graph, node, Skill.COLLECT, history)
        ]
        if not items:
            return None
        item = nearest_first(items, context.robot_xy_m)[0]
        return PlanStep(
            skill=Skill.COLLECT,
            node_id=item.id,
            reason=f"{item.label} {item.id!r} is the nearest object not yet on the blanket",
            planner=self.name,
        )
