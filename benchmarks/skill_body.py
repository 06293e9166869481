"""The `push` and `sit` skills over seeds and scenes, judged by the physics.

    MUJOCO_GL=egl .venv/bin/python benchmarks/skill_body.py [--seeds 0-9] [--skill push]
        [--scenes push_boxes household ...] [--width 640 --height 480]

For every scene (the built-in `push_boxes`, `check_underneath` and `household`, and the
variant files `tests/skills/scenes/body_*.yaml`, which cover the scene format's range of
sizes, heights, aprons, yaws and clutter) and seed, the bench of `tests/skills/harness.py`
builds the world, lets the robot look around from its start with the real perception
stack (rendered pixels, noisy detector, `rgbd` SLAM), and then, for every host that
hides something and needs `push` or `sit`, in name order, in the same world:

1. finds the graph node of the host (same label, nearest to its true place: the judge's
   only use of ground truth before the skill; no node means the run fails as
   `unperceived`),
2. runs the skill program on it,
3. tells the constructor about the action and looks once, as the loop does,

and judges from the physics (`curiousbot.sim.reveal_state`): a push reveals when the
object moved >= 0.3 m; a sit reveals when, at some frame taken during the skill, the
camera was below the table top, near and facing what hides under it. `disturbed` counts
other free objects the run moved more than 5 cm (the pushed object may shove a neighbor
or what hid behind it), `touched` the objects other than the target the robot itself
touched (contacts of its geoms, per physics tick), `tracked` whether the pushed object's
node still holds it after the look that follows (one node, most points on the object),
`seen` how many hidden objects the graph now holds. The table has one row per skill run;
the last line is

    skill=<name|all> success_rate=<skill's own report> revealed_rate=<physics>
    wall_s_mean=<per run> robot_s_mean=<per run> disturbed=<total> touched=<total>
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from curiousbot.graph.node import NodeId  # noqa: E402
from curiousbot.graph.skill import Skill  # noqa: E402
from curiousbot.robots.base import Frame  # noqa: E402
from curiousbot.sim.ground_truth import reveals  # noqa: E402
from curiousbot.sim.reveal_state import HostState, host_states  # noqa: E402
from curiousbot.skills.base import SkillProgram, SkillResult  # noqa: E402
from curiousbot.skills.push import PushProgram  # noqa: E402
from curiousbot.skills.sit import SitProgram  # noqa: E402
from tests.skills.harness import SkillBench, skill_bench  # noqa: E402

BUILT_IN = ("push_boxes", "check_underneath", "household")
VARIANTS = sorted(str(p) for p in (ROOT / "tests" / "skills" / "scenes").glob("body_*.yaml"))
PROGRAMS: dict[str, type] = {"push": PushProgram, "sit": SitProgram}


@dataclass
class Run:
    scene: str
    seed: int
    host: str
    skill: str
    success: bool
    revealed: bool
    reason: str
    robot_s: float
    wall_s: float
    disturbed: int  # other free objects that moved more than 5 cm
    touched: int  # objects other than the target the robot itself touched
    tracked: str  # push: the node still stands where the object went (one node)
    seen: str  # hidden objects of the host with a node of their label near them / all
    detail: str


def _seeds(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        if "-" in part:
            lo, hi = part.split("-")
            out.extend(range(int(lo), int(hi) + 1))
        else:
            out.append(int(part))
    return out


def node_for_host(bench: SkillBench, host: str) -> NodeId | None:
    """The judge's pick: the node of the host's label nearest its true place (1 m)."""
    obj = bench.world.scene.object(host)
    where = bench.world.body_pose(host)[:2, 3]
    best: tuple[float, NodeId] | None = None
    for node in bench.nodes(obj.category):
        if node.centroid is None:
            continue
        distance = float(np.linalg.norm(node.centroid[:2] - where))
        if distance < 1.0 and (best is None or distance < best[0]):
            best = (distance, node.id)
    return None if best is None else best[1]


def _robot_contacts(bench: SkillBench) -> set[str]:
    """Objects (scene names) a robot geom touches now; the room (world body) is left out."""
    model, data = bench.world.model, bench.world.data
    out = set()
    for i in range(data.ncon):
        contact = data.contact[i]
        b1, b2 = (int(model.geom_bodyid[g]) for g in (contact.geom1, contact.geom2))
        n1, n2 = model.body(b1).name, model.body(b2).name
        if n1.startswith("robot/") == n2.startswith("robot/"):
            continue
        other, other_id = (n2, b2) if n1.startswith("robot/") else (n1, b1)
        if other_id != 0:
            out.add(other.split("/")[0])
    return out


def free_body_positions(bench: SkillBench) -> dict[str, np.ndarray]:
    """Where every free object is now (the judge's view, for counting bumps)."""
    scene = bench.world.scene
    out = {}
    for obj in scene.objects:
        if obj.category in ("cabinet", "drawer_unit", "table", "sofa", "shelf", "blanket"):
            continue
        if obj.category == "cloth":
            continue
        out[obj.name] = bench.world.body_pose(obj.name)[:2, 3].copy()
    return out


def _inside_share(bench: SkillBench, host: str, points: np.ndarray) -> float:
    """Share of `points` (world) inside the object's current box, grown by 5 cm."""
    obj = bench.world.scene.object(host)
    pose = bench.world.body_pose(host)
    local = (points - pose[:3, 3]) @ pose[:3, :3]
    half = np.array([obj.size_m[1], obj.size_m[0]]) / 2.0 + 0.05
    inside = np.all(np.abs(local[:, :2]) <= half, axis=1) & (local[:, 2] < obj.size_m[2] + 0.05)
    return float(np.mean(inside)) if len(points) else 0.0


def _tracked(bench: SkillBench, host: str, node_id: NodeId) -> str:
    """After a push and the look that follows: "yes" if the pushed node is still in the
    graph with most of its points on the object where it went (a partial view's centroid
    can lie far from the object's center) and no other node of its label holds more of
    them; else what went wrong."""
    if node_id not in bench.graph:
        return "lost"
    node = bench.graph.node(node_id)
    if len(node.points) == 0:
        return "no points"
    share = _inside_share(bench, host, node.points)
    others = [
        n.id
        for n in bench.nodes(node.label)
        if n.id != node_id and len(n.points) and _inside_share(bench, host, n.points) > 0.5
    ]
    if others:
        return f"dup {others[0]}"
    return "yes" if share >= 0.7 else f"stale {share:.0%}"


def _seen(bench: SkillBench, hidden: tuple[str, ...]) -> str:
    """How many of the host's hidden objects the graph now holds (a node of the object's
    label, or a label the detector confuses it with, within 0.3 m of it)."""
    from curiousbot.categories import SIMILAR_LABELS

    found = 0
    for name in hidden:
        label = bench.world.scene.object(name).category
        labels = {label} | {b for a, b in SIMILAR_LABELS if a == label}
        labels |= {a for a, b in SIMILAR_LABELS if b == label}
        where = bench.world.body_pose(name)[:2, 3]
        if any(
            n.label in labels
            and n.centroid is not None
            and float(np.linalg.norm(n.centroid[:2] - where)) < 0.3
            for n in bench.graph.non_root_nodes()
        ):
            found += 1
    return f"{found}/{len(hidden)}"


def run_scene(scene: str, seed: int, skills: set[str], width: int, height: int) -> list[Run]:
    runs: list[Run] = []
    with skill_bench(scene, seed, width=width, height=height) as bench:
        todo = [r for r in reveals(bench.world.scene).values() if r.skill in skills]
        for reveal in sorted(todo, key=lambda r: r.host):
            states: list[HostState] = []
            inner_look = bench.context.look

            def judged_look(inner=inner_look, host=reveal.host, states=states) -> Frame:
                frame = inner()
                states.append(host_states(bench.world)[host])
                return frame

            before = free_body_positions(bench)
            node_id = node_for_host(bench, reveal.host)
            name = Path(scene).stem
            if node_id is None:
                runs.append(
                    Run(
                        name,
                        seed,
                        reveal.host,
                        reveal.skill,
                        False,
                        False,
                        "unperceived",
                        0.0,
                        0.0,
                        0,
                        0,
                        "",
                        "",
                        "no node of its label within 1 m",
                    )
                )
                continue
            program: SkillProgram = PROGRAMS[reveal.skill]()
            bench.context.look = judged_look
            touched: set[str] = set()
            inner_tick = bench.robot._tick

            def touching_tick(inner=inner_tick, touched=touched) -> None:
                inner()
                touched.update(_robot_contacts(bench))

            bench.robot._tick = touching_tick
            t0, wall0 = bench.world.data.time, time.perf_counter()
            try:
                result: SkillResult = program.run(bench.context, node_id)
            finally:
                bench.context.look = inner_look
                bench.robot._tick = inner_tick
            touched.discard(reveal.host)
            wall = time.perf_counter() - wall0
            robot_s = bench.world.data.time - t0
            acted = result.moved[0] if result.moved else node_id
            if acted in bench.graph:
                bench.explorer.constructor.notify_action(reveal.skill, acted)
            bench.context.look()
            states.append(host_states(bench.world)[reveal.host])
            revealed = any(s.revealed for s in states)
            best = max(states, key=lambda s: (s.revealed, s.measure))
            after = free_body_positions(bench)
            bumped = [
                body
                for body, xy in after.items()
                if body != reveal.host and float(np.linalg.norm(xy - before[body])) > 0.05
            ]
            disturbed = len(bumped)
            seen = _seen(bench, reveal.hidden)
            tracked = ""
            if reveal.skill == Skill.PUSH.value:
                moved = result.moved[0] if result.moved else node_id  # it may have a new id
                tracked = _tracked(bench, reveal.host, moved)
            detail = f"{best.measure:.2f} {best.unit}" + (f" ({best.note})" if best.note else "")
            if result.message:
                detail += f"; {result.message}"
            if bumped:
                detail += f"; moved {', '.join(bumped)}"
            if touched:
                detail += f"; robot touched {', '.join(sorted(touched))}"
            runs.append(
                Run(
                    name,
                    seed,
                    reveal.host,
                    reveal.skill,
                    result.success,
                    revealed,
                    "" if result.reason is None else result.reason.value,
                    robot_s,
                    wall,
                    disturbed,
                    len(touched),
                    tracked,
                    seen,
                    detail,
                )
            )
    return runs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-9")
    parser.add_argument("--skill", choices=["push", "sit", "all"], default="all")
    parser.add_argument("--scenes", nargs="*", default=None)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    args = parser.parse_args()
    skills = {Skill.PUSH.value, Skill.SIT.value} if args.skill == "all" else {args.skill}
    scenes = args.scenes or [*BUILT_IN, *VARIANTS]
    console = Console(width=220)
    runs: list[Run] = []
    for scene in scenes:
        for seed in _seeds(args.seeds):
            scene_runs = run_scene(scene, seed, skills, args.width, args.height)
            for run in scene_runs:
                console.log(
                    f"{run.scene} seed {run.seed} {run.skill} {run.host}: "
                    f"success={run.success} revealed={run.revealed} {run.reason} "
                    f"robot {run.robot_s:.1f} s wall {run.wall_s:.1f} s disturbed"
                    f" {run.disturbed} tracked {run.tracked or '-'} seen {run.seen} {run.detail}"
                )
            runs.extend(scene_runs)
    table = Table(title="push and sit, judged by the physics")
    for column in (
        "scene",
        "seed",
        "skill",
        "host",
        "success",
        "revealed",
        "reason",
        "robot s",
        "wall s",
        "disturbed",
        "touched",
        "tracked",
        "seen",
        "measure; message",
    ):
        table.add_column(column)
    for run in runs:
        table.add_row(
            run.scene,
            str(run.seed),
            run.skill,
            run.host,
            "yes" if run.success else "no",
            "yes" if run.revealed else "NO",
            run.reason,
            f"{run.robot_s:.1f}",
            f"{run.wall_s:.2f}",
            str(run.disturbed),
            str(run.touched),
            run.tracked,
            run.seen,
            run.detail,
        )
    console.print(table)
    if not runs:
        print(f"skill={args.skill} success_rate=nan revealed_rate=nan wall_s_mean=nan")
        return
    success = statistics.mean(r.success for r in runs)
    revealed = statistics.mean(r.revealed for r in runs)
    wall = statistics.mean(r.wall_s for r in runs)
    robot = statistics.mean(r.robot_s for r in runs)
    disturbed = sum(r.disturbed for r in runs)
    touched = sum(r.touched for r in runs)
    for skill in sorted({r.skill for r in runs}):
        mine = [r for r in runs if r.skill == skill]
        console.print(
            f"{skill}: {sum(r.revealed for r in mine)}/{len(mine)} revealed, "
            f"{sum(r.success for r in mine)}/{len(mine)} reported success, "
            f"wall {statistics.mean(r.wall_s for r in mine):.2f} s, "
            f"robot {statistics.mean(r.robot_s for r in mine):.1f} s"
        )
    print(
        f"skill={args.skill} success_rate={success:.3f} revealed_rate={revealed:.3f} "
        f"wall_s_mean={wall:.2f} robot_s_mean={robot:.1f} disturbed={disturbed}"
        f" touched={touched}"
    )


if __name__ == "__main__":
    main()
