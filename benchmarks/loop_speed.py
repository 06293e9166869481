"""Where the wall time of an exploration trial goes: per loop phase and per resource.

Runs `curiousbot explore SCENE --seed K` (the default pipeline, the rule planner) for
scenes x seeds one after the other in this process, and prints one row per trial and a
mean row per scene:

- loop phases (`metrics.json` `phase_s`, kept by `curiousbot.exploration`): survey, cover
  (frontier walks and their looks), plan, skill (and each skill's share, from
  `steps.jsonl`), look (after a skill), checkpoint (saves), files (step images, graph);
- resources, timed here around the public calls that do the work: physics
  (`SimWorld.step`), render (`SimWorld.render`), SLAM (`PoseEstimator.estimate`), detect
  (`Detector.detect`), graph (`GraphConstructor.update`, of which voxel: the voxel map's
  integration and obstruction scoring), navigation planning (`PathNavigator` floor grids
  and path searches), and the rest (python control ticks, IK, skill geometry, ...);
- the robot's own clock (simulated seconds) and the frame count.

    MUJOCO_GL=egl .venv/bin/python benchmarks/loop_speed.py                      # 7 scenes, seed 0
    MUJOCO_GL=egl .venv/bin/python benchmarks/loop_speed.py --scenes household --seeds 0 1 2

The last line reads `trial_s_mean=<f> physics_s=<f> render_s=<f> slam_s=<f> graph_s=<f>
nav_s=<f> other_s=<f> success_rate=<f>` (means per trial). The machine is shared: note the
load (printed from `os.getloadavg`) next to the times.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections import defaultdict
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

from rich.console import Console
from rich.table import Table

SCENES = (
    "flip_boxes",
    "open_drawers",
    "check_underneath",
    "push_boxes",
    "lift_cloth",
    "household",
    "two_rooms",
)
RESOURCES = ("physics", "render", "slam", "detect", "graph", "voxel", "nav")
PHASES = ("survey", "cover", "plan", "skill", "look", "checkpoint", "files")


class Timers:
    """Wall seconds per resource, accumulated by wrappers around class methods; a call
    inside another call of the same resource counts once."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)
        self._depth: dict[str, int] = defaultdict(int)
        self._undo: list[Callable[[], None]] = []

    def wrap(self, owner: type, name: str, resource: str) -> None:
        original = getattr(owner, name)

        def timed(*args: Any, **kwargs: Any) -> Any:
            if self._depth[resource]:
                return original(*args, **kwargs)
            self._depth[resource] += 1
            started = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                self.seconds[resource] += time.perf_counter() - started
                self._depth[resource] -= 1

        setattr(owner, name, timed)
        self._undo.append(lambda: setattr(owner, name, original))

    def reset(self) -> None:
        self.seconds.clear()

    def remove(self) -> None:
        for undo in reversed(self._undo):
            undo()


@contextmanager
def installed_timers() -> Iterator[Timers]:
    from curiousbot.mapping.floor_grid import FloorGrid
    from curiousbot.mapping.voxel_map import VoxelMap
    from curiousbot.perception.constructor import GraphConstructor
    from curiousbot.robots.sim.detector import SimDetector
    from curiousbot.sim.world import SimWorld
    from curiousbot.skills import navigation
    from curiousbot.slam.rgbd import RgbdSlam

    timers = Timers()
    timers.wrap(SimWorld, "step", "physics")
    timers.wrap(SimWorld, "render", "render")
    timers.wrap(RgbdSlam, "estimate", "slam")
    timers.wrap(SimDetector, "detect", "detect")
    timers.wrap(GraphConstructor, "update", "graph")
    timers.wrap(VoxelMap, "integrate", "voxel")
    timers.wrap(VoxelMap, "update_obstructions", "voxel")
    timers.wrap(FloorGrid, "build", "nav")
    for name in ("plan_path", "cost_to_go", "first_plannable", "coverage", "next_viewpoint"):
        if hasattr(navigation, name):
            original = getattr(navigation, name)
            setattr(navigation, name, _timed_function(timers, original, "nav"))
    try:
        yield timers
    finally:
        timers.remove()


def _timed_function(timers: Timers, function: Callable[..., Any], resource: str) -> Any:
    def timed(*args: Any, **kwargs: Any) -> Any:
        if timers._depth[resource]:
            return function(*args, **kwargs)
        timers._depth[resource] += 1
        started = time.perf_counter()
        try:
            return function(*args, **kwargs)
        finally:
            timers.seconds[resource] += time.perf_counter() - started
            timers._depth[resource] -= 1

    return timed


def skill_seconds(run_dir: Path) -> dict[str, float]:
    """Wall seconds per skill name over the run's steps (`steps.jsonl`)."""
    seconds: dict[str, float] = defaultdict(float)
    path = run_dir / "steps.jsonl"
    if path.exists():
        for line in path.read_text(encoding="utf-8").splitlines():
            record = json.loads(line)
            seconds[str(record["plan"]["skill"])] += float(record["timings_s"].get("skill", 0.0))
    return dict(seconds)


def trial(scene: str, seed: int, out: Path, timers: Timers) -> dict[str, Any]:
    from curiousbot.eval.explore import run_explore

    timers.reset()
    started = time.perf_counter()
    metrics = run_explore(scene, out, seed=seed, report=False)
    trial_s = time.perf_counter() - started
    resources = {name: timers.seconds.get(name, 0.0) for name in RESOURCES}
    # voxel is part of graph, nav planning runs inside skills and walks
    accounted = sum(v for k, v in resources.items() if k != "voxel")
    return {
        "scene": scene,
        "seed": seed,
        "success": bool(metrics.get("success")),
        "trial_s": trial_s,
        "robot_s": float(metrics.get("robot_time_s", 0.0)),
        "frames": int(metrics.get("frames", 0)),
        "steps": int(metrics.get("steps", 0)),
        "phases": dict(metrics.get("phase_s", {})),
        "skills": skill_seconds(out),
        "resources": resources,
        "other_s": trial_s - accounted,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", nargs="+", default=list(SCENES))
    parser.add_argument("--seeds", nargs="+", type=int, default=[0])
    parser.add_argument("--out", type=Path, default=Path("/tmp/curiousbot-bench-loop-speed"))
    parser.add_argument("--json", type=Path, default=None, help="Also write the rows here.")
    args = parser.parse_args()

    from curiousbot.sim.gl import configure_gl

    configure_gl()
    rows: list[dict[str, Any]] = []
    load_before = os.getloadavg()[0]
    with installed_timers() as timers:
        for scene in args.scenes:
            for seed in args.seeds:
                row = trial(scene, seed, args.out / scene / str(seed), timers)
                rows.append(row)
                print(
                    f"{scene} seed {seed}: {'ok' if row['success'] else 'FAIL'} "
                    f"{row['trial_s']:.1f} s (load {os.getloadavg()[0]:.1f})",
                    file=sys.stderr,
                    flush=True,
                )
    load_after = os.getloadavg()[0]

    table = Table(title=f"wall seconds per trial (load {load_before:.1f} -> {load_after:.1f})")
    columns = ["scene", "seed", "ok", "trial", "robot", "frames", "steps"]
    columns += list(PHASES) + list(RESOURCES) + ["other", "skills"]
    for column in columns:
        table.add_column(column, justify="left" if column in ("scene", "skills") else "right")

    def cells(group: list[dict[str, Any]], seed: str) -> list[str]:
        n = len(group)

        def mean(get: Callable[[dict[str, Any]], float]) -> float:
            return sum(get(r) for r in group) / n

        skills: dict[str, float] = defaultdict(float)
        for r in group:
            for name, seconds in r["skills"].items():
                skills[name] += seconds / n
        out = [
            group[0]["scene"],
            seed,
            f"{sum(r['success'] for r in group)}/{n}",
            f"{mean(lambda r: r['trial_s']):.1f}",
            f"{mean(lambda r: r['robot_s']):.0f}",
            f"{mean(lambda r: r['frames']):.0f}",
            f"{mean(lambda r: r['steps']):.1f}",
        ]
        out += [f"{mean(lambda r, p=p: r['phases'].get(p, 0.0)):.1f}" for p in PHASES]
        out += [f"{mean(lambda r, k=k: r['resources'][k]):.1f}" for k in RESOURCES]
        out.append(f"{mean(lambda r: r['other_s']):.1f}")
        out.append(" ".join(f"{k}:{v:.1f}" for k, v in sorted(skills.items())))
        return out

    for scene in args.scenes:
        group = [r for r in rows if r["scene"] == scene]
        for row in group:
            table.add_row(*cells([row], str(row["seed"])))
        if len(group) > 1:
            table.add_row(*cells(group, "mean"), style="bold")
    Console(width=250).print(table)
    if args.json is not None:
        args.json.write_text(json.dumps(rows, indent=1) + "\n", encoding="utf-8")

    def mean_of(get: Callable[[dict[str, Any]], float]) -> float:
        return sum(get(r) for r in rows) / max(len(rows), 1)

    print(
        f"trial_s_mean={mean_of(lambda r: r['trial_s']):.1f} "
        + " ".join(
            f"{k}_s={mean_of(lambda r, k=k: r['resources'][k]):.1f}"
            for k in ("physics", "render", "slam", "graph", "nav")
        )
        + f" other_s={mean_of(lambda r: r['other_s']):.1f} "
        f"success_rate={mean_of(lambda r: float(r['success'])):.3f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
