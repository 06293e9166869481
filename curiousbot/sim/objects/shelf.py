"""Shelf: an open bookshelf fixed to the world; its top board carries objects."""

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
from curiousbot.sim.objects.kind import CategoryDefaults, ObjectKind, top_z

if TYPE_CHECKING:
    from curiousbot.sim.scene import PlacedObject


def build_shelf(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    """Sides, back and three boards."""
    width, depth, height = obj.size_m
    body, _ = object_body(ctx, obj, obj.z_m)
    hx, hy, t = depth / 2.0, width / 2.0, 0.01
    add_box(body, ctx, (t, hy, height / 2.0), (-hx + t, 0.0, height / 2.0), obj.rgb)
    for sign in (-1.0, 1.0):
        add_box(body, ctx, (hx, t, height / 2.0), (0.0, sign * (hy - t), height / 2.0), obj.rgb)
    for fraction in (0.0, 0.5, 1.0):
        z = max(t, min(height - t, fraction * height))
        add_box(body, ctx, (hx, hy, t), (0.0, 0.0, z), obj.rgb)
    return single_segment(obj)


KIND = ObjectKind(
    category=cat.SHELF,
    defaults=CategoryDefaults((0.8, 0.35, 1.2), 20.0, (0.70, 0.60, 0.45)),
    build=build_shelf,
    top_z_m=top_z,
    furniture="fixed",
)
