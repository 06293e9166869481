"""Open-top box: five thin panels, a free body light enough to flip over.

Lying `upside_down` (the default) its open side faces the floor and whatever it hides sits
beneath it; flipping it over shows what was inside.
"""

from __future__ import annotations

from curiousbot.sim.objects.base import BuildContext, Segment, SimObject, add_box, object_body
from curiousbot.sim.scene import PlacedObject

WALL_M = 0.01


def build_box(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    width, depth, height = obj.size_m
    body, joint = object_body(ctx, obj, obj.z_m, free=True)
    hx, hy, hz, t = depth / 2.0, width / 2.0, height / 2.0, WALL_M / 2.0
    wall_mass = obj.mass_kg / 5.0
    closed_z = height - t if obj.upside_down else t
    add_box(body, ctx, (hx, hy, t), (0.0, 0.0, closed_z), obj.rgb, mass_kg=wall_mass)
    for sign in (-1.0, 1.0):
        add_box(body, ctx, (t, hy, hz), (sign * (hx - t), 0.0, hz), obj.rgb, mass_kg=wall_mass)
        add_box(
            body, ctx, (hx - WALL_M, t, hz), (0.0, sign * (hy - t), hz), obj.rgb, mass_kg=wall_mass
        )
    return SimObject(
        name=obj.name,
        category=obj.category,
        body=obj.name,
        free_joint=joint,
        graspable=[obj.name],
        segments=[Segment(obj.name, obj.category, [obj.name])],
    )
