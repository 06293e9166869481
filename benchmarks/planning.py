"""Planning benchmark: decisions on every built-in scene's ground truth, speed, prompt size.

For each built-in scene and seed, the planner sees the ground-truth graph with the hidden
objects removed and every host marked as an obstruction (a perfect graph constructor and
voxel map), and acts until done; a skill "executes" by marking its target explored. A
trial succeeds when every skill the scene needs was used on its host (the paper's
success); `extra` counts the steps beyond those. The memoryless baseline gets the visible
objects (with their true obstruction flags) as this frame's detections at every turn
instead of the graph; nothing moves here, so it only loses where it confuses nearby
targets. Its real handicap (partial views, moved objects) shows in the full loop only.

    .venv/bin/python benchmarks/planning.py            # 7 scenes x 10 seeds
    .venv/bin/python benchmarks/planning.py --seeds 3

The last line reads `rule_success=<N> heuristic_success=<N> rule_ms_per_step=<N>`.
"""

from __future__ import annotations

import argparse
import statistics
import time

from rich.console import Console
from rich.table import Table

from curiousbot.graph import ObjectGraph, ObjectNode, Relation
from curiousbot.planning import (
    Affordances,
    ExecutedStep,
    FrameDetection,
    PlanContext,
    PlanStep,
    build_messages,
    load_examples,
    make_planner,
)
from curiousbot.planning.affordances import node_center
from curiousbot.sim.ground_truth import ground_truth, required_skills, reveals
from curiousbot.sim.scene import Scene, list_scenes, load_scene

PLANNERS = ("rule", "heuristic", "memoryless")


def observed(scene: Scene) -> ObjectGraph:
    graph = ground_truth(scene)
    for node in graph.non_root_nodes():
        if node.attributes.get("hidden"):
            graph.remove_node(node.id)
    for host in reveals(scene):
        graph.node(host).obstruction = True
    return graph


def execute(graph: ObjectGraph, node_id: object) -> None:
    stack = [node_id]
    while stack:
        node = graph.node(stack.pop())
        node.explored, node.obstruction = True, False
        stack += [p for p, rel in graph.parents(node.id) if rel is Relation.OF]


def host_of(graph: ObjectGraph, node_id: object, hosts: set) -> object:
    stack = [node_id]
    while stack:
        current = stack.pop()
        if current in hosts:
            return current
        stack += [p for p, rel in graph.parents(current) if rel is Relation.OF]
    return node_id


def detections(graph: ObjectGraph) -> tuple[list[FrameDetection], list[object]]:
    dets, ids = [], []
    for node in graph.non_root_nodes():
        center = node_center(node)
        assert center is not None
        dets.append(FrameDetection(node.label, 1.0, center, obstruction=node.obstruction))
        ids.append(node.id)
    return dets, ids


def run_trial(name: str, seed: int, planner_name: str) -> tuple[bool, int, int, list[float]]:
    scene = load_scene(name, seed=seed)
    graph = observed(scene)
    hosts = set(reveals(scene))
    planner = make_planner(planner_name)
    xy = (scene.robot_start.x, scene.robot_start.y)
    history: list[ExecutedStep] = []
    used: list[tuple[str, object]] = []
    times_ms: list[float] = []
    for _ in range(4 * max(len(hosts), 1) + 8):
        ids: list[object] = []
        context = PlanContext(robot_xy_m=xy)
        if planner_name == "memoryless":
            dets, ids = detections(graph)
            context = PlanContext(robot_xy_m=xy, detections=dets)
        start = time.perf_counter()
        step = planner.plan(graph, None, history, context)
        times_ms.append((time.perf_counter() - start) * 1e3)
        if step.done:
            break
        target = ids[step.node_id - 1] if ids else step.node_id  # type: ignore[operator]
        used.append((step.skill, host_of(graph, target, hosts)))
        execute(graph, target)
        center = node_center(graph.node(target))
        history.append(ExecutedStep(PlanStep(step.skill, step.node_id), True, "", center))
    required = set(required_skills(scene))
    success = required <= set(used)
    extra = len(used) - len(required & set(used))
    return success, len(used), extra, times_ms


def synthetic_graph(objects: int) -> ObjectGraph:
    """A large room: cabinets with a door and a handle, cloths and chairs, all obstructions."""
    graph = ObjectGraph()
    next_id = 1
    for i in range(objects):
        x, y = (i % 20) * 0.3, (i // 20) * 0.3
        label = ("cabinet", "cloth", "chair", "box")[i % 4]
        graph.add_node(ObjectNode(id=next_id, label=label, centroid=(x, y, 0.3), obstruction=True))
        if label == "cabinet":
            graph.add_node(
                ObjectNode(id=next_id + 1, label="door", centroid=(x, y, 0.3)), next_id, Relation.OF
            )
            graph.add_node(
                ObjectNode(id=next_id + 2, label="handle", centroid=(x, y, 0.4)),
                next_id + 1,
                Relation.OF,
            )
            next_id += 2
        next_id += 1
    return graph


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, default=10)
    args = parser.parse_args()
    console = Console()

    table = Table(
        "scene",
        "planner",
        "success",
        "steps (mean)",
        "extra steps (mean)",
        title=f"Decisions on ground truth ({args.seeds} seeds)",
    )
    totals: dict[str, list[bool]] = {p: [] for p in PLANNERS}
    times: dict[str, list[float]] = {p: [] for p in PLANNERS}
    for name in list_scenes():
        for planner_name in PLANNERS:
            results = [run_trial(name, seed, planner_name) for seed in range(args.seeds)]
            totals[planner_name] += [r[0] for r in results]
            times[planner_name] += [t for r in results for t in r[3]]
            table.add_row(
                name,
                planner_name,
                f"{sum(r[0] for r in results)}/{len(results)}",
                f"{statistics.mean(r[1] for r in results):.1f}",
                f"{statistics.mean(r[2] for r in results):.1f}",
            )
    for planner_name in PLANNERS:
        table.add_row("all", planner_name, f"{100 * statistics.mean(totals[planner_name]):.0f}%")
    console.print(table)

    speed = Table("planner", "graph", "ms per plan() (median)", title="Speed")
    for planner_name in PLANNERS:
        median_ms = statistics.median(times[planner_name])
        speed.add_row(planner_name, "built-in scenes", f"{median_ms:.3f}")
    for objects in (50, 200):
        graph = synthetic_graph(objects)
        planner = make_planner("rule")
        samples = []
        for _ in range(5):
            start = time.perf_counter()
            planner.plan(graph)
            samples.append((time.perf_counter() - start) * 1e3)
        speed.add_row("rule", f"synthetic, {len(graph)} nodes", f"{statistics.median(samples):.2f}")
    console.print(speed)

    prompt = Table(
        "examples",
        "messages",
        "characters",
        "~tokens (chars/4)",
        title="LLM prompt size (household scene query)",
    )
    household = observed(load_scene("household", seed=0))
    for k in (7, 5, 3, 1, 0):
        messages = build_messages(household, None, (), PlanContext(), Affordances(), examples=k)
        chars = sum(len(m["content"]) for m in messages)
        prompt.add_row(str(k), str(len(messages)), str(chars), str(chars // 4))
    console.print(prompt)
    assert len(load_examples()) == 7

    rule_ms = statistics.median(times["rule"])
    console.print(
        f"rule_success={100 * statistics.mean(totals['rule']):.0f}% "
        f"heuristic_success={100 * statistics.mean(totals['heuristic']):.0f}% "
        f"rule_ms_per_step={rule_ms:.3f}"
    )


if __name__ == "__main__":
    main()
