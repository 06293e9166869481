"""Cabinet: a fixed carcass with one hinged door and a bar handle; things hide inside.

Local frame: origin at the footprint center on the floor, the door on the +x face, hinged
on its -y edge about -z so a positive joint angle swings it out.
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

PANEL_M = 0.02  # carcass panel thickness
DOOR_M = 0.02
GAP_M = 0.004  # clearance between door and carcass
HINGE_RANGE_RAD = (0.0, 2.0)
HINGE_DAMPING_NMS = 0.6
HINGE_FRICTION_NM = 0.15  # keeps the door shut until something pulls it
HANDLE_RGB = (0.75, 0.75, 0.78)


def interior_floor_z(obj: PlacedObject) -> float:
    """Height of the floor inside the cabinet (where hidden objects stand)."""
    return obj.z_m + PANEL_M


def add_bar_handle(
    parent: mujoco.MjsBody,
    ctx: BuildContext,
    name: str,
    pos: tuple[float, float, float],
    length_m: float,
    vertical: bool,
) -> mujoco.MjsBody:
    """A bar handle on standoffs, sticking out along +x of `parent` (its own body, rigid)."""
    body = parent.add_body()
    body.name = name
    body.pos = list(pos)
    standoff = 0.035
    half_len = length_m / 2.0
    bar = (0.008, 0.008, half_len) if vertical else (0.008, half_len, 0.008)
    add_box(body, ctx, bar, (standoff, 0.0, 0.0), HANDLE_RGB, mass_kg=0.1, kind="plain")
    for sign in (-1.0, 1.0):
        offset = (
            (0.0, 0.0, sign * (half_len - 0.01))
            if vertical
            else (0.0, sign * (half_len - 0.01), 0.0)
        )
        add_box(
            body,
            ctx,
            (standoff / 2.0, 0.007, 0.007),
            (standoff / 2.0, offset[1], offset[2]),
            HANDLE_RGB,
            mass_kg=0.02,
            kind="plain",
        )
    return body


def build_cabinet(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    width, depth, height = obj.size_m
    body, _ = object_body(ctx, obj, obj.z_m)
    rgb = obj.rgb
    hx, hy, hz = depth / 2.0, width / 2.0, height / 2.0
    t = PANEL_M / 2.0
    add_box(body, ctx, (hx, hy, t), (0.0, 0.0, t), rgb)  # bottom
    add_box(body, ctx, (hx, hy, t), (0.0, 0.0, height - t), rgb)  # top
    add_box(body, ctx, (t, hy, hz), (-hx + t, 0.0, hz), rgb)  # back
    for sign in (-1.0, 1.0):
        add_box(body, ctx, (hx, t, hz), (0.0, sign * (hy - t), hz), rgb)  # sides

    door = body.add_body()
    door.name = f"{obj.name}/door"
    door.pos = [hx + GAP_M + DOOR_M / 2.0, -hy, 0.0]
    hinge = door.add_joint()
    hinge.name = f"{obj.name}/door/hinge"
    hinge.type = mujoco.mjtJoint.mjJNT_HINGE
    hinge.axis = [0.0, 0.0, -1.0]
    hinge.range = list(HINGE_RANGE_RAD)
    hinge.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    hinge.damping = [HINGE_DAMPING_NMS, 0.0, 0.0]  # polynomial damping: linear term
    hinge.frictionloss = HINGE_FRICTION_NM
    hinge.armature = 0.01
    door_rgb = scaled_rgb(rgb, 1.15)
    add_box(
        door,
        ctx,
        (DOOR_M / 2.0, hy - GAP_M, hz - GAP_M),
        (0.0, hy, hz),
        door_rgb,
        mass_kg=max(1.0, 4.0 * width * height),
    )
    handle = add_bar_handle(
        door,
        ctx,
        f"{obj.name}/door/handle",
        (DOOR_M / 2.0, width - 0.06, min(hz, 0.55)),
        length_m=min(0.14, height * 0.3),
        vertical=True,
    )
    exclude = ctx.spec.add_exclude()  # the door's edge brushes the carcass when it swings
    exclude.bodyname1, exclude.bodyname2 = obj.name, door.name
    return SimObject(
        name=obj.name,
        category=obj.category,
        body=obj.name,
        joints=[hinge.name],
        graspable=[handle.name, door.name],
        segments=[
            Segment(obj.name, obj.category, [obj.name]),
            Segment(door.name, "door", [door.name]),
            Segment(handle.name, "handle", [handle.name]),
        ],
    )


def _place_inside(request: HidingRequest) -> HidingSpot:
    """On the cabinet's floor, 0.05 m back from the center, at its offset along the width."""
    x, y = local_to_world(request.host, -0.05, request.offset_m)
    return HidingSpot(x, y, interior_floor_z(request.host), request.host_name)


def _inner_floor_m(host: PlacedObject) -> tuple[float, float]:
    width, depth, _ = host.size_m
    return width - 2 * PANEL_M, depth - 2 * PANEL_M - 0.1  # objects stand 0.05 m back


def _parts(obj: PlacedObject) -> list[PartBox]:
    width, depth, height = obj.size_m
    hx, hy = depth / 2.0, width / 2.0
    door = f"{obj.name}/door"
    hz = min(height / 2.0, 0.55)
    return [
        PartBox(door, cat.DOOR, obj.name, (hx, -hy, 0.0), (hx + DOOR_M, hy, height)),
        PartBox(
            f"{door}/handle",
            cat.HANDLE,
            door,
            (hx + DOOR_M, hy - 0.08, hz - 0.07),
            (hx + DOOR_M + 0.045, hy - 0.04, hz + 0.07),
        ),
    ]


def _door_angle(
    world: SimWorld, host: str, hidden: tuple[str, ...], config: RevealConfig
) -> RevealMeasure:
    return RevealMeasure(joint_position(world, f"{host}/door/hinge"), config.door_open_rad, "rad")


KIND = ObjectKind(
    category=cat.CABINET,
    defaults=CategoryDefaults((0.6, 0.45, 0.8), 25.0, (0.55, 0.36, 0.22)),
    build=build_cabinet,
    hides=Relation.INSIDE,
    revealed_by=Skill.OPEN,
    place_hidden=_place_inside,
    inner_floor_m=_inner_floor_m,
    headroom_m=lambda host: host.size_m[2] - 0.05,
    parts=_parts,
    reveal=_door_angle,
    furniture="fixed",
)
