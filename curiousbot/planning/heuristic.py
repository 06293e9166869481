"""The paper's heuristic baseline: open every handle, nothing else.

It ignores obstructions and every other category (cloth, chairs, boxes, tables), so it
only succeeds where opening is all a task needs (paper, Table I: 12% success).
"""

from __future__ import annotations

from collections.abc import Sequence

from curiousbot import categories as cat
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.skill import Skill
from curiousbot.planning.affordances import nearest_first
from curiousbot.planning.base import ExecutedStep, PlanContext, PlanStep, TurnRecord
from curiousbot.planning.rule import RulePlanner, RulePlannerConfig


class HeuristicPlanner:
    """Opens the nearest handle not opened yet; done when every handle was tried."""

    name = "heuristic"
    last_record: TurnRecord | None = None  # nothing to record: the rules decide alone

    def __init__(self, config: RulePlannerConfig | None = None) -> None:
        # Reuses the rule planner's label resolution and history bookkeeping only.
        self.rules = RulePlanner(config)

    def plan(
        self,
        graph: ObjectGraph,
        text: str | None = None,
        history: Sequence[ExecutedStep] = (),
        context: PlanContext | None = None,
    ) -> PlanStep:
        context = context or PlanContext()
        affordances = self.rules.affordances
        handles = [
            node
            for node in graph.non_root_nodes()
            if affordances.category(node.label) == cat.HANDLE
            and not node.explored
            and not self.rules.is_spent(graph, node, Skill.OPEN, history)
        ]
        if not handles:
            return PlanStep.finished("every handle has been opened", planner=self.name)
        handle = nearest_first(handles, context.robot_xy_m)[0]
        return PlanStep(
            skill=Skill.OPEN,
            node_id=handle.id,
            reason=f"open every handle: {handle.label} {handle.id!r} is the nearest left",
            planner=self.name,
        )
