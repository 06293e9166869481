"""Blanket: the collect target, a thin flat mat on the floor (rigid; a place to put things)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from curiousbot import categories as cat
from curiousbot.sim.objects.base import (
    BuildContext,
    SimObject,
    add_box,
    object_body,
    single_segment,
)
from curiousbot.sim.objects.kind import CategoryDefaults, ObjectKind

if TYPE_CHECKING:
    from curiousbot.sim.scene import PlacedObject


def build_blanket(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    width, depth, _ = obj.size_m
    body, _ = object_body(ctx, obj, obj.z_m)
    geom = add_box(
        body, ctx, (depth / 2.0, width / 2.0, 0.004), (0.0, 0.0, 0.004), obj.rgb, kind="fabric"
    )
    geom.friction = [1.2, 0.005, 0.0001]
    return single_segment(obj)


KIND = ObjectKind(
    category=cat.BLANKET,
    defaults=CategoryDefaults((0.8, 0.6, 0.01), 0.5, (0.80, 0.25, 0.30)),
    build=build_blanket,
    blocks_floor=False,
    furniture="fixed",
)
