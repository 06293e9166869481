"""Toy: a little figure, a box body and a round head."""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco

from curiousbot.sim.objects.base import BuildContext, add_box, add_geom
from curiousbot.sim.objects.kind import CategoryDefaults
from curiousbot.sim.objects.small import G, small_kind

if TYPE_CHECKING:
    from curiousbot.sim.scene import PlacedObject

HEAD_RGB = (0.95, 0.55, 0.45)


def _add_toy(body: mujoco.MjsBody, ctx: BuildContext, obj: PlacedObject) -> None:
    width, depth, height = obj.size_m
    m = obj.mass_kg
    body_h = 0.6 * height
    trunk = (depth / 2.0, width / 2.0, body_h / 2.0)
    add_box(body, ctx, trunk, (0, 0, body_h / 2.0), obj.rgb, mass_kg=0.7 * m, kind="plain")
    head_r = min(min(width, depth) / 2.0, (height - body_h) / 2.0)
    head_z = body_h + head_r
    add_geom(body, ctx, G.mjGEOM_SPHERE, [head_r], (0, 0, head_z), HEAD_RGB, mass_kg=0.3 * m)


KIND = small_kind("toy", CategoryDefaults((0.12, 0.10, 0.12), 0.15, (0.95, 0.80, 0.10)), _add_toy)
