"""Small objects that hide or get collected: toy, cup, ball, shoe, book, bottle.

Each is a free body of primitives sized from `size_m` (width, depth, height), so a scene can
scale them; masses are spread over the geoms.
"""

from __future__ import annotations

import mujoco

from curiousbot.sim.objects.base import (
    BuildContext,
    Segment,
    SimObject,
    add_box,
    add_geom,
    object_body,
)
from curiousbot.sim.scene import PlacedObject

G = mujoco.mjtGeom


def build_small(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    width, depth, height = obj.size_m
    body, joint = object_body(ctx, obj, obj.z_m + 0.002, free=True)
    m, rgb, kind = obj.mass_kg, obj.rgb, obj.category
    radius = min(width, depth) / 2.0
    if kind == "ball":
        add_geom(body, ctx, G.mjGEOM_SPHERE, [height / 2.0], (0, 0, height / 2.0), rgb, mass_kg=m)
    elif kind == "cup":
        add_geom(
            body,
            ctx,
            G.mjGEOM_CYLINDER,
            [radius, height / 2.0],
            (0, 0, height / 2.0),
            rgb,
            mass_kg=0.85 * m,
        )
        add_geom(  # the handle
            body,
            ctx,
            G.mjGEOM_BOX,
            [0.012, 0.006, height / 4.0],
            (radius + 0.01, 0, height / 2.0),
            rgb,
            mass_kg=0.15 * m,
        )
    elif kind == "bottle":
        body_h = 0.7 * height
        add_geom(
            body,
            ctx,
            G.mjGEOM_CYLINDER,
            [radius, body_h / 2.0],
            (0, 0, body_h / 2.0),
            rgb,
            mass_kg=0.85 * m,
        )
        neck_h = height - body_h
        add_geom(
            body,
            ctx,
            G.mjGEOM_CYLINDER,
            [radius * 0.4, neck_h / 2.0],
            (0, 0, body_h + neck_h / 2.0),
            (0.9, 0.9, 0.9),
            mass_kg=0.15 * m,
        )
    elif kind == "shoe":
        sole = 0.03
        add_box(
            body,
            ctx,
            (depth / 2.0, width / 2.0, sole / 2.0),
            (0, 0, sole / 2.0),
            (0.9, 0.9, 0.9),
            mass_kg=0.3 * m,
            kind="plain",
        )
        add_geom(
            body,
            ctx,
            G.mjGEOM_ELLIPSOID,
            [depth / 2.2, width / 2.2, (height - sole) / 1.4],
            (0, 0, sole),
            rgb,
            mass_kg=0.7 * m,
        )
    elif kind == "book":
        add_box(
            body,
            ctx,
            (depth / 2.0, width / 2.0, height / 2.0),
            (0, 0, height / 2.0),
            rgb,
            mass_kg=m,
            kind="fabric",
        )
    else:  # toy: a little figure, body and head
        body_h = 0.6 * height
        add_box(
            body,
            ctx,
            (depth / 2.0, width / 2.0, body_h / 2.0),
            (0, 0, body_h / 2.0),
            rgb,
            mass_kg=0.7 * m,
            kind="plain",
        )
        head_r = min(radius, (height - body_h) / 2.0)
        add_geom(
            body,
            ctx,
            G.mjGEOM_SPHERE,
            [head_r],
            (0, 0, body_h + head_r),
            (0.95, 0.55, 0.45),
            mass_kg=0.3 * m,
        )
    return SimObject(
        name=obj.name,
        category=obj.category,
        body=obj.name,
        free_joint=joint,
        graspable=[obj.name],
        segments=[Segment(obj.name, obj.category, [obj.name])],
    )
