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
from curiousbot.categories import SIMILAR_LABELS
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


COLUMNS = (
    "scene",
    "seed",
    "host",
    "named",
    "kind",
    "success",
    "revealed",
    "measure",
    "reason",
    "tries",
    "robot s",
    "wall s",
    "inside",
)


@dataclass
class Row:
    scene: str
    seed: int
    host: str
    named: str
    kind: str
    success: bool
    revealed: bool
    measure: float = math.nan
    threshold: float = math.nan
    reason: str = "no node"
    attempts: int = 0
    robot_s: float = 0.0
    wall_s: float = 0.0
    inside: str = "-"

    def cells(self) -> list[str]:
        return [
            self.scene,
            str(self.seed),
            self.host,
            self.named,
            self.kind,
            "yes" if self.success else "no",
            "yes" if self.revealed else "NO",
            f"{self.measure:.2f} / {self.threshold:.2f}",
            self.reason,
            str(self.attempts),
            f"{self.robot_s:.1f}",
            f"{self.wall_s:.2f}",
            self.inside,
        ]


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


def _nearest(
    bench: SkillBench, labels: tuple[str, ...], xyz: np.ndarray, radius_m: float
) -> NodeId | None:
    best: tuple[float, NodeId] | None = None
    for node in bench.graph.non_root_nodes():
        if node.label not in labels or node.centroid is None:
            continue
        distance = float(np.linalg.norm(node.centroid - xyz))
        if distance < radius_m and (best is None or distance < best[0]):
            best = (distance, node.id)
    return None if best is None else best[1]


def _target(bench: SkillBench, host: str, label: str, name: str) -> tuple[NodeId, str] | None:
    """The graph node a planner would name for this host (benchmark-side, from truth):
    the kind asked for, else the next coarser one (handle, then panel, then unit) when
    perception has no node of that kind there; with what was named."""
    handle_body, panel_body, unit_body = _host_bodies(host, label)
    world = bench.world
    handle = world.body_pose(handle_body)
    bar = handle[:3, 3] + 0.035 * handle[:3, 0]
    unit = world.scene.object(unit_body)
    center = np.array([unit.pose.x, unit.pose.y, unit.z_m + unit.size_m[2] / 2.0])
    if label == cat.CABINET:  # the door's origin is on its hinge line at the floor
        door = world.body_pose(panel_body)
        width, _, height = unit.size_m
        panel = door[:3, 3] + door[:3, 1] * width / 2.0 + np.array([0.0, 0.0, height / 2.0])
    else:  # a drawer's origin is its tray's bottom: its front's center is the handle's
        panel = bar
    order = NAMES[NAMES.index(name) :]
    for kind in order:
        if kind == "handle":
            found = _nearest(bench, (cat.HANDLE,), bar, 0.12)
        elif kind == "panel":
            found = _nearest(bench, (cat.DOOR, cat.DRAWER), panel, 0.15)
        else:
            found = _nearest(bench, (cat.CABINET, cat.DRAWER_UNIT), center, 0.6)
        if found is not None:
            return found, kind
    return None


def _inside_attached(bench: SkillBench, hidden: tuple[str, ...]) -> str:
    """How many of the host's hidden objects hang `inside` some node after the look (by a
    node of their label, or one the detector confuses it with, within 25 cm)."""
    world = bench.world
    found = 0
    for name in hidden:
        obj = world.scene.object(name)
        xyz = world.body_pose(name)[:3, 3]
        labels = {obj.category} | {b for a, b in SIMILAR_LABELS if a == obj.category}
        labels |= {a for a, b in SIMILAR_LABELS if b == obj.category}
        for node in bench.graph.non_root_nodes():
            if node.centroid is None or node.label not in labels:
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
            target = _target(bench, reveal.host, reveal.host_label, naming)
            if target is None:
                missing = Row(label, seed, reveal.host, f"({naming}: none)", "-", False, False)
                rows.append(missing)
                continue
            node_id, kind_named = target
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
                    named=f"{node_label} {node_id}" + ("" if kind_named == naming else " *"),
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
    for column in COLUMNS:
        table.add_column(column)
    rows: list[Row] = []
    for scene in [s for s in args.scenes.split(",") if s]:
        for seed in _seeds(args.seeds):
            for row in run_scene(scene, seed, args.name, args.width):
                rows.append(row)
                table.add_row(*row.cells())
                print(
                    f"{row.scene} {row.seed} {row.host} {row.named} {row.kind} "
                    f"success={row.success} revealed={row.revealed} "
                    f"measure={row.measure:.3f} reason={row.reason} tries={row.attempts} "
                    f"robot_s={row.robot_s:.1f} wall_s={row.wall_s:.2f} inside={row.inside}",
                    flush=True,
                )
    console.print(table)
    summary = Table(title="per scene")
    for column in ("scene", "runs", "revealed", "reported", "wall s mean", "robot s mean"):
        summary.add_column(column)
    for scene in dict.fromkeys(r.scene for r in rows):
        mine = [r for r in rows if r.scene == scene]
        summary.add_row(
            scene,
            str(len(mine)),
            str(sum(r.revealed for r in mine)),
            str(sum(r.success for r in mine)),
            f"{statistics.mean(r.wall_s for r in mine):.2f}",
            f"{statistics.mean(r.robot_s for r in mine):.1f}",
        )
    console.print(summary)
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
