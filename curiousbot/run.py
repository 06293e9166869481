"""One exploration run on any robot: the loop, its checkpoints and its files in one folder.

`ExplorationRun` puts an `Explorer` (built by `build_explorer`), the skill library and the
path navigator into an `ExplorationLoop` and writes, in its folder, as the run goes:

- `status.json`: the phase the run is in (survey, viewpoint, plan, skill, look, done);
- `steps.jsonl`: one line per planner step (plan, skill result, graph size, timings);
- `images/step_<k>_before.png`, `images/step_<k>_after.png`: the camera before the skill
  and after the look at its effect;
- `graph.json`, `graph.txt`: the graph after the latest step;
- `checkpoint/`: the state to continue from (`curiousbot.checkpoint`).

`finish` adds `metrics.json` (robot-agnostic figures, with the planner's final "done" step
and the graph it saw; evaluation adds success and scores) and `map.npz` (the voxel map's
top-down labels and the robot's path, for reports). Every file is written atomically; a
run resumed from its folder rewrites the step log from the checkpoint, so no step is lost
or counted twice.
"""

from __future__ import annotations

import io
import json
import logging
import resource
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from PIL import Image

from curiousbot.agent import Explorer, PerceptionStep
from curiousbot.checkpoint import RunCheckpoint
from curiousbot.exploration import (
    ExplorationLoop,
    ExplorationOutcome,
    LoopConfig,
    LoopEvents,
    LoopState,
    Phase,
    StepRecord,
)
from curiousbot.graph.io import save_graph
from curiousbot.graph.serialize import serialize
from curiousbot.graph.skill import Skill
from curiousbot.mapping import VoxelMap
from curiousbot.outputs import make_dir, write_bytes, write_text
from curiousbot.planning.goal import Goal, GoalPlanner
from curiousbot.skills.base import SkillProgram
from curiousbot.skills.navigation import NavigationConfig, PathNavigator

log = logging.getLogger(__name__)

RUN_FILES = ("status.json", "steps.jsonl", "graph.json", "graph.txt", "metrics.json", "map.npz")


def peak_rss_mb() -> float:
    """The process's peak resident memory so far, in MB (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def png_bytes(rgb: np.ndarray) -> bytes:
    """Lossless PNG at zlib level 1: about twice as fast to write as the default level 6,
    for files about a fifth larger (two images per step)."""
    buffer = io.BytesIO()
    Image.fromarray(rgb).save(buffer, format="PNG", compress_level=1)
    return buffer.getvalue()


@dataclass
class RunSummary:
    """What a run reports about itself (no ground truth: that is evaluation's)."""

    outcome: ExplorationOutcome
    state: LoopState
    metrics: dict[str, Any] = field(default_factory=dict)


class ExplorationRun:
    """An exploration run writing its files in `out_dir` (module docstring)."""

    def __init__(
        self,
        explorer: Explorer,
        skills: Mapping[Skill, SkillProgram],
        out_dir: Path,
        *,
        loop_config: LoopConfig | None = None,
        navigation: NavigationConfig | None = None,
        goal: str | None = None,
        task: Literal["explore", "collect"] = "explore",
        identity: Mapping[str, Any] | None = None,
        rng: np.random.Generator | None = None,
        clock: Callable[[], float] | None = None,
        on_phase: Callable[[Phase, str, LoopState], None] | None = None,
        extra_state: Mapping[str, Any] | None = None,
        on_frame: Callable[[PerceptionStep], None] | None = None,
    ) -> None:
        self.explorer = explorer
        self.extra_state = dict(extra_state or {})
        self.out_dir = Path(out_dir)
        self.goal = None if goal is None else Goal.parse(goal)
        if self.goal is not None:
            explorer.planner = GoalPlanner(explorer.planner, self.goal)
        self.navigator = PathNavigator(
            explorer.robot,
            explorer.world_T_odom,
            lambda: _voxel_map(self.explorer),
            lambda: self.explorer.graph,
            navigation,
            perceive=lambda: self.loop._look(),
        )
        self.loop = ExplorationLoop(
            explorer,
            skills,
            self.navigator,
            loop_config,
            task="collect" if self.goal is not None else task,
            rng=rng,
            clock=clock,
        )
        self.identity = dict(identity or {})
        self.identity["goal"] = None if self.goal is None else self.goal.category
        self.checkpoints = RunCheckpoint(self.out_dir)
        self._on_phase = on_phase
        self._on_frame = on_frame
        self._robot_clock = clock

    # -- checkpoints -----------------------------------------------------------------
    def _state(self) -> dict[str, Any]:
        explorer = self.explorer
        return {
            "loop": self.loop.state,
            "constructor": explorer.constructor,
            "pose_estimator": explorer.pose_estimator,
            "history": explorer.history,
            "frames_seen": explorer.frames_seen,
            "last_step": explorer.last_step,
            "navigator": {
                "visited": self.navigator.visited,
                "viewpoints_given": self.navigator.viewpoints_given,
            },
            "rng": self.loop.rng.bit_generator.state,
            "extra": self.extra_state,
        }

    def save_checkpoint(self, state: LoopState | None = None) -> None:
        self.checkpoints.save(self._state(), self.explorer.robot, self.identity)

    def resume(self) -> dict[str, Any]:
        """Continue from the folder's checkpoint (robot state included where it has one);
        returns the `extra_state` saved with it."""
        state = self.checkpoints.load(self.explorer.robot, self.identity)
        explorer = self.explorer
        explorer.constructor = state["constructor"]
        explorer.pose_estimator = state["pose_estimator"]
        explorer.history = state["history"]
        explorer.frames_seen = state["frames_seen"]
        explorer.last_step = state["last_step"]
        self.navigator.visited = state["navigator"]["visited"]
        self.navigator.viewpoints_given = state["navigator"]["viewpoints_given"]
        self.loop.rng.bit_generator.state = state["rng"]
        self.loop.state = state["loop"]
        self._write_steps(self.loop.state)
        log.info(
            "resumed after %d step(s), %d frame(s)", self.loop.state.steps, explorer.frames_seen
        )
        extra = state["extra"]
        assert isinstance(extra, dict)
        return extra

    # -- files -------------------------------------------------------------------------
    def _status(self, phase: Phase, what: str) -> None:
        state = self.loop.state
        status = {"phase": phase, "what": what, "step": state.steps, "frames": state.frames}
        write_text(self.out_dir / "status.json", json.dumps(status) + "\n")
        if self._on_phase is not None:
            self._on_phase(phase, what, state)

    def _write_steps(self, state: LoopState) -> None:
        lines = "".join(json.dumps(record) + "\n" for record in state.records)
        write_text(self.out_dir / "steps.jsonl", lines)

    def _write_graph(self) -> None:
        graph = self.explorer.graph
        save_graph(graph, self.out_dir / "graph.json")
        write_text(self.out_dir / "graph.txt", serialize(graph))

    def _on_step(self, record: StepRecord, state: LoopState) -> None:
        images = self.out_dir / "images"
        make_dir(images)
        for when, rgb in (("before", record.before_rgb), ("after", record.after_rgb)):
            if rgb is not None:
                write_bytes(images / f"step_{record.index}_{when}.png", png_bytes(rgb))
        self._write_steps(state)
        self._write_graph()

    # -- the run -----------------------------------------------------------------------
    def run(self) -> ExplorationOutcome:
        """Run (or continue) the loop to its end, checkpointing after every step."""
        events = LoopEvents(
            on_phase=self._status,
            on_step=self._on_step,
            on_frame=self._on_frame,
        )

        def checkpoint(state: LoopState) -> None:
            self.save_checkpoint(state)

        outcome = self.loop.run(events, checkpoint)
        self._write_graph()
        self._status("done", outcome.stop_reason)
        return outcome

    def finish(self, outcome: ExplorationOutcome, extra: Mapping[str, Any] | None = None) -> dict:
        """Write `metrics.json` and `map.npz`; return the metrics."""
        state = self.loop.state
        skills = [record["result"] for record in state.records if record["result"] is not None]
        metrics: dict[str, Any] = {
            "steps": state.steps,
            "done": outcome.done,
            "stop_reason": outcome.stop_reason,
            "skills": skills,
            "skills_succeeded": sum(1 for s in skills if s["success"]),
            "coverage": None if state.coverage is None else round(state.coverage, 4),
            "viewpoints": state.viewpoints,
            "frames": state.frames,
            "nodes": len(self.explorer.graph) - 1,
            "goal": None if self.goal is None else self.goal.text,
            "planner": self.explorer.planner.name,
            "wall_s": round(state.wall_s, 2),
            "phase_s": {k: round(v, 3) for k, v in getattr(state, "phase_s", {}).items()},
            "peak_rss_mb": round(peak_rss_mb(), 1),
            "final_plan": state.final_plan,
        }
        if self._robot_clock is not None:
            metrics["robot_time_s"] = round(self._robot_clock(), 2)
        metrics.update(extra or {})
        write_text(self.out_dir / "metrics.json", json.dumps(metrics, indent=2) + "\n")
        self._write_map()
        return metrics

    def _write_map(self) -> None:
        """Top-down voxel labels (the most informative label of each column) and the path."""
        voxel_map = _voxel_map(self.explorer)
        if voxel_map is None:
            return
        labels = voxel_map.labels
        buffer = io.BytesIO()
        np.savez_compressed(
            buffer,
            labels=labels,
            origin_m=np.asarray(voxel_map.grid.origin, dtype=np.float64),
            voxel_size_m=np.float64(voxel_map.grid.voxel_size_m),
            path_xy=np.asarray(self.loop.state.path_xy, dtype=np.float64).reshape(-1, 2),
        )
        write_bytes(self.out_dir / "map.npz", buffer.getvalue())


def _voxel_map(explorer: Explorer) -> Any:
    space_map = explorer.constructor.space_map
    return space_map if isinstance(space_map, VoxelMap) else None
