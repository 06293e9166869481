"""The closed exploration loop: cover the room, plan, act, look at what the action revealed.

`ExplorationLoop` drives an `Explorer` (perception, SLAM, graph, planner) with a skill
library and a navigator, through the `Robot` protocol only:

1. survey from where the robot stands;
2. walk to the frontiers of the voxel map's unexplored space, looking around at every
   stop, until the reachable room is covered (or the viewpoint budget is spent);
3. plan on the graph; `done` ends the run;
4. run the skill on its target (the constructor is told which node was acted on right
   before the skill's effect is looked at, so revealed objects get the skill's relation);
   a failed skill is recorded and the run goes on;
5. look at the acted-on node from where the skill left the robot, then go back to 2 (the
   action may have opened new space) and 3, until the planner is done or the step budget
   is spent.

The loop keeps its state in `LoopState` (counters, records, the history the planner
sees), which a checkpoint stores after every step; `run` continues from any state, so a
run restored from a checkpoint goes on where the last complete step ended.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Literal, Protocol

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.agent import Explorer, PerceptionStep
from curiousbot.errors import CuriousbotError, RobotError
from curiousbot.graph.io import graph_to_dict
from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.skill import Skill
from curiousbot.planning.affordances import node_center
from curiousbot.planning.base import ExecutedStep, PlanContext, Planner, PlanStep
from curiousbot.robots.base import Frame, MotionResult, SE2Pose
from curiousbot.skills.base import (
    FailureReason,
    SkillContext,
    SkillProgram,
    SkillResult,
    SpaceQuery,
)

log = logging.getLogger(__name__)


class LoopConfig(BaseModel):
    """Budgets and looks of the exploration loop (ours: the paper gives none)."""

    model_config = ConfigDict(extra="forbid")

    max_steps: int = Field(30, ge=0, le=10_000, description="Skills the planner may run.")
    max_viewpoints: int = Field(
        16, ge=0, le=1_000, description="Frontier stops over the whole run."
    )
    viewpoints_per_round: int = Field(
        6, ge=0, le=1_000, description="Frontier stops before each planning round."
    )
    coverage_target: float = Field(
        0.95, ge=0.0, le=1.0, description="Covered fraction of the reachable floor to stop at."
    )
    viewpoint_headings: int = Field(3, ge=1, le=36, description="Views at each frontier stop.")
    viewpoint_step_rad: float = Field(0.5, gt=0.0, le=math.pi)
    look_headings: int = Field(3, ge=1, le=36, description="Views after a skill.")
    look_step_rad: float = Field(0.3, gt=0.0, le=math.pi)
    navigation_timeout_s: float = Field(60.0, gt=0.0, description="Robot time per walk.")


def graph_summary(graph: ObjectGraph) -> dict[str, Any]:
    """The graph as JSON (`curiousbot.graph.io` format) without the nodes' points: small
    enough to keep one per step, and still loadable with `graph_from_dict`."""
    data = graph_to_dict(graph)
    for node in data["nodes"]:
        node.pop("points", None)
    return data


class ExplorationNavigator(Protocol):
    """What the loop asks of the navigator (`curiousbot.skills.navigation.PathNavigator`)."""

    def go_to(
        self, goal: SE2Pose, *, ignore: tuple[NodeId, ...] = (), timeout_s: float = 60.0
    ) -> MotionResult: ...

    def next_viewpoint(self, avoid: Any = ()) -> SE2Pose | None: ...

    def coverage(self) -> Any: ...


Phase = Literal["survey", "viewpoint", "plan", "skill", "look", "done"]


@dataclass
class StepRecord:
    """One planner step as the run files keep it (`steps.jsonl`).

    `index` counts planner steps from 1; `before_rgb` / `after_rgb` are the camera images
    before the skill and after the look at its effect (not serialized). `graph_seen` is the
    graph the planner decided on (`graph_summary`: no points; for a planner without graph
    memory, its one-frame graph) and `robot_start_s` the robot clock when the step began:
    what the failure attribution of `curiousbot.eval.attribution` compares with the truth.
    """

    index: int
    plan: PlanStep
    result: SkillResult | None
    graph_nodes: int
    coverage: float | None
    timings_s: dict[str, float]
    robot_time_s: float
    planner_record: dict[str, Any] | None = None
    before_rgb: NDArray[np.uint8] | None = None
    after_rgb: NDArray[np.uint8] | None = None
    graph_seen: dict[str, Any] | None = None
    robot_start_s: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "index": self.index,
            "plan": self.plan.to_dict(),
            "result": None if self.result is None else self.result.to_dict(),
            "graph_nodes": self.graph_nodes,
            "coverage": self.coverage,
            "timings_s": {k: round(v, 4) for k, v in self.timings_s.items()},
            "robot_time_s": round(self.robot_time_s, 3),
            "planner_record": self.planner_record,
            "robot_start_s": None if self.robot_start_s is None else round(self.robot_start_s, 3),
            "graph_seen": self.graph_seen,
        }


@dataclass
class LoopState:
    """Everything of the loop a checkpoint must keep to continue a run."""

    surveyed: bool = False
    steps: int = 0
    viewpoints: int = 0
    frames: int = 0
    done: bool = False
    stop_reason: str = ""
    records: list[dict[str, Any]] = field(default_factory=list)  # StepRecord.to_dict()s
    coverage: float | None = None
    path_xy: list[tuple[float, float]] = field(default_factory=list)  # base, world frame
    wall_s: float = 0.0  # wall time of the run so far, across resumes
    # The planner's "done" step, the graph it saw and the robot clock then (None until done).
    final_plan: dict[str, Any] | None = None
    # Wall seconds spent per part of the loop, across resumes: survey, cover (frontier
    # walks and their looks), plan, skill, look (after a skill), checkpoint (the saves).
    phase_s: dict[str, float] = field(default_factory=dict)

    def add_phase_time(self, phase: str, seconds: float) -> None:
        """Add `seconds` of wall time to `phase` (states restored from older checkpoints
        have no `phase_s` yet)."""
        if not hasattr(self, "phase_s"):
            self.phase_s = {}
        self.phase_s[phase] = self.phase_s.get(phase, 0.0) + seconds


@dataclass
class LoopEvents:
    """Callbacks of a run (all optional): progress for displays, steps for the run files,
    every perceived frame for recordings (`curiousbot.viz.recording`)."""

    on_phase: Callable[[Phase, str], None] | None = None
    on_step: Callable[[StepRecord, LoopState], None] | None = None
    on_viewpoint: Callable[[LoopState], None] | None = None
    on_frame: Callable[[PerceptionStep], None] | None = None


@dataclass(frozen=True)
class ExplorationOutcome:
    """How a run ended."""

    steps: int
    done: bool  # the planner said done (else the step budget ran out or the robot failed)
    stop_reason: str
    coverage: float | None


class ExplorationLoop:
    """Runs the exploration loop (module docstring) on an `Explorer`."""

    def __init__(
        self,
        explorer: Explorer,
        skills: Mapping[Skill, SkillProgram],
        navigator: ExplorationNavigator,
        config: LoopConfig | None = None,
        *,
        task: Literal["explore", "collect"] = "explore",
        rng: np.random.Generator | None = None,
        clock: Callable[[], float] | None = None,
    ) -> None:
        self.explorer = explorer
        self.skills = dict(skills)
        self.navigator = navigator
        self.config = config or LoopConfig()
        self.task = task
        self.state = LoopState()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self._clock = clock or (lambda: 0.0)
        self._acted: tuple[Skill, NodeId] | None = None
        self._events = LoopEvents()
        # The view planners without graph memory (memoryless, vlm) are given: of the frames
        # since the last skill began, the one that detected the most (the robot "faces the
        # room" when it asks; the last frame of a frontier walk may face a bare wall).
        self._planning_view: PerceptionStep | None = None

    # -- perception helpers ---------------------------------------------------------
    @property
    def planner(self) -> Planner:
        return self.explorer.planner

    def _look(self) -> Frame:
        step = self.explorer.perceive()
        self._count_frame()
        return step.frame

    def _pose_world(self) -> SE2Pose:
        return SE2Pose.from_matrix(self.explorer.world_T_odom() @ self.robot.odometry().matrix())

    @property
    def robot(self) -> Any:
        return self.explorer.robot

    def _look_around(self, headings: int, step_rad: float, facing: float | None = None) -> None:
        """Views centered on `facing` (world yaw; default: the current heading)."""
        here = self._pose_world()
        center = here.yaw if facing is None else facing
        for index in range(headings):
            yaw = center + (index - (headings - 1) / 2.0) * step_rad
            odom = (
                np.linalg.inv(self.explorer.world_T_odom()) @ SE2Pose(here.x, here.y, yaw).matrix()
            )
            result = self.robot.move_base(SE2Pose.from_matrix(odom), 10.0)
            if not result.success:
                log.debug("look-around turn %d: %s", index, result.message)
            self._look()

    def _phase(self, phase: Phase, what: str, events: LoopEvents) -> None:
        log.info("%s: %s", phase, what)
        if events.on_phase is not None:
            events.on_phase(phase, what)

    @contextmanager
    def _timed(self, phase: str) -> Iterator[None]:
        """Adds the wall time of the block to `phase` in the state's `phase_s`."""
        started = time.perf_counter()
        try:
            yield
        finally:
            self.state.add_phase_time(phase, time.perf_counter() - started)

    def _coverage(self) -> float | None:
        try:
            return float(self.navigator.coverage().fraction)
        except CuriousbotError as exc:  # no map yet, or the robot is off the grid
            log.debug("coverage unavailable: %s", exc)
            return None

    # -- the loop ---------------------------------------------------------------------
    def run(
        self,
        events: LoopEvents | None = None,
        checkpoint: Callable[[LoopState], None] | None = None,
    ) -> ExplorationOutcome:
        """Explore until the planner is done or a budget runs out (module docstring).

        `checkpoint` is called after the survey, every frontier stop and every step, with
        the state to save; a run continued from a saved state never repeats a step.
        """
        events = events or LoopEvents()
        self._events = events
        cfg = self.config
        started = time.perf_counter()
        wall_before = self.state.wall_s

        def save() -> None:
            self.state.wall_s = wall_before + time.perf_counter() - started
            if checkpoint is not None:
                with self._timed("checkpoint"):
                    checkpoint(self.state)

        try:
            if not self.state.surveyed:
                self._phase("survey", "looking around from the start", events)
                with self._timed("survey"):
                    self.explorer.survey(on_view=lambda index, step: self._count_frame())
                self.state.surveyed = True
                save()
            while not self.state.done:
                self._cover(events, save)
                if self.state.steps >= cfg.max_steps:
                    self._finish(f"step budget of {cfg.max_steps} spent", done=False)
                    break
                with self._timed("plan"):
                    step = self._plan(events)
                if step.done:
                    self.state.final_plan = {
                        "plan": step.to_dict(),
                        "graph_seen": self._graph_seen(),
                        "robot_time_s": round(self._clock(), 3),
                    }
                    self._finish(step.reason, done=True)
                    save()
                    break
                record = self._act(step, events)
                self.state.records.append(record.to_dict())
                self.state.coverage = record.coverage
                if events.on_step is not None:
                    with self._timed("files"):
                        events.on_step(record, self.state)
                save()
        except RobotError as exc:
            self._finish(f"robot error: {exc}", done=False)
            save()
            raise
        save()
        return ExplorationOutcome(
            self.state.steps, self.state.done, self.state.stop_reason, self.state.coverage
        )

    def _count_frame(self) -> None:
        self.state.frames += 1
        latest = self.explorer.last_step
        if latest is not None and (
            self._planning_view is None
            or len(latest.detections or ()) >= len(self._planning_view.detections or ())
        ):
            self._planning_view = latest
        pose = self._pose_world()
        self.state.path_xy.append((round(pose.x, 3), round(pose.y, 3)))
        if self._events.on_frame is not None and self.explorer.last_step is not None:
            self._events.on_frame(self.explorer.last_step)

    def _graph_seen(self) -> dict[str, Any]:
        """The graph the planner just decided on, as `graph_summary` keeps it."""
        frame_graph = getattr(self.planner, "last_frame", None)
        if isinstance(frame_graph, ObjectGraph):
            return graph_summary(frame_graph)
        return graph_summary(self.explorer.graph)

    def _finish(self, reason: str, done: bool) -> None:
        self.state.done = True
        self.state.stop_reason = reason
        if not done:
            self.state.stop_reason = reason
        log.info("exploration ends: %s", reason)

    def _cover(self, events: LoopEvents, save: Callable[[], None]) -> None:
        """Walk to frontier viewpoints until covered or this round's budget is spent."""
        cfg = self.config
        for _ in range(cfg.viewpoints_per_round):
            if self.state.viewpoints >= cfg.max_viewpoints:
                return
            with self._timed("cover"):
                if not self._visit_viewpoint(events):
                    return
            if events.on_viewpoint is not None:
                events.on_viewpoint(self.state)
            save()

    def _visit_viewpoint(self, events: LoopEvents) -> bool:
        """Walk to the next frontier viewpoint and look around there; False if the room
        is covered or no viewpoint is left."""
        cfg = self.config
        covered = self._coverage()
        self.state.coverage = covered
        if covered is not None and covered >= cfg.coverage_target:
            return False
        goal = self.navigator.next_viewpoint()
        if goal is None:
            return False
        self.state.viewpoints += 1
        self._phase(
            "viewpoint",
            f"frontier stop {self.state.viewpoints} at ({goal.x:.2f}, {goal.y:.2f}), "
            f"coverage {0.0 if covered is None else covered:.2f}",
            events,
        )
        result = self.navigator.go_to(goal, timeout_s=cfg.navigation_timeout_s)
        if not result.success:
            log.info("frontier stop not reached: %s", result.message)
        self._look_around(cfg.viewpoint_headings, cfg.viewpoint_step_rad)
        return True

    def _plan(self, events: LoopEvents) -> PlanStep:
        pose = self._pose_world()
        last = self._planning_view or self.explorer.last_step
        context = PlanContext(
            robot_xy_m=(pose.x, pose.y),
            task=self.task,
            rgb=None if last is None else last.frame.rgb,
            detections=None if last is None else last.detections,
        )
        step = self.planner.plan(self.explorer.graph, None, self.explorer.history, context)
        self._phase("plan", f"{step.skill} {step.node_id!r}: {step.reason}", events)
        return step

    def _ground(self, step: PlanStep) -> NodeId | None:
        """The graph node a step acts on. Planners without graph memory (memoryless) name
        a node of their one-frame graph: the nearest graph node of the same label."""
        frame_graph = getattr(self.planner, "last_frame", None)
        if frame_graph is None:
            return step.node_id if step.node_id in self.explorer.graph else None
        if step.node_id not in frame_graph:
            return None
        seen = frame_graph.node(step.node_id)
        center = node_center(seen)
        same = [n for n in self.explorer.graph.non_root_nodes() if n.label == seen.label]
        if not same or center is None:
            return None

        def distance(node: Any) -> float:
            other = node_center(node)
            return math.inf if other is None else math.dist(other, center)

        return min(same, key=distance).id

    def _act(self, step: PlanStep, events: LoopEvents) -> StepRecord:
        """Run one step's skill, look at its effect, record it in the history."""
        timings: dict[str, float] = {}
        robot_start = self._clock()
        graph_seen = self._graph_seen()
        before = self.explorer.last_step.frame.rgb if self.explorer.last_step else None
        self.state.steps += 1
        index = self.state.steps
        skill = step.skill
        assert isinstance(skill, Skill)  # not done
        node_id = self._ground(step)
        started = time.perf_counter()
        if node_id is None:
            result = SkillResult.failed(
                skill,
                step.node_id if step.node_id is not None else "?",
                FailureReason.TARGET_LOST,
                f"no node {step.node_id!r} in the graph to act on",
            )
        elif skill not in self.skills:
            result = SkillResult.failed(
                skill, node_id, FailureReason.UNREACHABLE, f"no program for skill {skill.value!r}"
            )
        else:
            self._phase("skill", f"{skill.value} on {node_id!r}", events)
            explored_before = {n.id: n.explored for n in self.explorer.graph.non_root_nodes()}
            result = self._run_skill(skill, node_id)
            if not result.success and not result.moved:
                # Nothing was revealed: what the skill marked explored may be tried again.
                graph = self.explorer.graph
                for known, was in explored_before.items():
                    if known in graph:
                        graph.node(known).explored = was
        timings["skill"] = time.perf_counter() - started
        self.state.add_phase_time("skill", timings["skill"])
        self._planning_view = None  # the room may have changed: views from here on
        target = None if node_id is None or node_id not in self.explorer.graph else node_id
        started = time.perf_counter()
        acted = result.success or bool(result.moved)
        if acted and self._acted is None and node_id is not None and node_id in self.explorer.graph:
            # The skill did not say when it acted: its effect is looked at now. A skill that
            # failed and moved nothing revealed nothing (and the node stays unexplored, so
            # the planner may try it again).
            self._notify(skill, node_id)
        if target is not None:
            self._phase("look", f"looking at {target!r}", events)
            self._look_at(target)
        timings["look"] = time.perf_counter() - started
        self.state.add_phase_time("look", timings["look"])
        self._acted = None
        graph = self.explorer.graph
        # The looks may have merged the target into another node: then it has no center.
        center = node_center(graph.node(target)) if target is not None and target in graph else None
        self.explorer.history.append(
            ExecutedStep(
                PlanStep(skill, node_id, step.reason, step.planner) if node_id else step,
                result.success,
                note=result.message if result.success else f"{result.reason}: {result.message}",
                target_xyz_m=center,
                blocked_by=result.blocked_by,
            )
        )
        record_of_plan = self.planner.last_record
        return StepRecord(
            index=index,
            plan=step,
            result=result,
            graph_nodes=len(self.explorer.graph) - 1,
            coverage=self._coverage(),
            timings_s=timings,
            robot_time_s=self._clock() - robot_start,
            planner_record=None if record_of_plan is None else record_of_plan.to_dict(),
            before_rgb=before,
            after_rgb=self.explorer.last_step.frame.rgb if self.explorer.last_step else None,
            graph_seen=graph_seen,
            robot_start_s=robot_start,
        )

    def _notify(self, skill: Skill, node_id: NodeId) -> None:
        try:
            self.explorer.constructor.notify_action(skill, node_id)
        except CuriousbotError as exc:  # the node was merged away while the skill ran
            log.warning("cannot mark %s on %r: %s", skill.value, node_id, exc)
        self._acted = (skill, node_id)

    def _run_skill(self, skill: Skill, node_id: NodeId) -> SkillResult:
        """The skill program on the node; an ordinary error becomes a failed result."""
        space_map = self.explorer.constructor.space_map
        context = SkillContext(
            robot=self.robot,
            graph=self.explorer.graph,
            look=self._look,
            world_T_odom=self.explorer.world_T_odom,
            navigator=self.navigator,
            rng=self.rng,
            notify_action=self._notify,
            space_map=space_map if isinstance(space_map, SpaceQuery) else None,
        )
        try:
            return self.skills[skill].run(context, node_id)
        except RobotError:
            raise
        except CuriousbotError as exc:
            log.warning("%s on %r failed: %s", skill.value, node_id, exc)
            return SkillResult.failed(skill, node_id, FailureReason.TARGET_LOST, str(exc))

    def _look_at(self, node_id: NodeId) -> None:
        """Views of the acted-on node from where the robot stands."""
        graph = self.explorer.graph
        center = node_center(graph.node(node_id)) if node_id in graph else None
        here = self._pose_world()
        facing = None
        if center is not None and math.hypot(center[0] - here.x, center[1] - here.y) > 0.2:
            facing = math.atan2(center[1] - here.y, center[0] - here.x)
        self._look_around(self.config.look_headings, self.config.look_step_rad, facing)
