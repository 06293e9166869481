"""Success judged from the physics, not from the skills' own reports.

A run succeeds when every host that hides something has been revealed at a moment a frame
was taken or a skill ended (the sim robot's `RevealTracker`), or, for a retrieval goal,
when the goal object rests on the blanket (`curiousbot.sim.goal_state`). The judgement
also carries the per-host measures for reports and the robot's furniture contacts (the
sim robot's `ContactMonitor`), attributed to skills by the robot-clock windows in which
they ran (`SkillWindow`, recorded by `TimedSkill`).

Contacts that count against a run (`furniture_contacts`): the base or legs touching a
wall or any furniture, except a chair or carton while a `push` runs (the push skill moves
them with the base on purpose), and the arm touching furniture while no skill runs. The
arm touching things during a skill is manipulation (`manipulation_contacts`); the base
touching small objects is reported on its own (`object_contacts`). Without windows every
arm contact counts as manipulation and every base contact with furniture counts.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

from curiousbot.graph.node import NodeId
from curiousbot.graph.skill import Skill
from curiousbot.sim.contacts import ContactClass, ContactEvent, ContactSummary, RobotPart
from curiousbot.sim.goal_state import GoalState, goal_state, goal_target
from curiousbot.sim.ground_truth import reveals
from curiousbot.sim.reveal_state import HostRecord

if TYPE_CHECKING:
    from curiousbot.robots.sim.robot import SimRobot
    from curiousbot.skills.base import SkillContext, SkillProgram, SkillResult


@dataclass(frozen=True)
class SkillWindow:
    """A skill ran from `start_s` to `end_s` (robot clock: simulated seconds)."""

    skill: str
    start_s: float
    end_s: float

    def covers(self, t_s: float) -> bool:
        return self.start_s <= t_s <= self.end_s


class TimedSkill:
    """Wraps a `SkillProgram` to record the robot-clock window of every run.

    `clock` returns the robot's time (for the sim robot, `lambda: robot.world.time_s`);
    `on_end`, if given, runs after every run (for the sim robot, `robot.reveals.update`:
    the reveal state sampled after each skill).
    """

    def __init__(
        self,
        program: SkillProgram,
        clock: Callable[[], float],
        windows: list[SkillWindow],
        on_end: Callable[[], object] | None = None,
    ) -> None:
        self.program = program
        self.skill: Skill = program.skill
        self._clock = clock
        self._on_end = on_end
        self.windows = windows

    def run(self, context: SkillContext, node_id: NodeId) -> SkillResult:
        start = self._clock()
        try:
            return self.program.run(context, node_id)
        finally:
            self.windows.append(SkillWindow(self.skill.value, start, self._clock()))
            if self._on_end is not None:
                self._on_end()


@dataclass(frozen=True)
class ContactVerdict:
    """Contact events by what they mean for the run (see the module docstring)."""

    furniture_contacts: int
    object_contacts: int
    manipulation_contacts: int
    deliberate_pushes: int
    total: int
    offending: tuple[ContactEvent, ...]  # the events counted in furniture_contacts
    summary: ContactSummary

    def to_dict(self) -> dict[str, Any]:
        return {
            "furniture_contacts": self.furniture_contacts,
            "object_contacts": self.object_contacts,
            "manipulation_contacts": self.manipulation_contacts,
            "deliberate_pushes": self.deliberate_pushes,
            "total": self.total,
            "offending": [e.to_dict() for e in self.offending],
            "summary": self.summary.to_dict(),
        }


def attribute_contacts(
    events: Sequence[ContactEvent],
    summary: ContactSummary,
    windows: Sequence[SkillWindow] | None = None,
) -> ContactVerdict:
    """Sort contact events into offending, object, manipulation and push contacts."""

    def during(event: ContactEvent, skill: str | None = None) -> bool:
        if windows is None:
            return False
        return any(w.covers(event.start_s) and skill in (None, w.skill) for w in windows)

    offending: list[ContactEvent] = []
    objects = manipulation = pushes = 0
    for event in events:
        if event.part is RobotPart.ARM:
            if event.other_class.is_furniture and windows is not None and not during(event):
                offending.append(event)
            else:
                manipulation += 1
            continue
        kind = event.other_class
        if kind is ContactClass.MOVABLE_FURNITURE and during(event, Skill.PUSH.value):
            pushes += 1
        elif kind.is_furniture or kind is ContactClass.WALL:
            offending.append(event)
        elif kind is ContactClass.OBJECT:
            objects += 1
    return ContactVerdict(
        len(offending), objects, manipulation, pushes, len(events), tuple(offending), summary
    )


@dataclass(frozen=True)
class Judgement:
    """The verdict on one run, read from the physics."""

    success: bool
    reason: str  # why not, empty on success
    hosts: tuple[HostRecord, ...]
    goal: GoalState | None
    contacts: ContactVerdict
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def hosts_revealed(self) -> int:
        return sum(record.revealed for record in self.hosts)

    def to_dict(self) -> dict[str, Any]:
        """JSON-compatible (metrics.json); infinite measures become None."""

        def finite(value: Any) -> Any:
            return None if isinstance(value, float) and not math.isfinite(value) else value

        hosts = []
        for record in self.hosts:
            row = record.to_dict()
            row["last"] = {k: finite(v) for k, v in row["last"].items()}
            row["best_measure"] = finite(row["best_measure"])
            hosts.append(row)
        goal = None
        if self.goal is not None:
            goal = {k: finite(v) for k, v in asdict(self.goal).items()}
        return {
            "success": self.success,
            "reason": self.reason,
            "hosts_revealed": self.hosts_revealed,
            "hosts_total": len(self.hosts),
            "hosts": hosts,
            "goal": goal,
            "contacts": self.contacts.to_dict(),
            **self.extra,
        }


def judge(
    robot: SimRobot,
    goal: str | None = None,
    windows: Sequence[SkillWindow] | None = None,
) -> Judgement:
    """Judge the run the sim robot has done so far.

    Samples the reveal state once more (the end of the last skill), reads the tracker's
    records, checks the goal (a goal text such as "collect toy", or an object name or
    label) if given, and attributes the contacts to the skill `windows`.
    """
    robot.reveals.update()
    scene = robot.world.scene
    records = robot.reveals.records
    hosts = tuple(records[h] for h in sorted(reveals(scene)) if h in records)
    missing = [h.host for h in hosts if not h.revealed]
    goal_result = None
    if goal is not None:
        goal_result = goal_state(robot.world, goal_target(goal, scene))
        success = goal_result.satisfied
        reason = "" if success else f"goal not met: {goal_result.note}"
    else:
        success = not missing
        reason = "" if success else f"not revealed: {', '.join(missing)}"
    contacts = attribute_contacts(robot.contacts.events, robot.contacts.summary(), windows)
    return Judgement(success, reason, hosts, goal_result, contacts)
