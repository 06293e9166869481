"""The planner contract: (graph, its serialized text, history) -> the next `PlanStep`.

Every planner (rule, heuristic, memoryless, LLM, VLM) implements `Planner.plan`. A step
names one skill of the library and the id of the node it acts on; "done" ends the run.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from curiousbot.errors import CuriousbotError
from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.skill import Skill

SKILLS: tuple[Skill, ...] = tuple(Skill)
"""The skill library (paper, Sec. III-D), in library order; owned by `Skill`."""

Done = Literal["done"]
DONE: Done = "done"
StepSkill = Skill | Done
"""What a step names: a skill of the library, or "done" (the name files and replies use)."""

Task = Literal["explore", "collect"]
"""`explore`: resolve every obstruction. `collect`: explore, then gather small objects."""


class PlannerError(CuriousbotError):
    """A planner was configured or called in a way it cannot work with."""


def parse_step_skill(value: str) -> StepSkill:
    """A skill name or "done" (case and spaces ignored), else `PlannerError` listing both."""
    name = str(value).strip().lower()
    if name == DONE:
        return DONE
    try:
        return Skill(name)
    except ValueError:
        valid = ", ".join(s.value for s in Skill)
        raise PlannerError(f"unknown skill {value!r}; valid: {valid}, or {DONE!r}") from None


@dataclass(frozen=True)
class PlanStep:
    """The next skill and its target node, or `done` (then `node_id` is None).

    `skill` is a `Skill` (a skill name given as a string is parsed) or "done".
    `planner` names who decided ("rule", "llm", "llm>rule" for a fallback, ...).
    """

    skill: StepSkill
    node_id: NodeId | None
    reason: str = ""
    planner: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.skill, Skill):
            object.__setattr__(self, "skill", parse_step_skill(self.skill))

    @property
    def done(self) -> bool:
        return self.skill == DONE

    @classmethod
    def finished(cls, reason: str, planner: str = "") -> PlanStep:
        return cls(skill=DONE, node_id=None, reason=reason, planner=planner)

    def to_dict(self) -> dict[str, Any]:
        return {
            "skill": str(self.skill),
            "node_id": self.node_id,
            "reason": self.reason,
            "planner": self.planner,
            "done": self.done,
        }


@dataclass(frozen=True)
class ExecutedStep:
    """A step the robot ran, with its outcome; planners read these to avoid loops.

    `target_xyz_m` (world frame) lets planners without graph memory recognise an object
    they already acted on in a later frame. `blocked_by`: nodes the skill found standing
    where the robot had to be (`SkillResult.blocked_by`).
    """

    step: PlanStep
    success: bool = True
    note: str = ""
    target_xyz_m: tuple[float, float, float] | None = None
    blocked_by: tuple[NodeId, ...] = ()


def failure_count(
    history: Sequence[ExecutedStep], skill: StepSkill | str, node_id: NodeId | None
) -> int:
    """How often `skill` failed on `node_id` in the history (planners give up at a limit)."""
    return sum(
        1 for h in history if not h.success and h.step.skill == skill and h.step.node_id == node_id
    )


@dataclass(frozen=True)
class FrameDetection:
    """One object detected in the current frame only (input of the memoryless baseline).

    Geometry is in the world frame, metres. `obstruction` is None when the frame's
    voxel test was not run; the planner then treats every actionable object as one.
    """

    label: str
    score: float
    centroid_m: tuple[float, float, float]
    bounds_min_m: tuple[float, float, float] | None = None
    bounds_max_m: tuple[float, float, float] | None = None
    obstruction: bool | None = None


@dataclass(frozen=True)
class PlanContext:
    """What a planner may know besides the graph.

    `robot_xy_m` is the robot's base position (world frame) for nearest-first choices;
    None means the room origin. `rgb` (HxWx3 uint8) feeds the VLM baseline;
    `detections` the memoryless baseline.
    """

    robot_xy_m: tuple[float, float] | None = None
    task: Task = "explore"
    rgb: NDArray[np.uint8] | None = None
    detections: Sequence[FrameDetection] | None = None


class TurnRecord(Protocol):
    """A planner's account of one planning turn (an LLM's attempts, repairs, fallback)."""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready, without secrets: what run files and reports keep of the turn."""
        ...


@runtime_checkable
class Planner(Protocol):
    """Chooses the next skill and target node from the graph.

    `last_record` is the record of the latest `plan` call, for the run files; None for
    planners that decide without anything worth recording (rule, heuristic, memoryless).
    """

    name: str

    @property
    def last_record(self) -> TurnRecord | None: ...

    def plan(
        self,
        graph: ObjectGraph,
        text: str | None = None,
        history: Sequence[ExecutedStep] = (),
        context: PlanContext | None = None,
    ) -> PlanStep:
        """The next step. `text` is the serialized graph (computed when None)."""
        ...
