"""Open-top box: five thin panels, a free body light enough to flip over.

Lying `upside_down` (the default) its open side faces the floor and whatever it hides sits
beneath it; flipping it over shows what was inside.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from curiousbot import categories as cat
from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import Skill
from curiousbot.sim.objects.base import (
    BuildContext,
    SimObject,
    add_box,
    object_body,
    single_segment,
)
from curiousbot.sim.objects.kind import (
    CategoryDefaults,
    HidingRequest,
    HidingSpot,
    ObjectKind,
    RevealMeasure,
    local_to_world,
)

if TYPE_CHECKING:
    from curiousbot.sim.reveal_state import RevealConfig
    from curiousbot.sim.scene import PlacedObject
    from curiousbot.sim.world import SimWorld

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
    return single_segment(obj, joint, graspable=True)


def _place_inside(request: HidingRequest) -> HidingSpot:
    """Beneath the upside-down box, on whatever it stands on."""
    x, y = local_to_world(request.host, 0.0, request.offset_m)
    return HidingSpot(x, y, request.host.z_m, request.host_name)


def _turned_over(
    world: SimWorld, host: str, hidden: tuple[str, ...], config: RevealConfig
) -> RevealMeasure:
    """1 - cos of the box's up axis to world z, so that larger means more revealed."""
    up_cos = float(world.body_pose(host)[2, 2])
    return RevealMeasure(1.0 - up_cos, 1.0 - config.box_turned_cos, "1-cos")


KIND = ObjectKind(
    category=cat.BOX,
    defaults=CategoryDefaults((0.32, 0.32, 0.22), 0.6, (0.85, 0.55, 0.25)),
    build=build_box,
    hides=Relation.INSIDE,
    revealed_by=Skill.FLIP,
    place_hidden=_place_inside,
    inner_floor_m=lambda host: (host.size_m[0] - 2 * WALL_M, host.size_m[1] - 2 * WALL_M),
    headroom_m=lambda host: host.size_m[2] - 0.02,
    reveal=_turned_over,
    settings=("upside_down",),
)
