"""Cloth: a coarse MuJoCo flex (flexcomp grid) dropped over what it hides so it drapes.

MjSpec has no flexcomp builder, so the grid is written as a tiny MJCF document, parsed
into its own spec and attached at the cloth's pose (the compiler expands it into one body
per vertex plus the flex). Geoms collide with the flex's triangles inflated by the vertex
radius; with 0.005 m objects still poked through the deforming sheet, 0.015 m fixed it
(measured; see "Cloth" in docs/scenes.md). Objects taller than 0.15 m are not covered
(curiousbot.sim.layout rejects them): the coarse grid slides off a narrow top.
"""

from __future__ import annotations

import mujoco

from curiousbot.sim.objects.base import BuildContext, Segment, SimObject, yaw_quat
from curiousbot.sim.scene import PlacedObject

VERTICES_PER_SIDE = 9  # odd, so one vertex sits at the centre (the grasp point)
VERTEX_RADIUS_M = 0.015
DROP_CLEARANCE_M = 0.05  # the cloth starts this far above what it covers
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
    """The vertex body at the cloth's centre, which the gripper welds to when lifting."""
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
