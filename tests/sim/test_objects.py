"""Every category builds; masses, joint limits and damping are what the scene asks for."""

from __future__ import annotations

import textwrap

import mujoco
import numpy as np
import pytest

from curiousbot.sim.objects import CATEGORY_DEFAULTS
from curiousbot.sim.objects.cloth import VERTEX_RADIUS_M
from curiousbot.sim.scene import load_scene
from curiousbot.sim.world import SimWorld

pytestmark = pytest.mark.sim

ALL_CATEGORIES = """
name: showroom
room: {size_m: [8.0, 6.0]}
robot: {start: {x: 1.0, y: 3.0}}
objects:
  - {name: cabinet, category: cabinet, pose: {x: 7.6, y: 1.0, yaw: 3.14159}}
  - {name: dresser, category: drawer_unit, pose: {x: 7.6, y: 2.2, yaw: 3.14159}, drawers: 4}
  - {name: shelf, category: shelf, pose: {x: 7.7, y: 3.4, yaw: 3.14159}}
  - {name: sofa, category: sofa, pose: {x: 5.0, y: 5.4, yaw: -1.5708}}
  - {name: table, category: table, pose: {x: 5.0, y: 3.5}}
  - {name: chair, category: chair, pose: {x: 3.5, y: 1.0}}
  - {name: carton, category: large_box, pose: {x: 3.5, y: 2.2}, mass_kg: 6.0}
  - {name: box, category: box, pose: {x: 3.5, y: 4.5}}
  - {name: cloth, category: cloth, pose: {x: 2.5, y: 5.0}}
  - {name: blanket, category: blanket, pose: {x: 5.0, y: 0.8}}
  - {name: toy, category: toy, pose: {x: 2.5, y: 1.0}}
  - {name: cup, category: cup, pose: {x: 4.9, y: 3.4}, on_top_of: table}
  - {name: ball, category: ball, pose: {x: 2.5, y: 1.5}}
  - {name: shoe, category: shoe, pose: {x: 2.5, y: 2.0}}
  - {name: book, category: book, pose: {x: 7.7, y: 3.4}, on_top_of: shelf}
  - {name: bottle, category: bottle, pose: {x: 2.5, y: 2.6}}
"""


@pytest.fixture(scope="module")
def showroom(tmp_path_factory):
    path = tmp_path_factory.mktemp("scene") / "showroom.yaml"
    path.write_text(textwrap.dedent(ALL_CATEGORIES))
    world = SimWorld.from_scene(load_scene(path))
    yield world
    world.close()


def test_every_category_builds(showroom):
    assert {o.category for o in showroom.objects.values()} == set(CATEGORY_DEFAULTS)


def test_free_objects_weigh_what_the_scene_says_and_rest_where_placed(showroom):
    model = showroom.model
    for obj in showroom.objects.values():
        if obj.free_joint is None:
            continue
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, obj.body)
        placed = showroom.scene.object(obj.name)
        assert model.body_subtreemass[body] == pytest.approx(placed.mass_kg, rel=0.05), obj.name
        position = showroom.body_pose(obj.body)[:3, 3]
        assert np.hypot(position[0] - placed.pose.x, position[1] - placed.pose.y) < 0.02
        assert abs(position[2] - placed.z_m) < 0.02, obj.name  # standing, not sunk or thrown
    carton = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "carton")
    assert model.body_subtreemass[carton] == pytest.approx(6.0)


def test_articulated_parts_have_limits_and_damping(showroom):
    joints = showroom.objects["cabinet"].joints + showroom.objects["dresser"].joints
    assert len(joints) == 1 + 4
    for name in joints:
        joint = showroom.model.joint(name)
        assert joint.limited[0] == 1 and joint.range[1] > joint.range[0] >= 0.0
        assert joint.damping[0] > 0.0
        assert showroom.data.qpos[joint.qposadr[0]] == pytest.approx(0.0, abs=1e-3)  # shut
    hinge = showroom.model.joint("cabinet/door/hinge")
    assert 1.5 < hinge.range[1] < 2.2  # radians, not degrees


def test_cloth_is_a_flex_with_a_large_vertex_radius(showroom):
    assert showroom.model.nflex == 1
    assert showroom.model.flex_radius[0] == pytest.approx(VERTEX_RADIUS_M)
    assert "cloth/mesh_40" in showroom.objects["cloth"].graspable
