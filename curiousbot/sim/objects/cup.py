"""Cup: a cylinder with a handle."""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco

from curiousbot.sim.objects.base import BuildContext, add_geom
from curiousbot.sim.objects.kind import CategoryDefaults
from curiousbot.sim.objects.small import G, small_kind

if TYPE_CHECKING:
    from curiousbot.sim.scene import PlacedObject


def _add_cup(body: mujoco.MjsBody, ctx: BuildContext, obj: PlacedObject) -> None:
    width, depth, height = obj.size_m
    radius, m = min(width, depth) / 2.0, obj.mass_kg
    cylinder = [radius, height / 2.0]
    add_geom(
        body, ctx, G.mjGEOM_CYLINDER, cylinder, (0, 0, height / 2.0), obj.rgb, mass_kg=0.85 * m
    )
    handle = [0.012, 0.006, height / 4.0]
    add_geom(
        body, ctx, G.mjGEOM_BOX, handle, (radius + 0.01, 0, height / 2.0), obj.rgb, mass_kg=0.15 * m
    )


KIND = small_kind("cup", CategoryDefaults((0.08, 0.08, 0.10), 0.2, (0.90, 0.20, 0.20)), _add_cup)
