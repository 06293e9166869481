"""Drawer unit: a fixed carcass with `drawers` sliding drawers (bottom one is drawer_0).

Each drawer is an open tray on a slide joint along local +x with a bar handle on its front.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco

from curiousbot import categories as cat
from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import Skill
from curiousbot.sim.objects.base import (
    BuildContext,
    Segment,
    SimObject,
    add_box,
    object_body,
    scaled_rgb,
)
from curiousbot.sim.objects.cabinet import add_bar_handle
from curiousbot.sim.objects.kind import (
    CategoryDefaults,
    HidingRequest,
    HidingSpot,
    ObjectKind,
    PartBox,
    RevealMeasure,
    joint_position,
    local_to_world,
)

if TYPE_CHECKING:
    from curiousbot.sim.reveal_state import RevealConfig
    from curiousbot.sim.scene import PlacedObject
    from curiousbot.sim.world import SimWorld

PANEL_M = 0.02
PLINTH_M = 0.05
CLEARANCE_M = 0.006
SLIDE_FRACTION = 0.75  # how far a drawer slides out, as a fraction of the unit's depth
SLIDE_DAMPING_NS_M = 8.0
SLIDE_FRICTION_N = 1.0


def slot_height(obj: PlacedObject) -> float:
    return (obj.size_m[2] - PLINTH_M - PANEL_M) / obj.drawers


def drawer_floor_z(obj: PlacedObject, index: int) -> float:
    """World height of drawer `index`'s floor (where hidden objects stand)."""
    return obj.z_m + PLINTH_M + index * slot_height(obj) + CLEARANCE_M + PANEL_M


def build_drawer_unit(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    width, depth, height = obj.size_m
    body, _ = object_body(ctx, obj, obj.z_m)
    rgb = obj.rgb
    hx, hy = depth / 2.0, width / 2.0
    t = PANEL_M / 2.0
    add_box(body, ctx, (hx, hy, PLINTH_M / 2.0), (0.0, 0.0, PLINTH_M / 2.0), rgb)  # plinth
    add_box(body, ctx, (hx, hy, t), (0.0, 0.0, height - t), rgb)  # top
    add_box(body, ctx, (t, hy, height / 2.0), (-hx + t, 0.0, height / 2.0), rgb)  # back
    for sign in (-1.0, 1.0):
        add_box(body, ctx, (hx, t, height / 2.0), (0.0, sign * (hy - t), height / 2.0), rgb)
    segments = [Segment(obj.name, obj.category, [obj.name])]
    joints, graspable = [], []
    slot = slot_height(obj)
    inner_hy = hy - PANEL_M - CLEARANCE_M
    # The tray runs from just inside the back panel to the carcass front; the front panel is
    # an overlay just outside the carcass, so a closed drawer touches nothing.
    tray_back_x, tray_front_x = -hx + PANEL_M + CLEARANCE_M, hx + CLEARANCE_M
    tray_hx, tray_cx = (tray_front_x - tray_back_x) / 2.0, (tray_front_x + tray_back_x) / 2.0
    wall_h = slot - 2 * CLEARANCE_M - 0.03  # tray side height
    front_rgb = scaled_rgb(rgb, 1.1)
    for index in range(obj.drawers):
        name = f"{obj.name}/drawer_{index}"
        drawer = body.add_body()
        drawer.name = name
        z0 = PLINTH_M + index * slot + CLEARANCE_M  # bottom of the tray
        drawer.pos = [0.0, 0.0, z0]
        slide = drawer.add_joint()
        slide.name = f"{name}/slide"
        slide.type = mujoco.mjtJoint.mjJNT_SLIDE
        slide.axis = [1.0, 0.0, 0.0]
        slide.range = [0.0, SLIDE_FRACTION * depth]
        slide.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        slide.damping = [SLIDE_DAMPING_NS_M, 0.0, 0.0]  # polynomial damping: linear term
        slide.frictionloss = SLIDE_FRICTION_N
        slide.armature = 0.05
        add_box(drawer, ctx, (tray_hx, inner_hy, t), (tray_cx, 0.0, t), rgb, mass_kg=1.0)  # floor
        add_box(drawer, ctx, (t, inner_hy, wall_h / 2.0), (tray_back_x + t, 0.0, wall_h / 2.0), rgb)
        for sign in (-1.0, 1.0):
            add_box(
                drawer,
                ctx,
                (tray_hx, t, wall_h / 2.0),
                (tray_cx, sign * (inner_hy - t), wall_h / 2.0),
                rgb,
                mass_kg=0.3,
            )
        front_h = slot - 2 * CLEARANCE_M
        add_box(
            drawer,
            ctx,
            (t, hy - CLEARANCE_M, front_h / 2.0),
            (tray_front_x + t, 0.0, front_h / 2.0),
            front_rgb,
            mass_kg=0.6,
        )
        handle = add_bar_handle(
            drawer,
            ctx,
            f"{name}/handle",
            (tray_front_x + PANEL_M, 0.0, front_h / 2.0),
            length_m=min(0.16, width * 0.35),
            vertical=False,
        )
        exclude = ctx.spec.add_exclude()  # the tray slides inside the carcass frictionlessly
        exclude.bodyname1, exclude.bodyname2 = obj.name, name
        joints.append(slide.name)
        graspable += [handle.name, name]
        segments += [Segment(name, "drawer", [name]), Segment(handle.name, "handle", [handle.name])]
    return SimObject(
        name=obj.name,
        category=obj.category,
        body=obj.name,
        joints=joints,
        graspable=graspable,
        segments=segments,
    )


def _place_inside(request: HidingRequest) -> HidingSpot:
    """In the named drawer (`unit/drawer_1`), or in one the seed picks when the unit is named."""
    host, host_name = request.host, request.host_name
    if "/" in host_name:
        index = int(host_name.rsplit("_", 1)[1])
    else:
        index = int(request.rng.integers(host.drawers))
        host_name = f"{host.name}/drawer_{index}"
    x, y = local_to_world(host, 0.0, request.offset_m)
    return HidingSpot(x, y, drawer_floor_z(host, index), host_name)


def _inner_floor_m(host: PlacedObject) -> tuple[float, float]:
    width, depth, _ = host.size_m
    return width - 4 * PANEL_M - 2 * CLEARANCE_M, depth - 2 * PANEL_M  # the tray's floor


def _parts(obj: PlacedObject) -> list[PartBox]:
    width, depth, _ = obj.size_m
    hx, hy = depth / 2.0, width / 2.0
    slot = slot_height(obj)
    parts = []
    for index in range(obj.drawers):
        drawer = f"{obj.name}/drawer_{index}"
        z0 = PLINTH_M + index * slot
        zc = z0 + slot / 2.0
        parts += [
            PartBox(
                drawer, cat.DRAWER, obj.name, (-hx, -hy, z0), (hx, hy, z0 + slot), {"index": index}
            ),
            PartBox(
                f"{drawer}/handle",
                cat.HANDLE,
                drawer,
                (hx, -0.08, zc - 0.02),
                (hx + 0.05, 0.08, zc + 0.02),
            ),
        ]
    return parts


def _drawer_pulled(
    world: SimWorld, host: str, hidden: tuple[str, ...], config: RevealConfig
) -> RevealMeasure:
    """How far the drawer `host` (`unit/drawer_i`) is out, as a fraction of its travel."""
    joint = f"{host}/slide"
    travel = joint_position(world, joint) / float(world.model.joint(joint).range[1])
    return RevealMeasure(travel, config.drawer_open_fraction, "fraction")


KIND = ObjectKind(
    category=cat.DRAWER_UNIT,
    defaults=CategoryDefaults((0.6, 0.45, 0.75), 30.0, (0.80, 0.72, 0.58)),
    build=build_drawer_unit,
    hides=Relation.INSIDE,
    revealed_by=Skill.OPEN,
    place_hidden=_place_inside,
    inner_floor_m=_inner_floor_m,
    headroom_m=lambda host: slot_height(host) - 0.05,
    parts=_parts,
    reveal=_drawer_pulled,
    furniture="fixed",
    settings=("drawers",),
)
