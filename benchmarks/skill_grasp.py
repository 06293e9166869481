"""Grasp-skill benchmark: flip, lift and collect from pixels to physics, judged by physics.

Each run builds a scene with the sim robot and the real perception stack (rendered pixels,
the noisy sim detector, `rgbd` SLAM, the graph constructor with its voxel map: the skill
bench of `tests/skills/harness.py`), lets the robot look around, tells the constructor
which skill acts on which node (as the loop does), runs the skill program on the node
that stands for the host (flip, lift) or the object (collect), and judges the outcome
from the simulator: the host's reveal state (`curiousbot.sim.reveal_state`) for flip and
lift, the object resting inside the blanket's footprint for collect. The target node is
picked with ground truth (the node of the right label nearest the host); the skill itself
sees only the graph and its frames.

    PYTHONPATH=. .venv/bin/python benchmarks/skill_grasp.py                 # everything
    PYTHONPATH=. .venv/bin/python benchmarks/skill_grasp.py --skills flip --seeds 0-3

The table has one row per run; the last lines read
`skill=<name> success_rate=<physics> reported_rate=<skill's own> seen_rate=<graph>
wall_s_mean=<s> robot_s_mean=<s> runs=<n>`, one per skill, then `skill=all ...` (the
household collect runs, whose toy cannot come out from under its table, are reported on
their own as `collect_household` and left out of `all`).
"""

from __future__ import annotations

import argparse
import logging
import math
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from curiousbot.sim.gl import configure_gl  # noqa: E402

configure_gl()

from curiousbot.agent import SurveyConfig  # noqa: E402
from curiousbot.sim.reveal_state import host_states  # noqa: E402
from curiousbot.skills.base import SkillProgram  # noqa: E402
from curiousbot.skills.collect import CollectProgram  # noqa: E402
from curiousbot.skills.flip import FlipProgram  # noqa: E402
from curiousbot.skills.lift import LiftProgram  # noqa: E402
from tests.skills.harness import skill_bench  # noqa: E402

SCENES_DIR = ROOT / "tests" / "skills" / "scenes"

SUITES: dict[str, list[str]] = {
    "flip": [
        "flip_boxes",
        str(SCENES_DIR / "grasp_box_sizes.yaml"),
        str(SCENES_DIR / "grasp_boxes_tight.yaml"),
        str(SCENES_DIR / "grasp_boxes_row.yaml"),
    ],
    "lift": [
        "lift_cloth",
        str(SCENES_DIR / "grasp_cloths.yaml"),
        str(SCENES_DIR / "grasp_cloth_corner.yaml"),
        str(SCENES_DIR / "grasp_cloths_close.yaml"),
    ],
    "collect": [
        str(SCENES_DIR / "grasp_collect.yaml"),
        str(SCENES_DIR / "grasp_collect_corner.yaml"),
        "household",
    ],
}
LABELS = {"flip": "box", "lift": "cloth"}


def programs() -> dict[str, SkillProgram]:
    return {"flip": FlipProgram(), "lift": LiftProgram(), "collect": CollectProgram()}


@dataclass
class Run:
    skill: str
    scene: str
    seed: int
    target: str
    success: bool
    physics: bool
    reason: str
    robot_s: float
    wall_s: float
    attempts: int
    note: str
    seen: bool = False  # the hidden object is a node of its label where it lies


def _host_target(bench: object, skill: str) -> tuple[str, object | None]:
    """(host name, node id) for flip and lift: the node nearest the host that hides."""
    world = bench.world  # type: ignore[attr-defined]
    hidden = [o for o in world.scene.objects if o.hidden]
    label = LABELS[skill]
    hosts = [o.host for o in hidden if world.scene.object(str(o.host)).category == label]
    if not hosts:
        return "-", None
    host = world.scene.object(str(hosts[0]))
    nodes = bench.nodes(label)  # type: ignore[attr-defined]
    if not nodes:
        return host.name, None
    where = np.array([host.pose.x, host.pose.y])
    node = min(nodes, key=lambda n: float(np.linalg.norm(n.centroid[:2] - where)))
    return host.name, node.id


def _in_graph(bench: object, obj: object) -> bool:
    """Whether the graph holds a node of the object's label within 0.3 m of where it is."""
    where = bench.world.body_pose(obj.name)[:2, 3]  # type: ignore[attr-defined]
    return any(
        float(np.linalg.norm(node.centroid[:2] - where)) < 0.3
        for node in bench.nodes(obj.category)  # type: ignore[attr-defined]
    )


COLLECT_ORDER = ("toy", "cup", "ball", "shoe", "bottle")


def _collect_target(bench: object, seed: int) -> tuple[str, object | None]:
    """(object name, node id) for collect: in the variant scene one kind per seed, else
    the hidden toy (household) or the first small thing lying about."""
    scene = bench.world.scene  # type: ignore[attr-defined]
    small = [o for o in scene.objects if o.category in (*COLLECT_ORDER, "book")]
    names = {o.name for o in small}
    wanted = COLLECT_ORDER[seed % len(COLLECT_ORDER)]
    visible = [o for o in small if not o.hidden]
    if scene.task == "household" and any(o.hidden for o in small):
        obj = next(o for o in small if o.hidden)  # the goal: the toy under the table
    elif wanted in names and not scene.object(wanted).hidden:
        obj = scene.object(wanted)
    elif visible:
        obj = visible[0]
    else:
        return "-", None
    where = bench.world.body_pose(obj.name)[:2, 3]  # type: ignore[attr-defined]
    nodes = [
        n
        for n in bench.graph.non_root_nodes()  # type: ignore[attr-defined]
        if n.label == obj.category
        and n.centroid is not None
        and float(np.linalg.norm(n.centroid[:2] - where)) < 0.3
    ]
    if not nodes:
        return obj.name, None
    return obj.name, min(nodes, key=lambda n: float(np.linalg.norm(n.centroid[:2] - where))).id


def _look_under_tables(bench: object) -> None:
    """Household: sit in front of the table that hides something and look, as the `sit`
    skill would (ground truth picks the spot; this only prepares the collect run)."""
    world = bench.world  # type: ignore[attr-defined]
    for obj in world.scene.objects:
        if not obj.hidden or world.scene.object(str(obj.host)).category != "table":
            continue
        bench.walk_to_face((obj.pose.x, obj.pose.y), distance_m=2.0)  # type: ignore[attr-defined]
        bench.robot.sit()  # type: ignore[attr-defined]
        for _ in range(3):
            bench.explorer.perceive()  # type: ignore[attr-defined]
        bench.robot.stand()  # type: ignore[attr-defined]


def on_blanket(world: object, name: str) -> tuple[bool, float]:
    """Whether the object rests inside a blanket's footprint, and by how much (m; the
    distance of its center inside the nearer edge, negative outside)."""
    scene = world.scene  # type: ignore[attr-defined]
    pose = world.body_pose(name)  # type: ignore[attr-defined]
    best = -np.inf
    for blanket in (o for o in scene.objects if o.category == "blanket"):
        c, s = math.cos(blanket.pose.yaw), math.sin(blanket.pose.yaw)
        dx, dy = pose[0, 3] - blanket.pose.x, pose[1, 3] - blanket.pose.y
        local = np.array([c * dx + s * dy, -s * dx + c * dy])
        half = np.array([blanket.size_m[1], blanket.size_m[0]]) / 2.0
        best = max(best, float(np.min(half - np.abs(local))))
    body = world.model.body(name).id  # type: ignore[attr-defined]
    center_z = float(world.data.xipos[body][2])  # type: ignore[attr-defined]
    resting = center_z < scene.object(name).size_m[2]  # lying there, not held up
    return bool(best > 0.0 and resting), best


def run_one(skill: str, scene: str, seed: int, program: SkillProgram) -> Run:
    name = Path(scene).stem
    # Collect comes last in a trial: by then the robot has looked all round (the blanket
    # may be behind it at the start).
    survey = SurveyConfig(headings=9, step_rad=0.7) if skill == "collect" else None
    with skill_bench(scene, seed=seed, survey=survey) as bench:
        if skill == "collect":
            if name == "household":
                _look_under_tables(bench)
            host, node_id = _collect_target(bench, seed)
        else:
            host, node_id = _host_target(bench, skill)
        if node_id is None:
            return Run(skill, name, seed, host, False, False, "not_seen", 0.0, 0.0, 0, "")
        bench.explorer.constructor.notify_action(skill, node_id)
        t0 = time.perf_counter()
        result = program.run(bench.context, node_id)
        wall = time.perf_counter() - t0
        bench.world.settle(0.5)
        if skill == "collect":
            physics, inside = on_blanket(bench.world, host)
            note = f"{inside:+.2f} m in"
            seen = _in_graph(bench, bench.world.scene.object(host))
        else:
            state = host_states(bench.world)[host]
            physics = state.revealed
            note = f"{state.measure:.2f}/{state.threshold:.2f} {state.unit}"
            seen = all(_in_graph(bench, o) for o in bench.world.scene.objects if o.host == host)
        return Run(
            skill,
            name,
            seed,
            host,
            result.success,
            physics,
            "" if result.reason is None else result.reason.value,
            result.duration_s,
            wall,
            result.attempts,
            note,
            seen,
        )


def parse_seeds(text: str) -> list[int]:
    seeds: list[int] = []
    for part in text.split(","):
        if "-" in part:
            low, high = part.split("-")
            seeds.extend(range(int(low), int(high) + 1))
        else:
            seeds.append(int(part))
    return seeds


def summary(skill: str, runs: list[Run]) -> str:
    if not runs:
        return f"skill={skill} runs=0"
    physics = sum(r.physics for r in runs) / len(runs)
    reported = sum(r.success for r in runs) / len(runs)
    wall = statistics.fmean(r.wall_s for r in runs)
    robot = statistics.fmean(r.robot_s for r in runs)
    seen = sum(r.seen for r in runs) / len(runs)
    return (
        f"skill={skill} success_rate={physics:.2f} reported_rate={reported:.2f}"
        f" seen_rate={seen:.2f} wall_s_mean={wall:.1f} robot_s_mean={robot:.1f} runs={len(runs)}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--skills", default=",".join(SUITES), help="comma-separated")
    parser.add_argument("--seeds", default="0-9", help="e.g. 0-9 or 0,3,5")
    parser.add_argument("--scenes", default="", help="only scenes whose name contains this")
    args = parser.parse_args()
    logging.basicConfig(level=logging.ERROR)
    console = Console(width=160)
    table = Table(title="grasp skills (physics-judged)")
    for column in ("skill", "scene", "seed", "target", "reported", "physics", "seen", "reason"):
        table.add_column(column)
    for column in ("robot s", "wall s", "tries", "measure"):
        table.add_column(column, justify="right")
    runs: list[Run] = []
    progs = programs()
    for skill in args.skills.split(","):
        for scene in SUITES[skill]:
            if args.scenes and args.scenes not in Path(scene).stem:
                continue
            for seed in parse_seeds(args.seeds):
                run = run_one(skill, scene, seed, progs[skill])
                runs.append(run)
                table.add_row(
                    run.skill,
                    run.scene,
                    str(run.seed),
                    run.target,
                    "yes" if run.success else "no",
                    "yes" if run.physics else "NO",
                    "yes" if run.seen else "no",
                    run.reason or "-",
                    f"{run.robot_s:.1f}",
                    f"{run.wall_s:.1f}",
                    str(run.attempts),
                    run.note,
                )
                console.log(
                    f"{run.skill} {run.scene} seed {run.seed}: physics={run.physics}"
                    f" reported={run.success} {run.reason} {run.wall_s:.1f} s"
                )
    console.print(table)
    # The household toy is caged under its table (docs/skills.md): reported on its own.
    caged = [r for r in runs if r.skill == "collect" and r.scene == "household"]
    rest = [r for r in runs if r not in caged]
    if caged:
        print(summary("collect_household", caged))
    for skill in dict.fromkeys(r.skill for r in rest):
        print(summary(skill, [r for r in rest if r.skill == skill]))
    print(summary("all", rest))


if __name__ == "__main__":
    main()
