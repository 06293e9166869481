"""Sofa: household furniture fixed to the world (seat, back, arms); not acted on."""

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


def build_sofa(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    width, depth, height = obj.size_m
    body, _ = object_body(ctx, obj, obj.z_m)
    hx, hy = depth / 2.0, width / 2.0
    seat_h = 0.42
    add_box(body, ctx, (hx, hy, seat_h / 2.0), (0.0, 0.0, seat_h / 2.0), obj.rgb, kind="fabric")
    add_box(
        body, ctx, (0.1, hy, height / 2.0), (-hx + 0.1, 0.0, height / 2.0), obj.rgb, kind="fabric"
    )
    for sign in (-1.0, 1.0):
        add_box(body, ctx, (hx, 0.1, 0.31), (0.0, sign * (hy - 0.1), 0.31), obj.rgb, kind="fabric")
    return single_segment(obj)


KIND = ObjectKind(
    category=cat.SOFA,
    defaults=CategoryDefaults((1.8, 0.85, 0.85), 60.0, (0.30, 0.35, 0.45)),
    build=build_sofa,
    furniture="fixed",
)
