"""Table: a top on four legs, with an optional apron; things stand on it and hide under it.

Fixed to the world. Only a lowered camera near the table and facing what it hides sees
under it (the robot sits: the paper's "check bottom").
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from curiousbot import categories as cat
from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import Skill
from curiousbot.sim.objects.base import (
    BuildContext,
    SimObject,
    add_box,
    object_body,
    scaled_rgb,
    single_segment,
)
from curiousbot.sim.objects.kind import CategoryDefaults, ObjectKind, RevealMeasure, beneath, top_z
from curiousbot.sim.robot_model import FRONT_CAMERA

if TYPE_CHECKING:
    from curiousbot.sim.reveal_state import RevealConfig
    from curiousbot.sim.scene import PlacedObject
    from curiousbot.sim.world import SimWorld

TABLE_TOP_M = 0.04
LEG_M = 0.05


def build_table(ctx: BuildContext, obj: PlacedObject) -> SimObject:
    width, depth, height = obj.size_m
    body, _ = object_body(ctx, obj, obj.z_m)
    hx, hy = depth / 2.0, width / 2.0
    add_box(body, ctx, (hx, hy, TABLE_TOP_M / 2.0), (0.0, 0.0, height - TABLE_TOP_M / 2.0), obj.rgb)
    leg_h = (height - TABLE_TOP_M) / 2.0
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            add_box(
                body,
                ctx,
                (LEG_M / 2.0, LEG_M / 2.0, leg_h),
                (sx * (hx - LEG_M), sy * (hy - LEG_M), leg_h),
                obj.rgb,
            )
    skirt = min(obj.skirt_m, height - TABLE_TOP_M - 0.03)
    if skirt > 0.0:  # an apron all round: only a low camera sees beneath the table
        z = height - TABLE_TOP_M - skirt / 2.0
        rgb = scaled_rgb(obj.rgb, 0.85)
        for sign in (-1.0, 1.0):
            add_box(body, ctx, (0.01, hy, skirt / 2.0), (sign * (hx - 0.01), 0.0, z), rgb)
            add_box(body, ctx, (hx, 0.01, skirt / 2.0), (0.0, sign * (hy - 0.01), z), rgb)
    return single_segment(obj)


def _sitting_note(world: SimWorld, hidden: tuple[str, ...], config: RevealConfig) -> str:
    """Empty if the front camera is near and faces every object hidden under the table,
    else what is wrong: a low camera shows what is under a table only from close by."""
    camera = world.camera_pose(FRONT_CAMERA)
    axis = camera[:2, 2]
    heading = math.atan2(axis[1], axis[0])
    for name in hidden:
        offset = world.body_pose(name)[:2, 3] - camera[:2, 3]
        distance = float(np.linalg.norm(offset))
        if distance > config.sit_within_m:
            return f"camera {distance:.2f} m from {name!r} (> {config.sit_within_m} m)"
        bearing = abs(math.remainder(math.atan2(offset[1], offset[0]) - heading, math.tau))
        if bearing > config.sit_facing_rad:
            return f"camera turned {bearing:.2f} rad away from {name!r} (> {config.sit_facing_rad})"
    return ""


def _camera_below_top(
    world: SimWorld, host: str, hidden: tuple[str, ...], config: RevealConfig
) -> RevealMeasure:
    """How far the front camera is below the table top, and whether it is near and facing
    what the table hides."""
    below = top_z(world.scene.object(host)) - float(world.camera_pose(FRONT_CAMERA)[2, 3])
    return RevealMeasure(below, config.below_top_m, "m", _sitting_note(world, hidden, config))


KIND = ObjectKind(
    category=cat.TABLE,
    defaults=CategoryDefaults((1.0, 0.7, 0.72), 20.0, (0.62, 0.45, 0.30)),
    build=build_table,
    hides=Relation.UNDER,
    revealed_by=Skill.SIT,
    place_hidden=beneath,
    inner_floor_m=lambda host: (host.size_m[0] - 2 * LEG_M, host.size_m[1] - 2 * LEG_M),
    headroom_m=lambda host: host.size_m[2] - 0.06,
    top_z_m=top_z,
    reveal=_camera_below_top,
    furniture="fixed",
    settings=("skirt_m",),
)
