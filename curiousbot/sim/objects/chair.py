"""Chair: an upholstered free body, pushed aside to see what stands behind it."""

from __future__ import annotations

from typing import TYPE_CHECKING

from curiousbot import categories as cat
from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import Skill
from curiousbot.sim.objects.base import (
    BuildContext,
    SimObject,
    add_box,
    object_body,
    scaled_rgb,
    single_segment,
)
from curiousbot.sim.objects.kind import CategoryDefaults, ObjectKind, behind, pushed_aside

if TYPE_CHECKING:
    from curiousbot.sim.scene import PlacedObject


def build_chair(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    """A solid base up to the seat (0.45 m) on four short feet, and a back rest on the
    local -x side. Solid, so what stands behind it is really hidden."""
    width, depth, height = obj.size_m
    body, joint = object_body(ctx, obj, obj.z_m, free=True)
    hx, hy = depth / 2.0, width / 2.0
    seat_z, foot_h, foot = 0.45, 0.02, 0.04
    mass = obj.mass_kg
    base_h = (seat_z - foot_h) / 2.0
    add_box(
        body,
        ctx,
        (hx, hy, base_h),
        (0.0, 0.0, foot_h + base_h),
        obj.rgb,
        mass_kg=0.6 * mass,
        kind="fabric",
    )
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            add_box(
                body,
                ctx,
                (foot / 2.0, foot / 2.0, foot_h / 2.0),
                (sx * (hx - foot), sy * (hy - foot), foot_h / 2.0),
                (0.2, 0.15, 0.1),
                mass_kg=0.02 * mass,
                friction=0.4,
            )
    back_h = (height - seat_z) / 2.0
    add_box(
        body,
        ctx,
        (0.05, hy, back_h),
        (-hx + 0.05, 0.0, seat_z + back_h),
        scaled_rgb(obj.rgb, 0.85),
        mass_kg=0.32 * mass,
        kind="fabric",
    )
    return single_segment(obj, joint, graspable=True)


KIND = ObjectKind(
    category=cat.CHAIR,
    defaults=CategoryDefaults((0.45, 0.45, 0.85), 5.0, (0.45, 0.25, 0.15)),
    build=build_chair,
    hides=Relation.BEHIND,
    revealed_by=Skill.PUSH,
    place_hidden=behind,
    reveal=pushed_aside,
    furniture="movable",
)
