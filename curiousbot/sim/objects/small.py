"""What the small objects share (toy, cup, ball, shoe, book, bottle: one module each).

Each is a free body of primitives sized from `size_m` (width, depth, height), so a scene can
scale it, standing 2 mm above its support so it settles onto it; its module adds the shape.
Small objects may be hidden, scattered as distractors and collected.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import mujoco

from curiousbot.sim.objects.base import BuildContext, SimObject, object_body, single_segment
from curiousbot.sim.objects.kind import CategoryDefaults, ObjectKind

if TYPE_CHECKING:
    from curiousbot.sim.scene import PlacedObject

G = mujoco.mjtGeom
AddShape = Callable[[mujoco.MjsBody, BuildContext, "PlacedObject"], None]
"""Adds the geoms of one small object to its body (masses spread over the geoms)."""


def small_kind(category: str, defaults: CategoryDefaults, add_shape: AddShape) -> ObjectKind:
    """The record of a small object whose shape `add_shape` builds."""

    def build(ctx: BuildContext, obj: PlacedObject) -> SimObject:
        body, joint = object_body(ctx, obj, obj.z_m + 0.002, free=True)
        add_shape(body, ctx, obj)
        return single_segment(obj, joint, graspable=True)

    return ObjectKind(category, defaults, build, small=True)
