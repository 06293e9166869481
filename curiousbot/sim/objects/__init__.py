"""Procedural MjSpec builders, one small family per module, and each category's defaults.

`CATEGORY_DEFAULTS` holds plausible sizes (width along local y, depth along local x,
height; metres), masses and colours; `build_object` dispatches on the category.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from curiousbot.categories import SMALL_OBJECTS
from curiousbot.errors import SceneError
from curiousbot.sim.objects.base import BuildContext, SimObject
from curiousbot.sim.scene import PlacedObject

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class CategoryDefaults:
    size_m: Vec3
    mass_kg: float
    rgb: Vec3


CATEGORY_DEFAULTS: dict[str, CategoryDefaults] = {
    "cabinet": CategoryDefaults((0.6, 0.45, 0.8), 25.0, (0.55, 0.36, 0.22)),
    "drawer_unit": CategoryDefaults((0.6, 0.45, 0.75), 30.0, (0.80, 0.72, 0.58)),
    "box": CategoryDefaults((0.32, 0.32, 0.22), 0.6, (0.85, 0.55, 0.25)),
    "cloth": CategoryDefaults((0.6, 0.6, 0.01), 0.2, (0.25, 0.45, 0.80)),
    "chair": CategoryDefaults((0.45, 0.45, 0.85), 5.0, (0.45, 0.25, 0.15)),
    "table": CategoryDefaults((1.0, 0.7, 0.72), 20.0, (0.62, 0.45, 0.30)),
    "large_box": CategoryDefaults((0.6, 0.5, 0.55), 4.0, (0.72, 0.58, 0.38)),
    "blanket": CategoryDefaults((0.8, 0.6, 0.01), 0.5, (0.80, 0.25, 0.30)),
    "sofa": CategoryDefaults((1.8, 0.85, 0.85), 60.0, (0.30, 0.35, 0.45)),
    "shelf": CategoryDefaults((0.8, 0.35, 1.2), 20.0, (0.70, 0.60, 0.45)),
    "toy": CategoryDefaults((0.12, 0.10, 0.12), 0.15, (0.95, 0.80, 0.10)),
    "cup": CategoryDefaults((0.08, 0.08, 0.10), 0.2, (0.90, 0.20, 0.20)),
    "ball": CategoryDefaults((0.12, 0.12, 0.12), 0.3, (0.20, 0.75, 0.30)),
    "shoe": CategoryDefaults((0.11, 0.28, 0.10), 0.4, (0.15, 0.15, 0.18)),
    "book": CategoryDefaults((0.17, 0.24, 0.04), 0.5, (0.20, 0.30, 0.70)),
    "bottle": CategoryDefaults((0.07, 0.07, 0.24), 0.5, (0.20, 0.60, 0.85)),
}


def _builders() -> dict[str, Callable[[BuildContext, PlacedObject], SimObject]]:
    from curiousbot.sim.objects import furniture
    from curiousbot.sim.objects.box import build_box
    from curiousbot.sim.objects.cabinet import build_cabinet
    from curiousbot.sim.objects.cloth import build_cloth
    from curiousbot.sim.objects.drawer_unit import build_drawer_unit
    from curiousbot.sim.objects.small import build_small

    return {
        "cabinet": build_cabinet,
        "drawer_unit": build_drawer_unit,
        "table": furniture.build_table,
        "chair": furniture.build_chair,
        "large_box": furniture.build_large_box,
        "sofa": furniture.build_sofa,
        "shelf": furniture.build_shelf,
        "blanket": furniture.build_blanket,
        "box": build_box,
        "cloth": build_cloth,
        **{category: build_small for category in SMALL_OBJECTS},
    }


def build_object(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    """Add `obj` to the spec in `ctx` and describe what was built."""
    builders = _builders()
    if obj.category not in builders:
        raise SceneError(
            f"object {obj.name!r}: no builder for category {obj.category!r};"
            f" valid: {', '.join(sorted(builders))}"
        )
    return builders[obj.category](ctx, obj)
