"""The memoryless baseline: the rule planner's logic fed only the current frame.

Stand-in for the paper's 2D VLM baselines: no graph memory, so no relations between
frames, no explored flags and no part structure beyond what one frame shows. It keeps
only the positions it already acted on (as a VLM keeps its chat history), so it does not
repeat itself forever.

Input: `context.detections` (a list of `FrameDetection`), required. The graph argument
is ignored; returned node ids index the detections from 1 (`detections[node_id - 1]`).
Without detections it raises `PlannerError`: planning from the graph would be planning
from memory (its relations, parts and obstructions gathered over many frames).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from pydantic import Field

from curiousbot.graph.node import ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.skill import Skill
from curiousbot.planning.affordances import node_center
from curiousbot.planning.base import (
    ExecutedStep,
    FrameDetection,
    PlanContext,
    PlannerError,
    PlanStep,
)
from curiousbot.planning.rule import RulePlanner, RulePlannerConfig


class MemorylessPlannerConfig(RulePlannerConfig):
    """Rule settings plus how close a detection must be to a past target to be it."""

    same_object_radius_m: float = Field(
        0.15,
        gt=0.0,
        description="A detection this close to a past target is that target (drawers of "
        "one unit are about 0.2 m apart).",
    )
    min_score: float = Field(0.1, ge=0.0, le=1.0, description="Detections below are dropped.")


def graph_from_detections(
    detections: Sequence[FrameDetection], min_score: float = 0.0
) -> ObjectGraph:
    """A flat one-frame graph: detection i becomes node i + 1, hanging `on` the room.

    A detection whose `obstruction` is None is marked an obstruction (the frame alone
    cannot tell; the planner then tries everything actionable).
    """
    graph = ObjectGraph()
    for index, detection in enumerate(detections, start=1):
        if detection.score < min_score:
            continue
        graph.add_node(
            ObjectNode(
                id=index,
                label=detection.label,
                score=detection.score,
                centroid=_vector(detection.centroid_m),
                bounds_min=_vector(detection.bounds_min_m),
                bounds_max=_vector(detection.bounds_max_m),
                obstruction=True if detection.obstruction is None else detection.obstruction,
            )
        )
    return graph


class MemorylessPlanner(RulePlanner):
    """Rule planner without graph memory (see module docstring)."""

    name = "memoryless"

    def __init__(self, config: MemorylessPlannerConfig | None = None) -> None:
        self.memoryless_config = config or MemorylessPlannerConfig()
        super().__init__(self.memoryless_config)
        self.last_frame: ObjectGraph | None = None
        """The one-frame graph of the last turn (what the step's node id refers to)."""

    def plan(
        self,
        graph: ObjectGraph,
        text: str | None = None,
        history: Sequence[ExecutedStep] = (),
        context: PlanContext | None = None,
    ) -> PlanStep:
        context = context or PlanContext()
        if context.detections is None:
            raise PlannerError(
                "the memoryless planner plans from the current frame only: pass "
                "context.detections (a list of FrameDetection, possibly empty); it does not "
                "plan from a graph, which holds the memory of every frame"
            )
        frame = graph_from_detections(context.detections, self.memoryless_config.min_score)
        self.last_frame = frame
        return super().plan(frame, None, history, context)

    def is_spent(
        self, graph: ObjectGraph, node: ObjectNode, skill: Skill, history: Sequence[ExecutedStep]
    ) -> bool:
        """Ids do not survive between frames: match past targets by position instead."""
        center = node_center(node)
        if center is None:
            return False
        radius = self.memoryless_config.same_object_radius_m
        failures = 0
        for past in history:
            if past.step.skill != skill or past.target_xyz_m is None:
                continue
            if math.dist(center, past.target_xyz_m) > radius:
                continue
            if past.success:
                return True
            failures += 1
        return failures >= self.config.max_failures_per_node


def _vector(value: tuple[float, float, float] | None) -> np.ndarray | None:
    return None if value is None else np.asarray(value, dtype=np.float64)
