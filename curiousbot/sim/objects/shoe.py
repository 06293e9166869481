"""Shoe: a flat white sole under an ellipsoid upper."""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco

from curiousbot.sim.objects.base import BuildContext, add_box, add_geom
from curiousbot.sim.objects.kind import CategoryDefaults
from curiousbot.sim.objects.small import G, small_kind

if TYPE_CHECKING:
    from curiousbot.sim.scene import PlacedObject

SOLE_M = 0.03
SOLE_RGB = (0.9, 0.9, 0.9)


def _add_shoe(body: mujoco.MjsBody, ctx: BuildContext, obj: PlacedObject) -> None:
    width, depth, height = obj.size_m
    m = obj.mass_kg
    sole = (depth / 2.0, width / 2.0, SOLE_M / 2.0)
    add_box(body, ctx, sole, (0, 0, SOLE_M / 2.0), SOLE_RGB, mass_kg=0.3 * m, kind="plain")
    upper = [depth / 2.2, width / 2.2, (height - SOLE_M) / 1.4]
    add_geom(body, ctx, G.mjGEOM_ELLIPSOID, upper, (0, 0, SOLE_M), obj.rgb, mass_kg=0.7 * m)


KIND = small_kind("shoe", CategoryDefaults((0.11, 0.28, 0.10), 0.4, (0.15, 0.15, 0.18)), _add_shoe)
