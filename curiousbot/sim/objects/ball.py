"""Ball: a sphere as tall as the object."""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco

from curiousbot.sim.objects.base import BuildContext, add_geom
from curiousbot.sim.objects.kind import CategoryDefaults
from curiousbot.sim.objects.small import G, small_kind

if TYPE_CHECKING:
    from curiousbot.sim.scene import PlacedObject


def _add_ball(body: mujoco.MjsBody, ctx: BuildContext, obj: PlacedObject) -> None:
    height = obj.size_m[2]
    add_geom(
        body,
        ctx,
        G.mjGEOM_SPHERE,
        [height / 2.0],
        (0, 0, height / 2.0),
        obj.rgb,
        mass_kg=obj.mass_kg,
    )


KIND = small_kind("ball", CategoryDefaults((0.12, 0.12, 0.12), 0.3, (0.20, 0.75, 0.30)), _add_ball)
