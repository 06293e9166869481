"""Bottle: a cylinder with a narrow light neck."""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco

from curiousbot.sim.objects.base import BuildContext, add_geom
from curiousbot.sim.objects.kind import CategoryDefaults
from curiousbot.sim.objects.small import G, small_kind

if TYPE_CHECKING:
    from curiousbot.sim.scene import PlacedObject

NECK_RGB = (0.9, 0.9, 0.9)


def _add_bottle(body: mujoco.MjsBody, ctx: BuildContext, obj: PlacedObject) -> None:
    width, depth, height = obj.size_m
    radius, m = min(width, depth) / 2.0, obj.mass_kg
    body_h = 0.7 * height
    neck_h = height - body_h
    main = [radius, body_h / 2.0]
    add_geom(body, ctx, G.mjGEOM_CYLINDER, main, (0, 0, body_h / 2.0), obj.rgb, mass_kg=0.85 * m)
    neck = [radius * 0.4, neck_h / 2.0]
    neck_z = body_h + neck_h / 2.0
    add_geom(body, ctx, G.mjGEOM_CYLINDER, neck, (0, 0, neck_z), NECK_RGB, mass_kg=0.15 * m)


KIND = small_kind(
    "bottle", CategoryDefaults((0.07, 0.07, 0.24), 0.5, (0.20, 0.60, 0.85)), _add_bottle
)
