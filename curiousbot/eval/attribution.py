"""Why a trial failed: perception, decision or action, attributed from ground truth.

The paper's failure breakdown (Sec. IV-B, Fig. 6) in a rule a program can apply to every
failed trial. The rule is written out, with examples, in docs/benchmark.md; in short:

- The truth at robot time t (`true_graph`): the scene's ground-truth graph with what is
  still hidden at t left out, each host (a node that hides something) an obstruction until
  the physics says it was revealed, then explored, and every other object whose category
  affords an exploration skill an obstruction too (the robot cannot know it hides nothing).
- The right choices at t: what the rule planner chooses, one after the other, on that
  graph. A choice acting on a host not yet revealed is *right*; one acting on an object
  that hides nothing is *acceptable* (exploring it is no mistake); anything else is
  *wrong*, and so is "done" while a host waits.
- Every choice is put in ground-truth terms by grounding its target: the ground-truth node
  of the same category nearest to the seen node (within `match_radius_m` of its box), then
  up its `of` parts to the host it belongs to (a handle -> its drawer or cabinet).
- A wrong choice is a *perception* failure when the rule planner would have made it too on
  the graph the planner saw (the graph misled a correct planner), else a *decision* failure.
- A right choice after which the physics does not show the host revealed is an *action*
  failure, or a *perception* failure when the seen target's center lay more than
  `geometry_tolerance_m` outside the true object's box (the skill was grounded on wrong
  geometry).
- Each host never revealed gets a cause: its last right-but-failed attempt; else the last
  wrong choice made while it waited; else (only right or acceptable choices until the
  step budget ran out) action when some attempt failed, decision otherwise. A host that
  stayed hidden behind another unrevealed host takes that host's cause.
- The trial's category is the cause decided at the earliest step. Crashed trials, and
  failures with every host revealed, are `other`.

Input is a `TrialRecord`, read from a run folder (`TrialRecord.from_run_dir`: gt.json,
steps.jsonl with each step's `graph_seen`, metrics.json with the physics' judgement) or
made by hand in tests; no simulation is needed.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.errors import CuriousbotError
from curiousbot.graph.io import graph_from_dict, load_graph
from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import EXPLORATION_SKILLS, Skill
from curiousbot.planning.affordances import Affordances, node_center
from curiousbot.planning.base import DONE, ExecutedStep, PlanStep
from curiousbot.planning.rule import HIDING_RELATIONS, RulePlanner

HOST_ATTRIBUTE = "reveals_with"  # ground truth: the skill that reveals what a host hides
HIDDEN_ATTRIBUTE = "hidden"
FRAME_GRAPH_PLANNERS = ("memoryless",)
"""Planners that decide on a one-frame graph (`graph_seen` is that graph)."""


class FailureCategory(StrEnum):
    """The paper's three causes of a failed trial, and `other` for the rest."""

    PERCEPTION = "perception"
    DECISION = "decision"
    ACTION = "action"
    OTHER = "other"


CATEGORIES: tuple[FailureCategory, ...] = tuple(FailureCategory)


class AttributionConfig(BaseModel):
    """Tolerances of the grounding (ours: the paper gives none)."""

    model_config = ConfigDict(extra="forbid")

    match_radius_m: float = Field(
        0.25, gt=0.0, description="A seen node is a true one within this of its box."
    )
    geometry_tolerance_m: float = Field(
        0.10, gt=0.0, description="A target's center this far outside the true box is wrong."
    )
    same_target_radius_m: float = Field(
        0.15, gt=0.0, description="Past targets this close count as the same (history)."
    )


class AttributionError(CuriousbotError):
    """A run folder lacks what the attribution reads."""


# -- the record of a trial --------------------------------------------------------------------


@dataclass(frozen=True)
class TrialStep:
    """One decision of the planner: a skill on a node, or "done" (`node_id` None).

    `graph_seen` is the graph it decided on; `start_s` and `end_s` the robot clock at the
    step's start and after the look at its effect (equal for "done"); `skill_success` the
    skill's own report (None for "done")."""

    index: int
    skill: str
    node_id: NodeId | None
    graph_seen: ObjectGraph
    start_s: float
    end_s: float
    skill_success: bool | None = None

    @property
    def done(self) -> bool:
        return self.skill == DONE


@dataclass(frozen=True)
class TrialRecord:
    """What the attribution needs of one trial.

    `revealed_at_s`: per host of `gt`, the robot time the physics first saw it revealed
    (None: never). `steps` ends with the "done" step when the planner said done.
    `crashed` holds the error of a trial that did not run to its end. `frame_graphs`: the
    planner decided on one-frame graphs (the memoryless baseline), whose node ids do not
    last from one frame to the next, so past targets are matched by position.
    """

    gt: ObjectGraph
    revealed_at_s: Mapping[str, float | None]
    steps: tuple[TrialStep, ...]
    success: bool
    crashed: str = ""
    frame_graphs: bool = False  # the planner saw one-frame graphs (ids do not last)

    @classmethod
    def from_run_dir(cls, run_dir: str | Path) -> TrialRecord:
        """Read an `explore` run folder (gt.json, steps.jsonl, metrics.json)."""
        run_dir = Path(run_dir)
        steps_file = run_dir / "steps.jsonl"  # absent when the planner was done at once
        try:
            gt = load_graph(run_dir / "gt.json")
            metrics = json.loads((run_dir / "metrics.json").read_text(encoding="utf-8"))
            lines = (
                steps_file.read_text(encoding="utf-8").splitlines() if steps_file.exists() else []
            )
        except (OSError, ValueError, CuriousbotError) as exc:
            raise AttributionError(f"{run_dir}: cannot read the run files ({exc})") from None
        hosts = metrics.get("judgement", {}).get("hosts", [])
        revealed = {
            str(h["host"]): (None if h.get("first_revealed_s") is None else h["first_revealed_s"])
            for h in hosts
        }
        steps: list[TrialStep] = []
        for line in lines:
            if not line.strip():
                continue
            row = json.loads(line)
            if row.get("graph_seen") is None or row.get("robot_start_s") is None:
                raise AttributionError(
                    f"{run_dir}/steps.jsonl: step {row.get('index')} has no graph_seen or "
                    "robot_start_s (a run from before they were recorded)"
                )
            start = float(row["robot_start_s"])
            result = row.get("result") or {}
            steps.append(
                TrialStep(
                    index=int(row["index"]),
                    skill=str(row["plan"]["skill"]),
                    node_id=row["plan"]["node_id"],
                    graph_seen=graph_from_dict(row["graph_seen"]),
                    start_s=start,
                    end_s=start + float(row.get("robot_time_s", 0.0)),
                    skill_success=bool(result.get("success")) if result else None,
                )
            )
        final = metrics.get("final_plan")
        if final is not None and final.get("graph_seen") is not None:
            t = float(final.get("robot_time_s", steps[-1].end_s if steps else 0.0))
            steps.append(
                TrialStep(
                    index=len(steps) + 1,
                    skill=DONE,
                    node_id=None,
                    graph_seen=graph_from_dict(final["graph_seen"]),
                    start_s=t,
                    end_s=t,
                )
            )
        frame_graphs = metrics.get("planner") in FRAME_GRAPH_PLANNERS
        return cls(gt, revealed, tuple(steps), bool(metrics.get("success")), "", frame_graphs)


# -- the result -----------------------------------------------------------------------------

Key = tuple[str, str]
"""A choice in ground-truth terms: (skill or "done", the host or object acted on; for a
target that grounds to nothing, "seen:<id>"; "" for done)."""


@dataclass(frozen=True)
class StepVerdict:
    """How one decision compares with the truth (see the module docstring)."""

    index: int
    choice: Key
    verdict: str  # right, acceptable, wrong
    right: tuple[Key, ...]  # the right choices at the time
    revealed: bool | None = None  # a right choice: did the physics show the host revealed?
    category: FailureCategory | None = None  # a wrong choice or a failed right one
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {
            "index": self.index,
            "choice": list(self.choice),
            "verdict": self.verdict,
            "right": [list(k) for k in self.right],
            "revealed": self.revealed,
            "category": None if self.category is None else self.category.value,
            "note": self.note,
        }


@dataclass(frozen=True)
class HostCause:
    """Why one host was never revealed."""

    host: str
    category: FailureCategory
    step: int  # the deciding step's index
    note: str

    def to_dict(self) -> dict[str, Any]:
        return {"host": self.host, "category": self.category.value, "step": self.step}


@dataclass(frozen=True)
class Attribution:
    """The verdict on one trial: `category` None for a success."""

    category: FailureCategory | None
    reason: str
    step: int | None = None
    host: str | None = None
    hosts: tuple[HostCause, ...] = ()
    steps: tuple[StepVerdict, ...] = field(default_factory=tuple)

    def to_dict(self) -> dict[str, Any]:
        return {
            "category": None if self.category is None else self.category.value,
            "reason": self.reason,
            "step": self.step,
            "host": self.host,
            "hosts": [{**h.to_dict(), "note": h.note} for h in self.hosts],
            "steps": [s.to_dict() for s in self.steps],
        }


# -- the truth ---------------------------------------------------------------------------------


def hosts_of(gt: ObjectGraph) -> dict[str, Skill]:
    """The ground truth's hosts (nodes that hide something) and the skill revealing each."""
    return {
        str(node.id): Skill(node.attributes[HOST_ATTRIBUTE])
        for node in gt.non_root_nodes()
        if node.attributes.get(HOST_ATTRIBUTE)
    }


def _revealed_by(revealed_at_s: Mapping[str, float | None], host: str, t_s: float) -> bool:
    when = revealed_at_s.get(host)
    return when is not None and when <= t_s


def _hider(gt: ObjectGraph, node_id: NodeId) -> NodeId | None:
    for parent, relation in gt.parents(node_id):
        if relation in HIDING_RELATIONS:
            return parent
    return None


def _part_of(graph: ObjectGraph, node_id: NodeId) -> NodeId | None:
    for parent, relation in graph.parents(node_id):
        if relation is Relation.OF:
            return parent
    return None


def _parts(graph: ObjectGraph, node_id: NodeId) -> list[NodeId]:
    found, stack = [], [node_id]
    while stack:
        for child, relation in graph.children(stack.pop()):
            if relation is Relation.OF:
                found.append(child)
                stack.append(child)
    return found


def unit_of(gt: ObjectGraph, node_id: NodeId, hosts: Mapping[str, Skill]) -> str:
    """The host a ground-truth node belongs to (itself, or up its `of` parts), else the
    object it is part of (the top of its `of` chain)."""
    current: NodeId = node_id
    while True:
        if str(current) in hosts:
            return str(current)
        parent = _part_of(gt, current)
        if parent is None:
            return str(current)
        current = parent


def true_graph(
    gt: ObjectGraph,
    revealed_at_s: Mapping[str, float | None],
    t_s: float,
    affordances: Affordances | None = None,
) -> ObjectGraph:
    """The graph a perfect perception would hold at robot time `t_s` (module docstring)."""
    affordances = affordances or Affordances()
    hosts = hosts_of(gt)
    truth = gt.copy()

    def visible(node_id: NodeId) -> bool:
        hider = _hider(gt, node_id)
        if hider is None:
            parent = _part_of(gt, node_id)
            return parent is None or visible(parent)
        return _revealed_by(revealed_at_s, unit_of(gt, hider, hosts), t_s) and visible(hider)

    for node_id in reversed(gt.topological_order()):
        if node_id != gt.root_id and not visible(node_id):
            truth.remove_node(node_id)
    for node in truth.non_root_nodes():
        node.obstruction = False
        node.explored = False
    for node in truth.non_root_nodes():
        name = str(node.id)
        if name in hosts:
            if _revealed_by(revealed_at_s, name, t_s):
                node.explored = True
                for part in _parts(truth, node.id):
                    truth.node(part).explored = True
            else:
                node.obstruction = True
        elif _part_of(truth, node.id) is None and not node.explored:
            skill = affordances.skill_for(node.label)
            node.obstruction = skill is not None and skill in EXPLORATION_SKILLS
    return truth


# -- choices -------------------------------------------------------------------------------


def _box_distance_m(point: Sequence[float], node: ObjectNode) -> float:
    """Distance from a point to a node's box (its center when it has no box)."""
    p = np.asarray(point, dtype=np.float64)
    if node.bounds_min is not None and node.bounds_max is not None:
        low, high = np.asarray(node.bounds_min), np.asarray(node.bounds_max)
        return float(np.linalg.norm(p - np.clip(p, low, high)))
    center = node_center(node)
    return math.inf if center is None else math.dist(p, center)


class _Grounding:
    """Seen nodes to ground-truth nodes: same category, nearest box within the radius."""

    def __init__(
        self, gt: ObjectGraph, config: AttributionConfig, affordances: Affordances
    ) -> None:
        self.gt = gt
        self.config = config
        self.affordances = affordances
        self.hosts = hosts_of(gt)

    def node(self, seen: ObjectNode) -> tuple[NodeId, float] | None:
        """The true node and the seen center's distance to its box, or None."""
        center = node_center(seen)
        if center is None:
            return None
        category = self.affordances.category(seen.label)
        best: tuple[float, float, NodeId] | None = None
        for node in self.gt.non_root_nodes():
            if self.affordances.category(node.label) != category:
                continue
            distance = _box_distance_m(center, node)
            true_center = node_center(node)
            tie = math.inf if true_center is None else math.dist(center, true_center)
            if distance <= self.config.match_radius_m and (
                best is None or (distance, tie) < best[:2]
            ):
                best = (distance, tie, node.id)
        return None if best is None else (best[2], best[0])

    def key(self, skill: str, graph: ObjectGraph, node_id: NodeId | None) -> Key:
        if skill == DONE or node_id is None:
            return (DONE, "")
        if node_id not in graph:
            return (skill, f"seen:{node_id}")
        found = self.node(graph.node(node_id))
        if found is None:
            return (skill, f"seen:{node_id}")
        return (skill, unit_of(self.gt, found[0], self.hosts))


class _RulesWithPositions(RulePlanner):
    """The rule planner matching past targets by position (node ids of one-frame graphs
    do not last from one frame to the next)."""

    def __init__(self, radius_m: float) -> None:
        super().__init__()
        self.radius_m = radius_m

    def is_spent(
        self, graph: ObjectGraph, node: ObjectNode, skill: Skill, history: Sequence[ExecutedStep]
    ) -> bool:
        center = node_center(node)
        failures = 0
        for past in history:
            if past.step.skill != skill:
                continue
            same = past.step.node_id == node.id
            if not same and center is not None and past.target_xyz_m is not None:
                same = math.dist(center, past.target_xyz_m) <= self.radius_m
            if not same:
                continue
            if past.success:
                return True
            failures += 1
        return failures >= self.config.max_failures_per_node


def rule_choices(
    planner: RulePlanner, graph: ObjectGraph, history: Sequence[ExecutedStep] = ()
) -> list[tuple[str, NodeId | None]]:
    """Every (skill, node) the rule planner would choose on `graph`, one after the other
    (each taken as done before the next); [("done", None)] when it chooses nothing."""
    chosen: list[tuple[str, NodeId | None]] = []
    past = list(history)
    for _ in range(len(graph) * 4 + 1):
        step = planner.plan(graph, None, past)
        if step.done or step.node_id is None:
            break
        chosen.append((str(step.skill), step.node_id))
        target = graph.node(step.node_id) if step.node_id in graph else None
        center = None if target is None else node_center(target)
        past.append(ExecutedStep(step, True, target_xyz_m=center))
    return chosen or [(DONE, None)]


# -- the rule ----------------------------------------------------------------------------------


def attribute(record: TrialRecord, config: AttributionConfig | None = None) -> Attribution:
    """The failure category of a trial (module docstring; docs/benchmark.md)."""
    config = config or AttributionConfig()
    if record.success:
        return Attribution(None, "success")
    if record.crashed:
        return Attribution(FailureCategory.OTHER, f"crashed: {record.crashed}")
    affordances = Affordances()
    hosts = hosts_of(record.gt)
    unrevealed = [h for h in sorted(hosts) if record.revealed_at_s.get(h) is None]
    if not unrevealed:
        return Attribution(
            FailureCategory.OTHER, "every host was revealed: not a failure the breakdown knows"
        )
    grounding = _Grounding(record.gt, config, affordances)
    truth_rules = RulePlanner()
    # The rule planner on the seen graphs keeps its history as the planner did: by node id,
    # or by position for one-frame graphs.
    seen_rules = (
        _RulesWithPositions(config.same_target_radius_m) if record.frame_graphs else RulePlanner()
    )
    history: list[ExecutedStep] = []
    verdicts: list[StepVerdict] = []
    waiting: dict[int, set[str]] = {}  # step index -> unrevealed hosts that were right then
    for step in record.steps:
        truth = true_graph(record.gt, record.revealed_at_s, step.start_s, affordances)
        truth_keys = {
            grounding_key_true(skill, node_id, record.gt, hosts)
            for skill, node_id in rule_choices(truth_rules, truth)
        }
        open_hosts = {h for h in hosts if not _revealed_by(record.revealed_at_s, h, step.start_s)}
        right = tuple(sorted(k for k in truth_keys if k[1] in open_hosts))
        acceptable = {k for k in truth_keys if k[1] not in open_hosts and k[0] != DONE}
        waiting[step.index] = {k[1] for k in right}
        choice = grounding.key(step.skill, step.graph_seen, step.node_id)
        if choice in right:
            verdicts.append(_judge_attempt(step, choice, right, record, grounding, config))
        elif choice in acceptable or (choice[0] == DONE and not right):
            verdicts.append(StepVerdict(step.index, choice, "acceptable", right))
        else:
            seen = {
                grounding.key(skill, step.graph_seen, node_id)
                for skill, node_id in rule_choices(seen_rules, step.graph_seen, history)
            }
            misled = choice in seen
            category = FailureCategory.PERCEPTION if misled else FailureCategory.DECISION
            note = (
                "the rule planner would have chosen it too on the graph the planner saw"
                if misled
                else "the graph the planner saw allowed a right choice"
            )
            verdicts.append(StepVerdict(step.index, choice, "wrong", right, None, category, note))
        if not step.done and step.node_id is not None:
            seen_graph = step.graph_seen
            target = seen_graph.node(step.node_id) if step.node_id in seen_graph else None
            history.append(
                ExecutedStep(
                    PlanStep(Skill(step.skill), step.node_id),
                    bool(step.skill_success),
                    target_xyz_m=None if target is None else node_center(target),
                )
            )
    causes = _host_causes(unrevealed, verdicts, waiting, record)
    decided = [c for c in causes if c.step >= 0]
    if not decided:
        return Attribution(
            FailureCategory.OTHER,
            "no decision to judge (the run made no step)",
            hosts=tuple(causes),
            steps=tuple(verdicts),
        )
    first = min(decided, key=lambda c: (c.step, CATEGORIES.index(c.category)))
    return Attribution(
        first.category,
        f"{first.host}: {first.note}",
        first.step,
        first.host,
        tuple(causes),
        tuple(verdicts),
    )


def grounding_key_true(
    skill: str, node_id: NodeId | None, gt: ObjectGraph, hosts: Mapping[str, Skill]
) -> Key:
    """A rule choice on the true graph in ground-truth terms (no grounding needed)."""
    if skill == DONE or node_id is None:
        return (DONE, "")
    return (skill, unit_of(gt, node_id, hosts))


def _judge_attempt(
    step: TrialStep,
    choice: Key,
    right: tuple[Key, ...],
    record: TrialRecord,
    grounding: _Grounding,
    config: AttributionConfig,
) -> StepVerdict:
    host = choice[1]
    revealed = _revealed_by(record.revealed_at_s, host, step.end_s)
    if revealed:
        return StepVerdict(step.index, choice, "right", right, True)
    assert step.node_id is not None
    found = grounding.node(step.graph_seen.node(step.node_id))
    off_m = math.inf if found is None else found[1]
    if off_m > config.geometry_tolerance_m:
        note = (
            f"the skill's target lay {off_m:.2f} m from the true one's box "
            f"(tolerance {config.geometry_tolerance_m:.2f} m)"
        )
        category = FailureCategory.PERCEPTION
    else:
        note = f"{choice[0]} on {host} was right and the physics shows it not revealed"
        category = FailureCategory.ACTION
    return StepVerdict(step.index, choice, "right", right, False, category, note)


def _host_causes(
    unrevealed: Sequence[str],
    verdicts: Sequence[StepVerdict],
    waiting: Mapping[int, set[str]],
    record: TrialRecord,
) -> list[HostCause]:
    causes: dict[str, HostCause] = {}
    hidden_behind: dict[str, str] = {}
    hosts = hosts_of(record.gt)
    for host in unrevealed:
        attempts = [v for v in verdicts if v.choice[1] == host and v.verdict == "right"]
        if attempts:
            last = attempts[-1]
            assert last.category is not None
            causes[host] = HostCause(host, last.category, last.index, last.note)
            continue
        wrong = [v for v in verdicts if v.verdict == "wrong" and host in waiting[v.index]]
        if wrong:
            last = wrong[-1]
            assert last.category is not None
            what = "said done" if last.choice[0] == DONE else f"chose {last.choice[0]} on "
            what += "" if last.choice[0] == DONE else last.choice[1]
            causes[host] = HostCause(
                host, last.category, last.index, f"{what} while it waited; {last.note}"
            )
            continue
        if not any(host in names for names in waiting.values()):
            hider = _hider(record.gt, host)
            if hider is not None:
                hidden_behind[host] = unit_of(record.gt, hider, hosts)
                continue
        failed = [v for v in verdicts if v.verdict == "right" and v.revealed is False]
        last_index = verdicts[-1].index if verdicts else -1
        if failed:
            causes[host] = HostCause(
                host,
                FailureCategory.ACTION,
                last_index,
                "never tried: the step budget went to skills that failed",
            )
        else:
            causes[host] = HostCause(
                host,
                FailureCategory.DECISION,
                last_index,
                "never tried: the planner spent the step budget elsewhere",
            )
    for host, hider in hidden_behind.items():
        cause = causes.get(hider)
        if cause is not None:
            causes[host] = HostCause(host, cause.category, cause.step, f"hidden behind {hider}")
        else:
            causes[host] = HostCause(host, FailureCategory.OTHER, -1, f"hidden behind {hider}")
    return [causes[h] for h in unrevealed]
