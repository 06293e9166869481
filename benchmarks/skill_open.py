"""The `open` skill over built-in and variant scenes, judged from the physics.

    PYTHONPATH=. .venv/bin/python benchmarks/skill_open.py [--seeds 0-9] [--name handle]
        [--scenes cabinet_corner,open_drawers,...] [--width 640]

For every scene and seed: the skill bench (`tests/skills/harness.py`: sim robot, rendered
frames, the noisy sim detector, `rgbd` SLAM, graph constructor with voxel map) looks around
from the robot's start; then, for every host the scene hides something in that `open`
reveals (a cabinet, a drawer), the benchmark names a graph node for it as a planner would
(`--name handle`: the handle node nearest the true handle, `panel`: the door or drawer
node, `unit`: the cabinet or drawer unit; `mixed` rotates through the three by seed) and
runs `OpenSkill` on it. The loop's protocol follows: `notify_action`, one look. Then one
second of physics passes (a drawer creeps back after release) and the host is judged by
`curiousbot.sim.reveal_state` (door >= 0.8 rad, drawer >= half its travel).

Built-in scenes: cabinet_corner, household, open_drawers; variants:
tests/skills/scenes/open_*.yaml (cabinets and drawer units over the format's range of
sizes, yaws, handle heights and drawer counts).

Columns: scene, seed, host, the node named, articulation the skill inferred, success by
the skill's own report, revealed by physics (and the measure), failure reason, grasp
attempts, robot time and wall time of the skill, and whether a hidden object of the host
was attached `inside` after the look. The last line:

    skill=open success_rate=<revealed/runs> reported_rate=<...> wall_s_mean=<...>
      robot_s_mean=<...> runs=<N>
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import statistics
import time
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
from rich.console import Console
from rich.table import Table

import curiousbot.sim  # noqa: F401  (GL set-up before any renderer)
from curiousbot import categories as cat
from curiousbot.graph.node import NodeId
from curiousbot.graph.relation import Relation
from curiousbot.sim.ground_truth import reveals
from curiousbot.sim.reveal_state import host_states
from curiousbot.sim.scene import load_scene
from curiousbot.skills.open import OpenSkill
from tests.skills.harness import SkillBench, skill_bench

ROOT = Path(__file__).resolve().parents[1]
BUILTIN = ("cabinet_corner", "household", "open_drawers")
VARIANTS = tuple(sorted(str(p) for p in (ROOT / "tests/skills/scenes").glob("open_*.yaml")))
NAMES = ("handle", "panel", "unit")


@dataclass
class Row:
    scene: str
    seed: int
    host: str
    named: str
    kind: str
    success: bool
    revealed: bool
    measure: float
    threshold: float
    reason: str
    attempts: int
    robot_s: float
    wall_s: float
    inside: str


def _seeds(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        if "-" in part:
            low, high = part.split("-")
            out.extend(range(int(low), int(high) + 1))
        elif part:
            out.append(int(part))
    return out


def _host_bodies(host: str, label: str) -> tuple[str, str, str]:
    """(handle body, panel body, unit body) of a host in the simulator."""
    if label == cat.CABINET:
        return f"{host}/door/handle", f"{host}/door", host
    return f"{host}/handle", host, host.split("/")[0]


def _nearest(bench: SkillBench, labels: tuple[str, ...], xyz: np.ndarray) -> NodeId | None:
    best: tuple[float, NodeId] | None = None
    for node in bench.graph.non_root_nodes():
        if node.label not in labels or node.centroid is None:
            continue
        distance = float(np.linalg.norm(node.centroid - xyz))
        if distance < 0.4 and (best is None or distance < best[0]):
            best = (distance, node.id)
    return None if best is None else best[1]


def _target(bench: SkillBench, host: str, label: str, name: str) -> NodeId | None:
    """The graph node a planner would name for this host (benchmark-side, from truth)."""
    handle_body, panel_body, unit_body = _host_bodies(host, label)
    world = bench.world
    handle = world.body_pose(handle_body)
    bar = handle[:3, 3] + 0.035 * handle[:3, 0]
    if name == "handle":
        return _nearest(bench, (cat.HANDLE,), bar)
    if name == "panel":
        return _nearest(bench, (cat.DOOR, cat.DRAWER), world.body_pose(panel_body)[:3, 3] + 0.0)
    unit = world.scene.object(unit_body)
    centre = np.array([unit.pose.x, unit.pose.y, unit.z_m + unit.size_m[2] / 2.0])
    found = _nearest(bench, (cat.CABINET, cat.DRAWER_UNIT), centre)
    return found if found is not None else _nearest(bench, (cat.DOOR, cat.DRAWER), bar)


def _inside_attached(bench: SkillBench, hidden: tuple[str, ...]) -> str:
    """How many of the host's hidden objects hang `inside` some node after the look."""
    world = bench.world
    found = 0
    for name in hidden:
        obj = world.scene.object(name)
        xyz = world.body_pose(name)[:3, 3]
        for node in bench.graph.non_root_nodes():
            if node.centroid is None or node.label != obj.category:
                continue
            near = float(np.linalg.norm(node.centroid[:2] - xyz[:2])) < 0.25
            if near and any(r is Relation.INSIDE for _, r in bench.graph.parents(node.id)):
                found += 1
                break
    return f"{found}/{len(hidden)}"


def run_scene(scene: str, seed: int, name: str, width: int) -> list[Row]:
    rows: list[Row] = []
    label = Path(scene).stem
    loaded = load_scene(scene, seed=seed)
    targets = [r for r in reveals(loaded).values() if r.skill == "open"]
    skill = OpenSkill()
    with skill_bench(scene, seed, width=width, height=width * 3 // 4) as bench:
        for index, reveal in enumerate(sorted(targets, key=lambda r: r.host)):
            naming = NAMES[(seed + index) % 3] if name == "mixed" else name
            node_id = _target(bench, reveal.host, reveal.host_label, naming)
            if node_id is None:
                rows.append(
                    Row(label, seed, reveal.host, f"({naming}: none)", "-", False, False,
                        math.nan, math.nan, "no node", 0, 0.0, 0.0, "-")
                )
                continue
            node_label = bench.graph.node(node_id).label
            start = time.perf_counter()
            result = skill.run(bench.context, node_id)
            wall = time.perf_counter() - start
            bench.explorer.constructor.notify_action("open", node_id)
            bench.context.look()
            bench.world.settle(1.0)
            state = host_states(bench.world)[reveal.host]
            kind = {1.0: "door", 0.0: "drawer"}.get(result.measures.get("door", -1.0), "-")
            rows.append(
                Row(
                    scene=label,
                    seed=seed,
                    host=reveal.host,
                    named=f"{node_label} {node_id}",
                    kind=kind,
                    success=result.success,
                    revealed=state.revealed,
                    measure=state.measure,
                    threshold=state.threshold,
                    reason="" if result.reason is None else result.reason.value,
                    attempts=result.attempts,
                    robot_s=result.duration_s,
                    wall_s=wall,
                    inside=_inside_attached(bench, reveal.hidden),
                )
            )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", default="0-9")
    parser.add_argument("--scenes", default=",".join((*BUILTIN, *VARIANTS)))
    parser.add_argument("--name", choices=(*NAMES, "mixed"), default="handle")
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--debug", action="store_true", help="log the skill's every step")
    args = parser.parse_args()
    logging.basicConfig(level=logging.ERROR)
    if args.debug:
        logging.getLogger("curiousbot.skills").setLevel(logging.DEBUG)
    console = Console(width=200)
    table = Table(title=f"open skill, naming the {args.name}")
    for column in (
        "scene", "seed", "host", "named", "kind", "success", "revealed", "measure",
        "reason", "tries", "robot s", "wall s", "inside",
    ):
        table.add_column(column)
    rows: list[Row] = []
    for scene in [s for s in args.scenes.split(",") if s]:
        for seed in _seeds(args.seeds):
            for row in run_scene(scene, seed, args.name, args.width):
                rows.append(row)
                table.add_row(
                    row.scene, str(row.seed), row.host, row.named, row.kind,
                    "yes" if row.success else "no", "yes" if row.revealed else "NO",
                    f"{row.measure:.2f} / {row.threshold:.2f}", row.reason, str(row.attempts),
                    f"{row.robot_s:.1f}", f"{row.wall_s:.2f}", row.inside,
                )
                print(
                    f"{row.scene} {row.seed} {row.host} {row.named} {row.kind} "
                    f"success={row.success} revealed={row.revealed} "
                    f"measure={row.measure:.3f} reason={row.reason} tries={row.attempts} "
                    f"robot_s={row.robot_s:.1f} wall_s={row.wall_s:.2f} inside={row.inside}",
                    flush=True,
                )
    console.print(table)
    runs = len(rows)
    revealed = sum(r.revealed for r in rows)
    reported = sum(r.success for r in rows)
    walls = [r.wall_s for r in rows if r.wall_s > 0] or [0.0]
    robots = [r.robot_s for r in rows if r.robot_s > 0] or [0.0]
    print(
        f"skill=open success_rate={revealed / max(runs, 1):.3f} "
        f"reported_rate={reported / max(runs, 1):.3f} wall_s_mean={statistics.mean(walls):.2f} "
        f"robot_s_mean={statistics.mean(robots):.1f} runs={runs}"
    )


if __name__ == "__main__":
    main()
