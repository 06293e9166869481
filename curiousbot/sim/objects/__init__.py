"""Object kinds: one module per category, each with its `KIND` record, and their registry.

`OBJECT_KINDS` maps a category to its `ObjectKind` (defaults, builder, how it hides things,
parts, reveal check; see `kind.py`). It is filled by importing every module of this
package that defines `KIND`, so adding a category is adding one module (and its label to
the shared vocabulary in `curiousbot.categories`; see docs/scenes.md). Modules without a
`KIND` hold what several kinds share: `base` (builder helpers), `kind` (the record),
`small` (the small objects' common body).
"""

from __future__ import annotations

import importlib
import pkgutil
from typing import TYPE_CHECKING

from curiousbot.categories import ALL_LABELS
from curiousbot.errors import SceneError
from curiousbot.sim.objects.kind import CategoryDefaults, ObjectKind

if TYPE_CHECKING:
    from curiousbot.sim.objects.base import BuildContext, SimObject
    from curiousbot.sim.scene import PlacedObject


def _discover() -> dict[str, ObjectKind]:
    """Every `KIND` of this package, in the order of the shared vocabulary."""
    found: dict[str, ObjectKind] = {}
    for info in pkgutil.iter_modules(__path__):
        kind = getattr(importlib.import_module(f"{__name__}.{info.name}"), "KIND", None)
        if isinstance(kind, ObjectKind):
            found[kind.category] = kind
    order = {label: index for index, label in enumerate(ALL_LABELS)}
    return dict(sorted(found.items(), key=lambda item: (order.get(item[0], len(order)), item[0])))


OBJECT_KINDS: dict[str, ObjectKind] = _discover()
"""Category -> its record, in the order of `curiousbot.categories.ALL_LABELS`."""

CATEGORY_DEFAULTS: dict[str, CategoryDefaults] = {
    category: kind.defaults for category, kind in OBJECT_KINDS.items()
}
"""Category -> default size (width along local y, depth along local x, height), mass, rgb."""


def object_kind(category: str) -> ObjectKind:
    """The record of `category`, or `SceneError` listing the known ones."""
    try:
        return OBJECT_KINDS[category]
    except KeyError:
        raise SceneError(f"no object kind {category!r}; valid: {', '.join(OBJECT_KINDS)}") from None


def build_object(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    """Add `obj` to the spec in `ctx` and describe what was built."""
    if obj.category not in OBJECT_KINDS:
        raise SceneError(
            f"object {obj.name!r}: no builder for category {obj.category!r};"
            f" valid: {', '.join(sorted(OBJECT_KINDS))}"
        )
    return OBJECT_KINDS[obj.category].build(ctx, obj)


__all__ = [
    "CATEGORY_DEFAULTS",
    "OBJECT_KINDS",
    "CategoryDefaults",
    "ObjectKind",
    "build_object",
    "object_kind",
]
