"""The rule planner over every built-in scene's ground truth (hidden objects hidden).

The simulator's ground truth says which skill reveals what each host hides; the planner,
seeing only the visible objects with the hosts marked as obstructions (what the voxel
map reports), must use exactly those skills on exactly those hosts.
"""

from __future__ import annotations

import pytest

from curiousbot.graph import ObjectGraph, Relation
from curiousbot.planning import ExecutedStep, HeuristicPlanner, PlanContext, RulePlanner

from . import graphs

sim_scene = pytest.importorskip("curiousbot.sim.scene")
sim_truth = pytest.importorskip("curiousbot.sim.ground_truth")


def observed_graph(scene) -> ObjectGraph:
    graph = sim_truth.ground_truth(scene)
    for node in graph.non_root_nodes():
        if node.attributes.get("hidden"):
            graph.remove_node(node.id)
    for host in sim_truth.reveals(scene):
        graph.node(host).obstruction = True
    return graph


def host_of(graph: ObjectGraph, node_id, hosts: set) -> object:
    """The reveal host a target belongs to: itself or a whole it is a part `of`."""
    stack = [node_id]
    while stack:
        current = stack.pop()
        if current in hosts:
            return current
        stack += [p for p, rel in graph.parents(current) if rel is Relation.OF]
    raise AssertionError(f"target {node_id!r} is not a reveal host or one of its parts")


@pytest.mark.parametrize("name", sim_scene.list_scenes())
@pytest.mark.parametrize("seed", [0, 1])
def test_rule_planner_uses_the_revealing_skill_on_every_host(name: str, seed: int) -> None:
    scene = sim_scene.load_scene(name, seed=seed)
    graph = observed_graph(scene)
    hosts = set(sim_truth.reveals(scene))
    context = PlanContext(robot_xy_m=(scene.robot_start.x, scene.robot_start.y))
    planner = RulePlanner()
    history: list[ExecutedStep] = []
    done: list[tuple[str, object]] = []
    for _ in range(3 * len(hosts) + 2):
        step = planner.plan(graph, None, history, context)
        if step.done:
            break
        done.append((step.skill, host_of(graph, step.node_id, hosts)))
        history.append(graphs.execute(graph, step))
    assert sorted(done) == sim_truth.required_skills(scene)


@pytest.mark.parametrize("name", sim_scene.list_scenes())
def test_heuristic_only_opens_handles_in_every_scene(name: str) -> None:
    scene = sim_scene.load_scene(name, seed=0)
    graph = observed_graph(scene)
    handles = {n.id for n in graph.non_root_nodes() if n.label == "handle"}
    opened = set()
    history: list[ExecutedStep] = []
    for _ in range(len(handles) + 1):
        step = HeuristicPlanner().plan(graph, None, history)
        if step.done:
            break
        assert step.skill == "open"
        opened.add(step.node_id)
        history.append(graphs.execute(graph, step))
    assert opened == handles
