"""`sit`: walk to face a table from where its underside is in view, sit, look, stand.

A standing robot sees the floor under a table only where the table's apron lets it; a
sitting one sees under the apron, but only so deep: a ray from the low camera (height
`c`) to a point under the table passes below the apron's lower edge (height `a`) only if
the point lies no further than `(c - z) / (c - a)` times the distance to the near edge
(`z` the height of what must show). So the program does not know where the hidden thing
is; it plans views of the whole floor between the table's legs:

1. the table's geometry from its node: the oriented footprint, the top (highest points)
   and the apron's lower edge (the lowest points along the sides, away from the leg
   corners; none seen means no apron);
2. candidate views on all four sides, at several distances and offsets along the side,
   facing the table square or turned to the center of its inner floor; each *frames*
   the floor samples within the distance and bearing at which a camera shows them, and
   *covers* those of them it sees under the apron past no other object; a view whose
   robot footprint is not free (objects, walls, unseen space) is dropped;
3. the first view frames the whole inner floor where one can and covers `min_coverage`
   (whatever hides there is then near and in front of the camera, wherever it lies), and
   of those the best (coverage, then the walk there); then more views while one adds
   coverage or framing (offsets along the same side are reached sitting; another side
   means standing up and walking round);
4. walks to the first view standing and looks from there (the table's points from near
   fix its size and apron), plans again, sits, tells perception about the action
   (`notify_action`, so what shows gets the `under` relation), looks from every view,
   stands up. What each look framed and covered is measured from the camera pose of its
   frame, not from the plan: a walk that ended off the view (one that frames less than
   planned) is walked again, sitting, once.

The skill succeeds when its looks framed (nearly) the whole inner floor and covered at
least `min_coverage` of it.

It reads only the node's points, the other nodes, the voxel map and its own frames.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.graph.node import NodeId
from curiousbot.graph.skill import Skill
from curiousbot.robots.base import MotionResult, SE2Pose
from curiousbot.skills.approach_pose import SPEED_MPS, drive, travel_time_s, walk_lengths_m
from curiousbot.skills.approach_shape import Footprint, footprint_of
from curiousbot.skills.approach_space import Obstacle, RobotBody, Space, obstacles_of
from curiousbot.skills.base import FailureReason, SkillContext, SkillResult

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


class SitConfig(BaseModel):
    """Where to sit to look under a table. Distances in metres, angles in radians."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    body: RobotBody = RobotBody()
    see_within_m: float = Field(1.9, gt=0.0)  # camera to a floor point it should show
    facing_rad: float = Field(0.5, gt=0.0)  # ... at most this far off the optical axis
    show_height_m: float = Field(0.04, ge=0.0)  # this much of an object must show
    looks_per_view: int = Field(2, ge=1)
    steepest_rad: float = Field(0.9, gt=0.0)  # below the horizon the camera still sees
    top_thickness_m: float = Field(0.04, ge=0.0)  # underside of a top without an apron
    leg_zone_m: float = Field(0.15, ge=0.0)  # side points this near a corner are legs
    apron_spread: float = Field(0.4, gt=0.0, le=1.0)  # of a side's length, to be an apron
    inset_m: float = Field(0.08, ge=0.0)  # the floor between the legs starts this far in
    sample_m: float = Field(0.08, gt=0.0)  # spacing of the floor samples
    gaps_m: tuple[float, ...] = (0.5, 0.7, 0.9, 1.1, 1.3, 1.5)  # camera to the near edge
    offsets: tuple[float, ...] = (0.0, -0.5, 0.5, -1.0, 1.0)  # along the side, x half
    max_views: int = Field(3, ge=1)
    # best first views whose way there is planned (the best 12 all lay in a partition's
    # shadow in two_rooms, the reachable ones ranked lower)
    reach_checks: int = Field(48, ge=1)
    closer_m: tuple[float, ...] = (0.9, 1.3)  # camera to the table's edge for a closer look
    enough_coverage: float = Field(0.9, gt=0.0, le=1.0)
    min_gain: float = Field(0.1, ge=0.0)  # a further view must add this much coverage ...
    min_gain_round: float = Field(0.3, ge=0.0)  # ... this much from another side
    min_coverage: float = Field(0.3, ge=0.0)  # below this the skill reports failure
    # ... as it does when its looks framed less of the inner floor than this (the corners
    # of a table in an alcove lie out of the bearing of every free view: 92-94% framed)
    min_framed: float = Field(0.9, ge=0.0, le=1.0)
    whole_frame: float = Field(0.999, gt=0.0, le=1.0)  # a view framing this much frames all
    rewalk_m: float = Field(0.08, ge=0.0)  # a sitting camera this far off its view walks again
    min_points: int = Field(20, ge=3)
    margin_m: float = Field(0.08, ge=0.0)  # kept round the robot from other objects, walls


@dataclass(frozen=True)
class TableShape:
    """What the program knows of a table: its footprint, top and apron (world, m)."""

    footprint: Footprint
    top_m: float
    apron_bottom_m: float  # lowest edge of the apron (the top's underside without one)
    apron_seen: bool


@dataclass(frozen=True)
class View:
    """One place to look from: the base pose (world), the camera position and heading,
    the side (0..3), the floor samples it frames (near enough, within the bearing) and
    those of them it sees (under the apron, past other objects)."""

    base: SE2Pose
    camera_xy: FloatArray
    heading: float
    side: int
    gap_m: float
    sees: BoolArray = field(repr=False)
    offset: float = 0.0  # along the side, in half lengths (0: facing the center)
    frames: BoolArray | None = field(default=None, repr=False)  # None: as `sees`

    @property
    def coverage(self) -> float:
        return float(np.mean(self.sees)) if self.sees.size else 0.0

    @property
    def frame_mask(self) -> BoolArray:
        """The floor samples in the camera's reach and bearing."""
        return self.sees if self.frames is None else self.frames

    @property
    def framed(self) -> float:
        """Share of the floor samples in the camera's reach and bearing."""
        frames = self.frame_mask
        return float(np.mean(frames)) if frames.size else 0.0


@dataclass(frozen=True)
class SitPlan:
    shape: TableShape
    views: tuple[View, ...]
    coverage: float
    samples: int
    floor: FloatArray | None = field(default=None, repr=False)  # the samples (N x 2)
    occluders: tuple[Obstacle, ...] = ()


@dataclass(frozen=True)
class Look:
    """What one look framed and covered, measured from its frame's camera pose."""

    frames: BoolArray
    sees: BoolArray
    camera_xy: FloatArray
    heading: float


def table_shape(
    points: NDArray[np.floating],
    config: SitConfig,
    viewer_xy: FloatArray | None = None,
) -> TableShape | None:
    """The table's footprint, top height and apron from its points (None: too few)."""
    footprint = footprint_of(points)
    if footprint is None:
        return None
    if viewer_xy is not None:
        footprint = footprint.completed(viewer_xy, thin_ratio=0.3, max_depth_m=1.2)
    array = np.asarray(points, dtype=np.float64)
    top = footprint.z_max_m
    local = footprint.local(array[:, :2])
    half = np.asarray(footprint.half_m)
    edge = np.min(half - np.abs(local), axis=1)  # distance inside the nearest side
    # Along the side, distance to the nearer corner: the other coordinate's margin.
    near_side = np.argmin(half - np.abs(local), axis=1)
    other = 1 - near_side
    to_corner = half[other] - np.abs(local[np.arange(len(local)), other])
    side_points = (edge < 0.06) & (to_corner > config.leg_zone_m)
    low = (array[:, 2] > 0.03) & (array[:, 2] < top - config.top_thickness_m - 0.01)
    underside = top - config.top_thickness_m
    # An apron is a board along a side: its points spread along that side. A leg, a stray
    # point or a mask spilling past the edge makes a narrow cluster: not an apron.
    aprons = []
    for axis in (0, 1):
        for sign in (1.0, -1.0):
            on_side = side_points & low & (near_side == axis) & (np.sign(local[:, axis]) == sign)
            if np.count_nonzero(on_side) < 10:
                continue
            along = local[on_side, 1 - axis]
            length = 2.0 * (half[1 - axis] - config.leg_zone_m)
            bins = max(1, math.ceil(length / 0.05))
            filled, _ = np.histogram(along, bins=bins, range=(-length / 2, length / 2))
            if np.mean(filled > 0) >= config.apron_spread:
                aprons.append(array[on_side, 2])
    if aprons:
        bottom = float(np.quantile(np.concatenate(aprons), 0.03))
        return TableShape(footprint, top, bottom, True)
    return TableShape(footprint, top, underside, False)


def _slab(
    origin: FloatArray, targets: FloatArray, footprint: Footprint
) -> tuple[FloatArray, FloatArray]:
    """Entry and exit parameters (0 at `origin`, 1 at each target) of the segments
    origin -> targets through the rectangle; entry > exit means a miss."""
    o = footprint.local(origin)[0]
    d = footprint.local(targets) - o
    half = np.asarray(footprint.half_m)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-half - o) / d
        t2 = (half - o) / d
    lo = np.where(
        np.abs(d) < 1e-12, np.where(np.abs(o) <= half, -np.inf, np.inf), np.minimum(t1, t2)
    )
    hi = np.where(
        np.abs(d) < 1e-12, np.where(np.abs(o) <= half, np.inf, -np.inf), np.maximum(t1, t2)
    )
    return lo.max(axis=1), hi.min(axis=1)


def floor_samples(shape: TableShape, config: SitConfig) -> FloatArray:
    """Floor points (N x 2) on a grid between the table's legs."""
    fp = shape.footprint
    inner = [max(h - config.inset_m, 0.02) for h in fp.half_m]
    counts = [max(1, math.ceil(2.0 * h / config.sample_m)) for h in inner]
    u = (np.arange(counts[0]) + 0.5) / counts[0] * 2.0 * inner[0] - inner[0]
    v = (np.arange(counts[1]) + 0.5) / counts[1] * 2.0 * inner[1] - inner[1]
    local = np.stack(np.meshgrid(u, v, indexing="ij"), axis=-1).reshape(-1, 2)
    return np.asarray(fp.center + local @ fp.axes, dtype=np.float64)


def in_frame(
    camera_xy: FloatArray, heading: float, samples: FloatArray, config: SitConfig
) -> BoolArray:
    """Which floor samples lie within `see_within_m` of the camera and `facing_rad` of its
    heading: where a thing hidden there is near and in front of the camera."""
    offset = samples - camera_xy
    distance = np.linalg.norm(offset, axis=1)
    bearing = np.abs(
        np.remainder(np.arctan2(offset[:, 1], offset[:, 0]) - heading + math.pi, math.tau) - math.pi
    )
    return np.asarray((distance <= config.see_within_m) & (bearing <= config.facing_rad))


def visible(
    camera_xy: FloatArray,
    heading: float,
    camera_height_m: float,
    shape: TableShape,
    samples: FloatArray,
    occluders: list[Obstacle],
    config: SitConfig,
) -> BoolArray:
    """Which floor samples under the table a camera at `camera_xy` shows (see module
    docstring): in frame, not too steep below, below the apron, past no obstacle."""
    distance = np.linalg.norm(samples - camera_xy, axis=1)
    z = config.show_height_m
    steep = np.arctan2(camera_height_m - z, np.maximum(distance, 1e-6)) <= config.steepest_rad
    ok = in_frame(camera_xy, heading, samples, config) & steep
    entry, _ = _slab(camera_xy.reshape(1, 2), samples, shape.footprint)
    entry = np.clip(entry, 0.0, 1.0)
    ray_height = camera_height_m + (z - camera_height_m) * entry
    ok &= ray_height < shape.apron_bottom_m - 0.01
    for obstacle in occluders:
        if obstacle.footprint.z_min_m > camera_height_m:
            continue
        lo, hi = _slab(camera_xy.reshape(1, 2), samples, obstacle.footprint)
        ok &= ~((lo <= hi) & (lo <= 1.0) & (hi >= 0.0))
    return np.asarray(ok, dtype=bool)


def candidate_views(
    shape: TableShape,
    samples: FloatArray,
    space: Space,
    occluders: list[Obstacle],
    config: SitConfig,
    body: RobotBody,
) -> list[View]:
    """Every free view round the table (see module docstring)."""
    fp = shape.footprint
    sit_camera = body.camera_height_m - body.sit_drop_m
    views = []
    for side in range(4):
        axis = side % 2
        sign = 1.0 if side < 2 else -1.0
        normal = sign * fp.axes[axis]  # outward
        along = fp.axes[1 - axis]
        half_n, half_t = fp.half_m[axis], fp.half_m[1 - axis]
        square = math.atan2(-normal[1], -normal[0])
        for gap in config.gaps_m:
            for offset in config.offsets:
                camera = fp.center + normal * (half_n + gap) + along * (offset * half_t)
                to_center = fp.center - camera
                headings = [square]
                if offset != 0.0:  # turned to the inner floor's center, or square
                    headings.append(math.atan2(to_center[1], to_center[0]))
                for heading in headings:
                    ahead = np.array([math.cos(heading), math.sin(heading)])
                    base_xy = camera - ahead * body.camera_ahead_m
                    base = SE2Pose(float(base_xy[0]), float(base_xy[1]), heading)
                    report = space.check(
                        body.footprint(base, config.margin_m), z_range_m=(0.1, 0.6)
                    )
                    if report.blocked > 0.005 or report.unknown > 0.3:
                        continue
                    frames = in_frame(camera, heading, samples, config)
                    sees = visible(camera, heading, sit_camera, shape, samples, occluders, config)
                    views.append(View(base, camera, heading, side, gap, sees, offset, frames))
    return views


def choose_views(
    views: list[View],
    here: SE2Pose,
    config: SitConfig,
    walk_m: Callable[[Sequence[SE2Pose]], list[float | None]] | None = None,
) -> list[View]:
    """The best view (one that frames the whole inner floor where there is one; then
    coverage, the walk, facing the center unless off it sees more), then views that add
    coverage and framing (added up, while either falls short): along the same side
    (reached sitting) by `min_gain`, round the table (stand up, walk, sit again: about
    15 s) by `min_gain_round`. With `walk_m` (the navigator's path lengths from where the
    robot is, None where it finds no way), every view is one the navigator reaches, and
    the first view's walk is its path."""
    if not views:
        return []

    def first_score(view: View, walk_s: float | None = None) -> tuple[bool, float]:
        walk = travel_time_s(here, [view.base]) if walk_s is None else walk_s
        # Framing the whole floor first, unless the apron then lets too little show.
        whole = view.framed >= config.whole_frame and view.coverage >= config.min_coverage
        return whole, view.coverage - 0.01 * walk - 0.15 * abs(view.offset)

    ranked = sorted(views, key=first_score, reverse=True)
    refused: set[int] = set()
    if walk_m is None:
        chosen = [ranked[0]]
    else:
        chosen = []
        for start in range(0, min(len(ranked), config.reach_checks), 4):
            chunk = ranked[start : start + 4]
            lengths = walk_m([view.base for view in chunk])
            scored = [
                (first_score(view, length / SPEED_MPS + 0.5), view)
                for view, length in zip(chunk, lengths, strict=True)
                if length is not None
            ]
            refused.update(
                id(view) for view, length in zip(chunk, lengths, strict=True) if length is None
            )
            if scored:
                chosen = [max(scored, key=lambda item: item[0])[1]]
                break
        if not chosen:
            return []
    seen = chosen[0].sees.copy()
    framed = chosen[0].frame_mask.copy()

    def wanting(seen: BoolArray, framed: BoolArray) -> bool:
        return bool(np.mean(seen) < config.enough_coverage or np.mean(framed) < config.min_framed)

    while len(chosen) < config.max_views and wanting(seen, framed):
        last = chosen[-1]

        def gain(
            view: View, last: View = last, seen: BoolArray = seen, framed: BoolArray = framed
        ) -> float:
            # What it adds to the floor seen, and to the floor framed: the ends of a long
            # table are out of one view's reach (a low bench: 62% framed from its middle).
            added = float(np.mean(view.sees & ~seen))
            added += float(np.mean(view.frame_mask & ~framed))
            if view.side != last.side:
                added -= config.min_gain_round - config.min_gain
            return added - 0.01 * travel_time_s(last.base, [view.base])

        ranked = sorted((v for v in views if id(v) not in refused), key=gain, reverse=True)
        best = None
        for view in ranked[:8]:
            # Same side too: a view the navigator cannot reach is not reached sitting either
            # (two_rooms: a second view beside the blanket).
            if walk_m is None or walk_m([view.base])[0] is not None:
                best = view
                break
            refused.add(id(view))
        if best is None or gain(best) < config.min_gain:
            break
        chosen.append(best)
        seen |= best.sees
        framed |= best.frame_mask
    return chosen


class SitProgram:
    """Sits down facing a table to look under it (see module docstring)."""

    skill = Skill.SIT

    def __init__(self, config: SitConfig | None = None) -> None:
        self.config = config or SitConfig()

    def plan(self, context: SkillContext, node_id: NodeId, body: RobotBody) -> SitPlan | None:
        """Views of the floor under the table, from the node as the graph has it now."""
        cfg = self.config
        if node_id not in context.graph:
            return None
        node = context.graph.node(node_id)
        if len(node.points) < cfg.min_points:
            return None
        here = context.base_pose_world()
        viewer = np.array([here.x, here.y]) + body.camera_ahead_m * np.array(
            [math.cos(here.yaw), math.sin(here.yaw)]
        )
        shape = table_shape(node.points, cfg, viewer)
        if shape is None:
            return None
        obstacles = [
            o
            for o in obstacles_of(context.graph, ignore=(node_id,), viewer_xy=viewer)
            if shape.footprint.distance_to(o.footprint.center)[0] > 0.0  # not under it
        ]
        space = Space(obstacles, context.space_map)
        samples = floor_samples(shape, cfg)

        def walk_m(goals: Sequence[SE2Pose]) -> list[float | None]:
            return walk_lengths_m(context, goals)

        views = choose_views(
            candidate_views(shape, samples, space, obstacles, cfg, body), here, cfg, walk_m
        )
        seen = np.zeros(len(samples), dtype=bool)
        for view in views:
            seen |= view.sees
        coverage = float(np.mean(seen)) if len(samples) else 0.0
        return SitPlan(shape, tuple(views), coverage, len(samples), samples, tuple(obstacles))

    def run(self, context: SkillContext, node_id: NodeId) -> SkillResult:
        cfg = self.config
        elapsed = 0.0

        def failed(reason: FailureReason, message: str, **extra: object) -> SkillResult:
            log.info("sit at %r failed: %s", node_id, message)
            return SkillResult.failed(
                Skill.SIT, node_id, reason, message, duration_s=elapsed, **extra
            )

        body = cfg.body
        plan = self.plan(context, node_id, body)
        if plan is None:
            return failed(FailureReason.TARGET_LOST, self._lost_message(context, node_id))
        if not plan.views:
            # Seen from afar, the floor round the table is mostly unseen (its own shadow,
            # a wall's): walk up to where the navigator can take the robot, look, plan again.
            closer = self._closer_look(context, plan.shape, node_id)
            if closer is not None:
                elapsed += closer.duration_s
                again = self.plan(context, node_id, body)
                plan = again if again is not None else plan
        if not plan.views:
            return failed(FailureReason.UNREACHABLE, "no free place to sit facing the table")
        log.info(
            "sit at %r: %d view(s), coverage %.2f, top %.2f m, apron to %.2f m",
            node_id,
            len(plan.views),
            plan.coverage,
            plan.shape.top_m,
            plan.shape.apron_bottom_m,
        )
        # 1. Walk to the first view standing and look from near; plan again from there.
        motion = self._walk(context, plan.views[0].base, plan.shape.footprint, node_id)
        elapsed += motion.duration_s
        if not motion.success and motion.position_error_m > 0.2:
            return failed(FailureReason.UNREACHABLE, f"cannot reach the table: {motion.message}")
        frame = context.look()
        body = body.with_camera_from(frame, context.robot.odometry())
        refined = self.plan(context, node_id, body)
        if refined is None:
            return failed(FailureReason.TARGET_LOST, "the table was not seen from near")
        if refined.views:
            plan = refined
        # 2. Sit, look from every view, stand.
        first = plan.views[0]
        here = context.base_pose_world()
        off_yaw = abs(math.remainder(first.base.yaw - here.yaw, math.tau))
        if math.hypot(first.base.x - here.x, first.base.y - here.y) > 0.05 or off_yaw > 0.05:
            elapsed += self._walk(context, first.base, plan.shape.footprint, node_id).duration_s
        sat = context.robot.sit()
        elapsed += sat.duration_s
        if not sat.success:
            elapsed += context.robot.stand().duration_s
            return failed(FailureReason.BLOCKED, f"could not sit: {sat.message}")
        if context.notify_action is not None and node_id in context.graph:
            context.notify_action(Skill.SIT, node_id)
        looks = 0
        seen = np.zeros(plan.samples, dtype=bool)
        framed = np.zeros(plan.samples, dtype=bool)
        previous = first
        rewalked = False
        for view in plan.views:
            if view is not first:
                if view.side != previous.side:  # round the table: stand up and walk
                    elapsed += context.robot.stand().duration_s
                    walk = self._walk(context, view.base, plan.shape.footprint, node_id)
                    elapsed += walk.duration_s
                    elapsed += context.robot.sit().duration_s
                    if not walk.success and walk.position_error_m > 0.2:
                        continue
                else:
                    elapsed += self._walk(
                        context, view.base, plan.shape.footprint, node_id
                    ).duration_s
            look = self._look(context, plan, cfg.looks_per_view)
            off_m = float(np.linalg.norm(look.camera_xy - view.camera_xy))
            if not rewalked and off_m > cfg.rewalk_m and look.frames.mean() < view.framed - 0.02:
                # The walk ended off the view: walk (sitting) by what the camera is off.
                rewalked = True
                log.info("sit at %r: camera %.2f m off its view; walking again", node_id, off_m)
                elapsed += self._walk(
                    context, self._corrected(context, view, look), plan.shape.footprint, node_id
                ).duration_s
                second = self._look(context, plan, cfg.looks_per_view)
                look = Look(
                    look.frames | second.frames,
                    look.sees | second.sees,
                    second.camera_xy,
                    second.heading,
                )
            looks += 1
            seen |= look.sees
            framed |= look.frames
            previous = view
        stood = context.robot.stand()
        elapsed += stood.duration_s
        coverage = float(np.mean(seen)) if seen.size else 0.0
        framed_share = float(np.mean(framed)) if framed.size else 0.0
        measures = {
            "coverage": round(coverage, 3),
            "framed": round(framed_share, 3),
            "views": float(looks),
            "camera_gap_m": round(first.gap_m, 3),
            "top_m": round(plan.shape.top_m, 3),
            "apron_bottom_m": round(plan.shape.apron_bottom_m, 3),
        }
        if framed_share < cfg.min_framed:
            return failed(
                FailureReason.UNREACHABLE,
                f"sat and looked, but only {framed_share:.0%} of the floor under the table was"
                f" within {cfg.see_within_m} m and {cfg.facing_rad} rad of the camera",
                measures=measures,
            )
        if coverage < cfg.min_coverage:
            return failed(
                FailureReason.UNREACHABLE,
                f"sat and looked, but the views cover {coverage:.0%} of the floor under the"
                f" table (apron down to {plan.shape.apron_bottom_m:.2f} m)",
                measures=measures,
            )
        return SkillResult(
            Skill.SIT,
            node_id,
            True,
            message=f"looked under the table from {looks} view(s), {coverage:.0%} covered",
            duration_s=elapsed,
            attempts=1,
            measures=measures,
        )

    def _look(self, context: SkillContext, plan: SitPlan, frames: int) -> Look:
        """Look `frames` times (a small object seen low down is a sliver of pixels: a
        second frame is a second chance for it) and measure the floor samples the last
        frame's camera framed and saw."""
        frame = context.look()
        for _ in range(frames - 1):
            frame = context.look()
        world_T_camera = context.to_world(frame.world_T_camera_odom)
        camera_xy = np.asarray(world_T_camera[:2, 3], dtype=np.float64)
        axis = world_T_camera[:3, 2]  # OpenCV: z is the optical axis
        heading = math.atan2(float(axis[1]), float(axis[0]))
        samples = plan.floor if plan.floor is not None else np.zeros((0, 2))
        height = float(world_T_camera[2, 3])
        frames_mask = in_frame(camera_xy, heading, samples, self.config)
        sees = visible(
            camera_xy, heading, height, plan.shape, samples, list(plan.occluders), self.config
        )
        return Look(frames_mask, sees, camera_xy, heading)

    def _corrected(self, context: SkillContext, view: View, look: Look) -> SE2Pose:
        """The base pose that brings the camera from where `look` measured it to the
        view's: the base moved by the camera's error, turned by the heading's."""
        here = context.base_pose_world()
        turn = math.remainder(view.heading - look.heading, math.tau)
        c, s = math.cos(turn), math.sin(turn)
        # Turning about the base moves the camera with it: keep its offset from the base.
        offset = look.camera_xy - np.array([here.x, here.y])
        turned = np.array([c * offset[0] - s * offset[1], s * offset[0] + c * offset[1]])
        base_xy = view.camera_xy - turned
        return SE2Pose(float(base_xy[0]), float(base_xy[1]), here.yaw + turn)

    def _closer_look(
        self, context: SkillContext, shape: TableShape, node_id: NodeId
    ) -> MotionResult | None:
        """Walk to the nearest place facing the table from `closer_m` that the navigator
        reaches and whose floor is not taken (objects, walls), and look from there; None
        when there is none (the robot has not moved)."""
        cfg = self.config
        body = cfg.body
        here = context.base_pose_world()
        fp = shape.footprint
        obstacles = obstacles_of(context.graph, ignore=(node_id,))
        space = Space(obstacles, context.space_map)
        poses = []
        for distance in cfg.closer_m:
            for bearing in np.arange(0.0, math.tau, math.pi / 8):
                ray = np.array([math.cos(bearing), math.sin(bearing)])
                camera = fp.center + ray * (fp.half_along(ray) + distance)
                base_xy = camera + ray * body.camera_ahead_m
                base = SE2Pose(float(base_xy[0]), float(base_xy[1]), float(bearing + math.pi))
                report = space.check(body.footprint(base, cfg.margin_m), z_range_m=(0.1, 0.6))
                if report.blocked <= 0.005:
                    poses.append(base)
        poses.sort(key=lambda p: math.hypot(p.x - here.x, p.y - here.y))
        for start in range(0, min(len(poses), cfg.reach_checks), 4):
            chunk = poses[start : start + 4]
            lengths = walk_lengths_m(context, chunk)
            reachable = [p for p, length in zip(chunk, lengths, strict=True) if length is not None]
            if not reachable:
                continue
            log.info("sit at %r: no view yet; a closer look first", node_id)
            motion = self._walk(context, reachable[0], fp, node_id)
            context.look()
            return motion
        return None

    def _walk(
        self, context: SkillContext, goal: SE2Pose, table: Footprint, node_id: NodeId
    ) -> MotionResult:
        return drive(context, [goal])

    def _lost_message(self, context: SkillContext, node_id: NodeId) -> str:
        if node_id not in context.graph:
            return f"no node {node_id!r} in the graph"
        count = len(context.graph.node(node_id).points)
        return f"node {node_id!r} has {count} points (need {self.config.min_points})"
