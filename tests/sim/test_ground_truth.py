"""Ground truth: every object and part is a node, relations follow the scene file."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from curiousbot import categories as cat
from curiousbot.graph import Relation
from curiousbot.sim.ground_truth import ground_truth, required_skills, reveals
from curiousbot.sim.scene import list_scenes, load_scene
from curiousbot.sim.world import SimWorld


@pytest.mark.parametrize("name", list_scenes())
def test_ground_truth_is_consistent_with_the_scene(name):
    scene = load_scene(name, seed=1)
    graph = ground_truth(scene)
    for obj in scene.objects:
        node = graph.node(obj.name)
        assert node.label == obj.category
        assert node.bounds_min is not None and (node.bounds_max > node.bounds_min).all()
        parents = graph.parents(obj.name)
        assert len(parents) == 1
        parent, relation = parents[0]
        if obj.hidden:
            assert (parent, relation.value) == (obj.host, obj.relation)
        elif obj.on is not None:
            assert (parent, relation) == (obj.on, Relation.ON)
        else:
            assert (parent, relation) == (graph.root_id, Relation.ON)
    for node in graph.non_root_nodes():
        assert node.label in cat.ALL_LABELS
        if node.label in cat.PARTS:
            ((parent, relation),) = graph.parents(node.id)
            assert relation == Relation.OF and node.id.startswith(f"{parent}/")
    parts = sum(
        2 if o.category == cat.CABINET else 2 * o.drawers if o.category == cat.DRAWER_UNIT else 0
        for o in scene.objects
        if not o.hidden
    )
    assert len(graph) == 1 + len(scene.objects) + parts


def test_parts_of_cabinet_and_drawer_unit():
    graph = ground_truth(load_scene("open_drawers", seed=0))
    assert graph.relation("dresser", "dresser/drawer_2") == Relation.OF
    assert graph.relation("dresser/drawer_2", "dresser/drawer_2/handle") == Relation.OF
    assert graph.node("dresser/drawer_2/handle").label == cat.HANDLE
    graph = ground_truth(load_scene("household", seed=0))
    assert graph.relation("cabinet", "cabinet/door") == Relation.OF
    assert graph.relation("cabinet/door", "cabinet/door/handle") == Relation.OF
    assert graph.relation("cabinet", "cup") == Relation.INSIDE
    assert graph.relation("coffee_table", "toy") == Relation.UNDER
    assert graph.relation("shelf", "book") == Relation.ON


@pytest.mark.parametrize(
    ("name", "skills"),
    [
        ("household", {"open", "sit"}),
        ("flip_boxes", {"flip"}),
        ("lift_cloth", {"lift"}),
        ("push_boxes", {"push"}),
        ("check_underneath", {"sit"}),
        ("open_drawers", {"open"}),
    ],
)
def test_reveals_name_the_skill_for_every_hidden_object(name, skills):
    scene = load_scene(name, seed=2)
    found = reveals(scene)
    assert {r.skill for r in found.values()} == skills
    graph = ground_truth(scene)
    for reveal in found.values():
        assert graph.node(reveal.host).attributes["reveals_with"] == reveal.skill
        for hidden in reveal.hidden:
            assert graph.relation(reveal.host, hidden) is not None
    revealed = sorted(h for r in found.values() for h in r.hidden)
    assert revealed == sorted(o.name for o in scene.hidden_objects)
    assert [skill for skill, _ in required_skills(scene)] == sorted(
        r.skill for r in sorted(found.values(), key=lambda r: (r.skill, r.host))
    )


def _simulated_bounds(world, segment_id: int, flexes: list[str]) -> np.ndarray | None:
    """Corners of every geom (its local AABB moved to the world) and cloth vertex of a
    segment, as settled in the simulator."""
    model, data = world.model, world.data
    points = []
    for geom in np.flatnonzero(world._geom_segment[:-1] == segment_id):
        center, half = model.geom_aabb[geom][:3], model.geom_aabb[geom][3:]
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        local = center + signs * half
        points.append(local @ data.geom_xmat[geom].reshape(3, 3).T + data.geom_xpos[geom])
    for name in flexes:
        flex = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, name)
        start, count = model.flex_vertadr[flex], model.flex_vertnum[flex]
        points.append(data.flexvert_xpos[start : start + count])
    return np.concatenate(points) if points else None


@pytest.mark.sim
@pytest.mark.parametrize("name", list_scenes())
def test_ground_truth_bounds_match_the_simulated_geometry(name):
    for seed in (0, 3):
        with SimWorld.from_scene(load_scene(name, seed=seed)) as world:
            graph = world.ground_truth()
            for obj in world.objects.values():
                for segment in obj.segments:
                    points = _simulated_bounds(world, obj.segment_ids[segment.name], segment.flexes)
                    assert points is not None, segment.name
                    node = graph.node(segment.name)
                    error = max(
                        np.abs(points.min(axis=0) - node.bounds_min).max(),
                        np.abs(points.max(axis=0) - node.bounds_max).max(),
                    )
                    assert error < 0.05, (name, seed, segment.name, error)
