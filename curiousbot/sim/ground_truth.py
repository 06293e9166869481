"""Ground truth for evaluation, derived from the `Scene` alone (never from the sim state).

`ground_truth(scene)` is the scene's true object graph: every object and part a node (id =
scene name, label = category or part), parts `of` their object, objects `on` the floor
(root) or `on` the table they stand on, hidden objects `inside` / `under` / `behind` their
host. Node bounds are axis-aligned world boxes computed from poses and sizes (approximate
for parts; a cloth is as tall as what it drapes over). Every node's bounds match the
settled simulated geometry within 5 cm (tests/sim/test_ground_truth.py).
`reveals(scene)` says, per host, which skill reveals what it hides. What differs per
category (parts, a cloth's draped height, the revealing skill) comes from the object kinds'
records (`curiousbot.sim.objects`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from curiousbot.graph import ObjectGraph, ObjectNode, Relation
from curiousbot.graph.skill import Skill
from curiousbot.sim.objects import object_kind
from curiousbot.sim.scene import PlacedObject, Scene


@dataclass(frozen=True)
class Reveal:
    """Acting on `host` with `skill` reveals the `hidden` objects."""

    host: str  # object or part name (a drawer: `dresser/drawer_1`)
    host_label: str
    skill: Skill
    hidden: tuple[str, ...]


def _local_box_bounds(
    obj: PlacedObject, lo: tuple[float, float, float], hi: tuple[float, float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """World AABB of a box given in the object's local frame (origin on its support)."""
    c, s = math.cos(obj.pose.yaw), math.sin(obj.pose.yaw)
    corners = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    world = np.empty_like(corners)
    world[:, 0] = obj.pose.x + c * corners[:, 0] - s * corners[:, 1]
    world[:, 1] = obj.pose.y + s * corners[:, 0] + c * corners[:, 1]
    world[:, 2] = obj.z_m + corners[:, 2]
    return world.min(axis=0), world.max(axis=0)


def _object_bounds(obj: PlacedObject, scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """The footprint box up to the object's height, or the settled height its kind gives
    (a cloth drapes over what it covers)."""
    width, depth, height = obj.size_m
    lo, hi = _local_box_bounds(obj, (-depth / 2, -width / 2, 0.0), (depth / 2, width / 2, height))
    true_z_m = object_kind(obj.category).true_z_m
    settled = None if true_z_m is None else true_z_m(obj, scene)
    if settled is not None:
        lo[2], hi[2] = settled
    return lo, hi


def _node(
    name: str, label: str, bounds: tuple[np.ndarray, np.ndarray], **attributes: object
) -> ObjectNode:
    lo, hi = bounds
    return ObjectNode(
        id=name,
        label=label,
        bounds_min=lo,
        bounds_max=hi,
        centroid=(lo + hi) / 2.0,
        attributes=dict(attributes),
    )


def _add_parts(graph: ObjectGraph, obj: PlacedObject) -> None:
    """The object's parts (doors, drawers, handles), each `of` its parent, in build order."""
    parts = object_kind(obj.category).parts
    for part in [] if parts is None else parts(obj):
        bounds = _local_box_bounds(obj, part.lo_m, part.hi_m)
        node = _node(part.name, part.label, bounds, **part.attributes)
        graph.add_node(node, parent=part.parent, relation=Relation.OF)


def ground_truth(scene: Scene) -> ObjectGraph:
    """The scene's true object graph (see the module docstring)."""
    graph = ObjectGraph()
    visible = [o for o in scene.objects if not o.hidden]
    # supports first, so `on` edges always find their parent
    ordered = sorted(visible, key=lambda o: o.on is not None)
    for obj in [*ordered, *scene.hidden_objects]:
        node = _node(obj.name, obj.category, _object_bounds(obj, scene), hidden=obj.hidden)
        if obj.hidden:
            assert obj.host is not None and obj.relation is not None
            graph.add_node(node, parent=obj.host, relation=Relation.parse(obj.relation))
        elif obj.on is not None:
            graph.add_node(node, parent=obj.on, relation=Relation.ON)
        else:
            graph.add_node(node)
        if not obj.hidden:
            _add_parts(graph, obj)
    for reveal in reveals(scene).values():  # what acting on a host would show
        graph.node(reveal.host).attributes["reveals_with"] = reveal.skill.value
    return graph


def reveals(scene: Scene) -> dict[str, Reveal]:
    """Per host (object or drawer part) the skill that reveals what it hides."""
    hidden_by: dict[str, list[str]] = {}
    for obj in scene.hidden_objects:
        assert obj.host is not None
        hidden_by.setdefault(obj.host, []).append(obj.name)
    out: dict[str, Reveal] = {}
    for host, names in hidden_by.items():
        obj = scene.object(host.split("/")[0])
        kind = object_kind(obj.category)
        assert kind.revealed_by is not None  # the schema lets only hosts hide things
        label = kind.part_label(obj, host)
        out[host] = Reveal(host, label, kind.revealed_by, tuple(sorted(names)))
    return out


def required_skills(scene: Scene) -> list[tuple[Skill, str]]:
    """(skill, host) pairs a task needs: every host that hides something, in name order."""
    return sorted((r.skill, r.host) for r in reveals(scene).values())
