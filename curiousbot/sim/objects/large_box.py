"""Large box: a heavy carton on the floor, pushed aside to see what stands behind it."""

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
    single_segment,
)
from curiousbot.sim.objects.kind import CategoryDefaults, ObjectKind, behind, pushed_aside

if TYPE_CHECKING:
    from curiousbot.sim.scene import PlacedObject


def build_large_box(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    width, depth, height = obj.size_m
    body, joint = object_body(ctx, obj, obj.z_m, free=True)
    add_box(
        body,
        ctx,
        (depth / 2.0, width / 2.0, height / 2.0),
        (0.0, 0.0, height / 2.0),
        obj.rgb,
        mass_kg=obj.mass_kg,
        kind="fabric",
        friction=0.5,
    )
    return single_segment(obj, joint, graspable=True)


KIND = ObjectKind(
    category=cat.LARGE_BOX,
    defaults=CategoryDefaults((0.6, 0.5, 0.55), 4.0, (0.72, 0.58, 0.38)),
    build=build_large_box,
    hides=Relation.BEHIND,
    revealed_by=Skill.PUSH,
    place_hidden=behind,
    reveal=pushed_aside,
    furniture="movable",
)
