"""Book: one box."""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco

from curiousbot.sim.objects.base import BuildContext, add_box
from curiousbot.sim.objects.kind import CategoryDefaults
from curiousbot.sim.objects.small import small_kind

if TYPE_CHECKING:
    from curiousbot.sim.scene import PlacedObject


def _add_book(body: mujoco.MjsBody, ctx: BuildContext, obj: PlacedObject) -> None:
    width, depth, height = obj.size_m
    half = (depth / 2.0, width / 2.0, height / 2.0)
    add_box(body, ctx, half, (0, 0, height / 2.0), obj.rgb, mass_kg=obj.mass_kg, kind="fabric")


KIND = small_kind("book", CategoryDefaults((0.17, 0.24, 0.04), 0.5, (0.20, 0.30, 0.70)), _add_book)
