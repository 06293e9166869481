"""Cloth: a coarse MuJoCo flex (flexcomp grid) dropped over what it hides so it drapes.

MjSpec has no flexcomp builder, so the grid is written as a tiny MJCF document, parsed
into its own spec and attached at the cloth's pose (the compiler expands it into one body
per vertex plus the flex). Geoms collide with the flex's triangles inflated by the vertex
radius; with 0.005 m objects still poked through the deforming sheet, 0.015 m fixed it
(measured; see "Cloth" in docs/scenes.md). Objects taller than 0.15 m are not covered
(the layout rejects them): the coarse grid slides off a narrow top.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from curiousbot import categories as cat
from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import Skill
from curiousbot.sim.objects.base import BuildContext, Segment, SimObject, yaw_quat
from curiousbot.sim.objects.kind import CategoryDefaults, ObjectKind, RevealMeasure, beneath

if TYPE_CHECKING:
    from curiousbot.sim.reveal_state import RevealConfig
    from curiousbot.sim.scene import PlacedObject, Scene
    from curiousbot.sim.world import SimWorld

VERTICES_PER_SIDE = 9  # odd, so one vertex sits at the center (the grasp point)
VERTEX_RADIUS_M = 0.015
DROP_CLEARANCE_M = 0.05  # the cloth starts this far above what it covers
# A cloth hides only what it drapes over with room to spare: objects up to this tall, and
# this much cloth beyond the hidden objects' footprint on every side (a taller, narrow
# object lets the coarse grid slide off its top; measured with a 0.24 m bottle).
CLOTH_MAX_COVER_HEIGHT_M = 0.15
CLOTH_SKIRT_M = 0.12
# Touches objects, the floor and the robot's gripper and body, but not the robot's legs
# (see the collision bits in curiousbot/sim/robot_model.py).
CLOTH_CONTYPE, CLOTH_CONAFFINITY = 8, 3

_TEMPLATE = """<mujoco><worldbody>
  <flexcomp name="mesh" type="grid" count="{n} {n} 1" spacing="{sx} {sy} 0.05"
      radius="{radius}" dim="2" mass="{mass}" rgba="{rgba}">
    <contact condim="3" selfcollide="none" solref="0.01 1" friction="0.8"
        contype="{contype}" conaffinity="{conaffinity}"/>
    <edge equality="true" damping="0.01"/>
  </flexcomp>
</worldbody></mujoco>"""


def grasp_body(name: str) -> str:
    """The vertex body at the cloth's center, which the gripper welds to when lifting."""
    return f"{name}/mesh_{(VERTICES_PER_SIDE * VERTICES_PER_SIDE) // 2}"


def build_cloth(ctx: BuildContext, obj: PlacedObject, drop_z_m: float = 0.0) -> SimObject:
    """Attach the cloth grid at the object's pose, `drop_z_m` above the floor."""
    width, depth, _ = obj.size_m
    n = VERTICES_PER_SIDE
    rgba = " ".join(f"{c:.3f}" for c in (*obj.rgb, 1.0))
    xml = _TEMPLATE.format(
        n=n,
        sx=depth / (n - 1),
        sy=width / (n - 1),
        radius=VERTEX_RADIUS_M,
        mass=obj.mass_kg,
        contype=CLOTH_CONTYPE,
        conaffinity=CLOTH_CONAFFINITY,
        rgba=rgba,
    )
    child = mujoco.MjSpec.from_string(xml)
    frame = ctx.spec.worldbody.add_frame()
    frame.pos = [obj.pose.x, obj.pose.y, max(drop_z_m, obj.z_m) + VERTEX_RADIUS_M]
    frame.quat = yaw_quat(obj.pose.yaw)
    ctx.spec.attach(child, frame=frame, prefix=f"{obj.name}/")
    bodies = [f"{obj.name}/mesh_{i}" for i in range(n * n)]
    return SimObject(
        name=obj.name,
        category=obj.category,
        body=grasp_body(obj.name),
        graspable=[grasp_body(obj.name)],
        segments=[Segment(obj.name, obj.category, bodies, flexes=[f"{obj.name}/mesh"])],
    )


def _draped_z_m(cloth: PlacedObject, scene: Scene) -> tuple[float, float] | None:
    """A cloth drapes over what it covers: as tall as the tallest hidden object plus the
    vertex radius, not the flat sheet its size_m describes (its z_m is the drop height)."""
    covered = [h.z_m + h.size_m[2] for h in scene.hidden_objects if h.host == cloth.name]
    return (0.0, max(covered) + VERTEX_RADIUS_M) if covered else None


def _clearance(
    world: SimWorld, cloth: str, hidden: tuple[str, ...], config: RevealConfig
) -> RevealMeasure:
    """Smallest horizontal gap between a cloth vertex (low enough to cover) and a hidden
    object's footprint circle; negative while the cloth still lies over it."""
    ids = [
        mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_BODY, f"{cloth}/mesh_{i}")
        for i in range(VERTICES_PER_SIDE * VERTICES_PER_SIDE)
    ]
    vertices = world.data.xpos[ids]
    gaps = []
    for name in hidden:
        obj = world.scene.object(name)
        center = world.body_pose(name)[:3, 3]
        radius = 0.5 * math.hypot(obj.size_m[0], obj.size_m[1])
        low = vertices[:, 2] < center[2] + obj.size_m[2] + 0.15
        if not low.any():
            gaps.append(np.inf)
            continue
        distance = np.linalg.norm(vertices[low, :2] - center[:2], axis=1) - radius
        gaps.append(float(distance.min()))
    return RevealMeasure(min(gaps), config.cloth_clear_m, "m")


KIND = ObjectKind(
    category=cat.CLOTH,
    defaults=CategoryDefaults((0.6, 0.6, 0.01), 0.2, (0.25, 0.45, 0.80)),
    build=build_cloth,
    blocks_floor=False,
    hides=Relation.UNDER,
    revealed_by=Skill.LIFT,
    place_hidden=beneath,
    inner_floor_m=lambda host: (
        host.size_m[0] - 2 * CLOTH_SKIRT_M,
        host.size_m[1] - 2 * CLOTH_SKIRT_M,
    ),
    headroom_m=lambda host: CLOTH_MAX_COVER_HEIGHT_M,
    drop_clearance_m=DROP_CLEARANCE_M,
    true_z_m=_draped_z_m,
    reveal=_clearance,
)
