"""Ground truth for evaluation, derived from the `Scene` alone (never from the sim state).

`ground_truth(scene)` is the scene's true object graph: every object and part a node (id =
scene name, label = category or part), parts `of` their object, objects `on` the floor
(root) or `on` the table they stand on, hidden objects `inside` / `under` / `behind` their
host. Node bounds are axis-aligned world boxes computed from poses and sizes (approximate
for parts; a cloth is as tall as what it drapes over). Every node's bounds match the
settled simulated geometry within 5 cm (tests/sim/test_ground_truth.py).
`reveals(scene)` says, per host, which skill reveals what it hides.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from curiousbot import categories as cat
from curiousbot.graph import ObjectGraph, ObjectNode, Relation
from curiousbot.sim.objects.cabinet import DOOR_M
from curiousbot.sim.objects.cloth import VERTEX_RADIUS_M
from curiousbot.sim.objects.drawer_unit import PLINTH_M, slot_height
from curiousbot.sim.scene import PlacedObject, Scene

# Which exploration skill reveals what a host of this category hides.
REVEAL_SKILL: dict[str, str] = {
    cat.CABINET: "open",
    cat.DRAWER: "open",
    cat.BOX: "flip",
    cat.CLOTH: "lift",
    cat.TABLE: "sit",
    cat.CHAIR: "push",
    cat.LARGE_BOX: "push",
}


@dataclass(frozen=True)
class Reveal:
    """Acting on `host` with `skill` reveals the `hidden` objects."""

    host: str  # object or part name (a drawer: `dresser/drawer_1`)
    host_label: str
    skill: str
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


def _object_bounds(obj: PlacedObject) -> tuple[np.ndarray, np.ndarray]:
    width, depth, height = obj.size_m
    return _local_box_bounds(obj, (-depth / 2, -width / 2, 0.0), (depth / 2, width / 2, height))


def _cloth_bounds(cloth: PlacedObject, scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """A cloth drapes over what it covers: as tall as the tallest hidden object plus the
    cloth's vertex radius, not the flat sheet its size_m describes."""
    lo, hi = _object_bounds(cloth)
    covered = [h.z_m + h.size_m[2] for h in scene.hidden_objects if h.host == cloth.name]
    if covered:  # its z_m is the height it was dropped from, not where it lies
        lo[2], hi[2] = 0.0, max(covered) + VERTEX_RADIUS_M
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
    width, depth, height = obj.size_m
    hx, hy = depth / 2.0, width / 2.0
    if obj.category == cat.CABINET:
        door = f"{obj.name}/door"
        handle = f"{door}/handle"
        graph.add_node(
            _node(
                door, cat.DOOR, _local_box_bounds(obj, (hx, -hy, 0.0), (hx + DOOR_M, hy, height))
            ),
            parent=obj.name,
            relation=Relation.OF,
        )
        hz = min(height / 2.0, 0.55)
        graph.add_node(
            _node(
                handle,
                cat.HANDLE,
                _local_box_bounds(
                    obj,
                    (hx + DOOR_M, hy - 0.08, hz - 0.07),
                    (hx + DOOR_M + 0.045, hy - 0.04, hz + 0.07),
                ),
            ),
            parent=door,
            relation=Relation.OF,
        )
    elif obj.category == cat.DRAWER_UNIT:
        slot = slot_height(obj)
        for index in range(obj.drawers):
            drawer = f"{obj.name}/drawer_{index}"
            z0 = PLINTH_M + index * slot
            graph.add_node(
                _node(
                    drawer,
                    cat.DRAWER,
                    _local_box_bounds(obj, (-hx, -hy, z0), (hx, hy, z0 + slot)),
                    index=index,
                ),
                parent=obj.name,
                relation=Relation.OF,
            )
            zc = z0 + slot / 2.0
            graph.add_node(
                _node(
                    f"{drawer}/handle",
                    cat.HANDLE,
                    _local_box_bounds(obj, (hx, -0.08, zc - 0.02), (hx + 0.05, 0.08, zc + 0.02)),
                ),
                parent=drawer,
                relation=Relation.OF,
            )


def ground_truth(scene: Scene) -> ObjectGraph:
    """The scene's true object graph (see the module docstring)."""
    graph = ObjectGraph()
    visible = [o for o in scene.objects if not o.hidden]
    # supports first, so `on` edges always find their parent
    ordered = sorted(visible, key=lambda o: o.on is not None)
    for obj in [*ordered, *scene.hidden_objects]:
        bounds = _cloth_bounds(obj, scene) if obj.category == cat.CLOTH else _object_bounds(obj)
        node = _node(obj.name, obj.category, bounds, hidden=obj.hidden)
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
        graph.node(reveal.host).attributes["reveals_with"] = reveal.skill
    return graph


def reveals(scene: Scene) -> dict[str, Reveal]:
    """Per host (object or drawer part) the skill that reveals what it hides."""
    hidden_by: dict[str, list[str]] = {}
    for obj in scene.hidden_objects:
        assert obj.host is not None
        hidden_by.setdefault(obj.host, []).append(obj.name)
    out: dict[str, Reveal] = {}
    for host, names in hidden_by.items():
        label = cat.DRAWER if "/drawer_" in host else scene.object(host).category
        out[host] = Reveal(host, label, REVEAL_SKILL[label], tuple(sorted(names)))
    return out


def required_skills(scene: Scene) -> list[tuple[str, str]]:
    """(skill, host) pairs a task needs: every host that hides something, in name order."""
    return sorted((r.skill, r.host) for r in reveals(scene).values())
