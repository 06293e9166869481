"""Rigid furniture: table and sofa and shelf (fixed), chair and large box (pushable), blanket.

Pushable objects are free bodies with plausible masses and floor friction; fixed furniture is
welded to the world (the robot never moves it in the paper's tasks).
"""

from __future__ import annotations

from curiousbot.sim.objects.base import (
    BuildContext,
    Segment,
    SimObject,
    add_box,
    object_body,
    scaled_rgb,
)
from curiousbot.sim.scene import PlacedObject

TABLE_TOP_M = 0.04
LEG_M = 0.05


def table_top_z(obj: PlacedObject) -> float:
    """World height of the surface of a table (or the top board of a shelf)."""
    return obj.z_m + obj.size_m[2]


def _single(obj: PlacedObject, free_joint: str | None = None, graspable: bool = False) -> SimObject:
    return SimObject(
        name=obj.name,
        category=obj.category,
        body=obj.name,
        free_joint=free_joint,
        graspable=[obj.name] if graspable else [],
        segments=[Segment(obj.name, obj.category, [obj.name])],
    )


def build_table(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    width, depth, height = obj.size_m
    body, _ = object_body(ctx, obj, obj.z_m)
    hx, hy = depth / 2.0, width / 2.0
    add_box(body, ctx, (hx, hy, TABLE_TOP_M / 2.0), (0.0, 0.0, height - TABLE_TOP_M / 2.0), obj.rgb)
    leg_h = (height - TABLE_TOP_M) / 2.0
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            add_box(
                body,
                ctx,
                (LEG_M / 2.0, LEG_M / 2.0, leg_h),
                (sx * (hx - LEG_M), sy * (hy - LEG_M), leg_h),
                obj.rgb,
            )
    skirt = min(obj.skirt_m, height - TABLE_TOP_M - 0.03)
    if skirt > 0.0:  # an apron all round: only a low camera sees beneath the table
        z = height - TABLE_TOP_M - skirt / 2.0
        rgb = scaled_rgb(obj.rgb, 0.85)
        for sign in (-1.0, 1.0):
            add_box(body, ctx, (0.01, hy, skirt / 2.0), (sign * (hx - 0.01), 0.0, z), rgb)
            add_box(body, ctx, (hx, 0.01, skirt / 2.0), (0.0, sign * (hy - 0.01), z), rgb)
    return _single(obj)


def build_chair(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    """An upholstered chair: a solid base up to the seat (0.45 m) on four short feet, and a
    back rest on the local -x side. Solid, so what stands behind it is really hidden."""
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
    return _single(obj, joint, graspable=True)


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
    return _single(obj, joint, graspable=True)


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
    return _single(obj)


def build_shelf(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    """An open bookshelf: sides, back and three boards (its top board carries objects)."""
    width, depth, height = obj.size_m
    body, _ = object_body(ctx, obj, obj.z_m)
    hx, hy, t = depth / 2.0, width / 2.0, 0.01
    add_box(body, ctx, (t, hy, height / 2.0), (-hx + t, 0.0, height / 2.0), obj.rgb)
    for sign in (-1.0, 1.0):
        add_box(body, ctx, (hx, t, height / 2.0), (0.0, sign * (hy - t), height / 2.0), obj.rgb)
    for fraction in (0.0, 0.5, 1.0):
        z = max(t, min(height - t, fraction * height))
        add_box(body, ctx, (hx, hy, t), (0.0, 0.0, z), obj.rgb)
    return _single(obj)


def build_blanket(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    """The collect target: a thin flat mat on the floor (rigid; only a place to put things)."""
    width, depth, _ = obj.size_m
    body, _ = object_body(ctx, obj, obj.z_m)
    geom = add_box(
        body, ctx, (depth / 2.0, width / 2.0, 0.004), (0.0, 0.0, 0.004), obj.rgb, kind="fabric"
    )
    geom.friction = [1.2, 0.005, 0.0001]
    return _single(obj)
