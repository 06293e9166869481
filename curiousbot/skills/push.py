"""`push`: come to a chair's or a carton's side and push it sideways, out of the way.

What hides behind an object is behind it *as seen from where the robot looked at it*, so
the push goes across that line of sight. Two ways to push, both base motions (the base is
what has the strength):

- `sweep` (the paper's: walk to the object's side, arm out, move sideways): the robot
  stands in front of the object, on the side it looked from, offset so that its closed
  gripper, reaching forward and down, lies in the slot beside the object's trailing face
  at mid-depth; then the base walks sideways and the gripper carries the object along.
  The robot needs room only in front of the object (space it has seen) and a hand's
  width beside it;
- `base`: the robot stands behind the trailing face, facing the push, and drives through
  it (the body front meets the face, then carries it `push_m` on). It needs a robot's
  length of floor beside the object, but pushes low objects (under the gripper's reach)
  and ones too deep for the arm to reach their middle.

Candidate directions are the object's four face normals and a fan round straight across
the line of sight. Each (mode, direction) is scored (`PushScore`) by how far the object would slide
across the line of sight into free floor (the graph's other objects and the voxel map:
walls, space beyond the room and unseen space stop it; shoving a chair or a carton on the
way counts against it), whether the robot's floor along its motion is free, seen and
reachable, and the walk there. Then the program walks there, looks from near (points from
afar show only the front; the near view fixes the object's depth and face), re-aims,
pushes, lets go, backs off and turns to face both where the object went and the floor it
uncovered, so that the next look shows what was behind. With `notify_action` it makes
that look itself (the graph then updates the node in place), checks that the node moved
and pushes once more if it did not.

The program reads only the node's points, the voxel map and its own motions; what it
reports (`pushed_m` from the base's travel in contact, `moved_m` from the node's
footprint before and after) is its own view, never ground truth.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.graph.node import NodeId
from curiousbot.graph.skill import Skill
from curiousbot.mapping.labels import VoxelLabel
from curiousbot.robots.base import Frame, Matrix4, MotionResult, SE2Pose
from curiousbot.skills.approach_pose import (
    SPEED_MPS,
    drive,
    pose_facing,
    travel_time_s,
    walk_lengths_m,
)
from curiousbot.skills.approach_shape import Footprint, footprint_of
from curiousbot.skills.approach_space import (
    FreeRun,
    Obstacle,
    RobotBody,
    Space,
    SpaceReport,
    obstacles_of,
)
from curiousbot.skills.base import FailureReason, SkillContext, SkillResult, SpaceQuery

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]
Mode = Literal["sweep", "base"]


class PushScore(BaseModel):
    """How `plan_push` weighs a candidate (lower is better): the payoff is the distance
    the object slides across the line of sight; the rest are costs."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    effect: float = 8.0  # per metre across the line of sight (up to push_m): the payoff
    shove: float = 6.0  # per metre of the push spent shoving a chair or carton on the way
    # ... and per metre pushed against an object of the target's own label (two cartons
    # pressed together become one node to perception, and the other's hiding place with
    # it) or an obstruction still to explore (shoved, it hides its place, blocks its push)
    same_label: float = 30.0
    # per metre the push brings the object nearer an obstruction still to explore, within
    # `stand_room_m` of it: where the robot will stand to open, flip or lift that one (a
    # chair pushed into the cabinet's stand left no place to open it from)
    approach: float = 6.0
    off_sight: float = 2.0  # times (1 - share of the push across the line of sight)
    corner: float = 6.0  # per radian off square to a face (beyond 0.1 rad): it turns
    too_short: float = 10.0  # across the line of sight less than min_push_m
    blocked: float = 20.0  # times the largest share of the robot's floor taken
    blocked_max: float = 0.005  # ... beyond which the candidate is out
    infeasible: float = 100.0
    unknown: float = 3.0  # times the share of the robot's standing floor never seen free
    arm_offset: float = 0.5  # per metre the arm reaches out to the side
    shallow: float = 10.0  # per metre the hand falls short of the trailing face's middle
    unseen_slot: float = 6.0  # times the share of the hand's slot short of slot_seen_min
    beyond: float = 2.0  # per metre the base push stands beyond the object (walk round)
    base_mode: float = 1.5  # prefer the sweep when both work: it stays in seen space
    unreachable: float = 50.0  # no way there through seen-free floor
    walk_per_s: float = 0.1  # per second of walking there


class PushConfig(BaseModel):
    """How far and how to push. Distances in metres along the push direction."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    body: RobotBody = RobotBody()
    push_m: float = Field(0.6, gt=0.0)  # how far the object should slide
    min_push_m: float = Field(0.3, gt=0.0)  # less does not clear the view
    clean_push_m: float = Field(0.4, gt=0.0)  # enough free floor: push no further
    short_push_m: float = Field(0.35, gt=0.0)  # stopping short of what is in the way
    # kept from an object of the target's label or an obstruction still to explore: the
    # footprints of objects seen from one side are 0.1 m off, and touching costs dearly
    kin_clearance_m: float = Field(0.2, ge=0.0)
    # ... and the share of a slice of the object's way that may overlap one of them: any
    # (a push that only clips a corner still shoves it; free floor allows a quarter)
    kin_overlap_max: float = Field(0.0, ge=0.0, le=1.0)
    stand_room_m: float = Field(1.0, ge=0.0)  # the room kept before an obstruction to explore
    clearance_m: float = Field(0.1, ge=0.0)  # kept from whatever the object would meet
    margin_m: float = Field(0.08, ge=0.0)  # kept round the robot from other objects, walls
    tight_margin_m: float = Field(0.04, ge=0.0)  # ... when no push fits with that margin
    # sweep: the gripper beside the trailing face, the body front short of the near face
    slot_gap_m: float = Field(0.08, gt=0.0)  # gripper center to the trailing face
    slot_retry_m: float = Field(0.05, gt=0.0)  # further out after the hand met the object
    slot_tries: int = Field(2, ge=1)
    slot_seen_min: float = Field(0.5, ge=0.0, le=1.0)  # of the slot seen free to go in
    # of the arm's way from the body front to the slot that may be a measured surface (a
    # wall between them), the rest seen free or unseen
    arm_walled_max: float = Field(0.3, ge=0.0, le=1.0)
    side_entry_m: float = Field(0.25, gt=0.0)  # over a tall object: enter from this far back
    approach_m: float = Field(0.3, ge=0.0)  # the navigator stops this far short of the start
    # The hand's floor in the slot: half its thickness along the push (the palm's narrow
    # side faces the object), half its width across, each with a margin.
    hand_half_m: tuple[float, float] = (0.05, 0.11)
    front_gap_m: float = Field(0.06, gt=0.0)  # body front to the object's near face
    reach_m: float = Field(0.92, gt=0.0)  # farthest gripper from the base center
    arm_offsets_m: tuple[float, ...] = (0.0, 0.15, 0.3, 0.45)  # gripper to the side
    min_sweep_top_m: float = Field(0.2, gt=0.0)  # lower objects: the base pushes
    max_pre_height_m: float = Field(0.7, gt=0.0)  # the arm reaches over the slot up to here
    # base: the body front meets the face
    look_gap_m: float = Field(0.65, gt=0.0)  # body front to the face while looking
    back_off_m: float = Field(0.35, ge=0.0)
    # where it backs off to, the loop's look turns the body to the object and this far
    # either way (its look_step_rad, and a margin)
    look_turn_rad: float = Field(0.35, ge=0.0)
    turn_margin_m: float = Field(0.06, ge=0.0)  # kept round the turning body
    # other spots tried when the body cannot turn there: (further back, to the side) m
    turn_room_offsets_m: tuple[tuple[float, float], ...] = tuple(
        sorted(
            ((b, a) for b in (0.0, 0.2, 0.4) for a in (0.0, 0.25, -0.25, 0.5, -0.5)),
            key=lambda offset: math.hypot(*offset),
        )
    )
    fan_rad: float = Field(0.8, ge=0.0)  # directions tried off straight across ...
    fan_step_rad: float = Field(0.2, gt=0.0)  # ... in these steps
    routed_candidates: int = Field(10, ge=1)  # best candidates whose way there is planned
    behind_m: float = Field(0.35, gt=0.0)  # how far behind the object to look afterwards
    min_points: int = Field(20, ge=3)
    moved_min_m: float = Field(0.2, ge=0.0)  # the node must have moved this far ...
    vacated_min: float = Field(0.15, ge=0.0)  # ... or this much of its old place seen free
    attempts: int = Field(2, ge=1)
    stroke_slack_s: float = Field(3.0, gt=0.0)
    score: PushScore = PushScore()


@dataclass(frozen=True)
class PushPlan:
    """A chosen push: `mode`, unit `direction`, how far (`push_m`), where the base starts
    (`start`, world frame) and the score it won by (lower is better)."""

    mode: Mode
    direction: FloatArray
    push_m: float
    start: SE2Pose
    score: float
    clear_m: float  # free floor ahead of the object along `direction`
    lateral: float  # share of the push across the line of sight
    blocked: float  # largest share of the robot's floor taken on the way (objects, walls)
    arm_offset_m: float = 0.0  # sweep: the base this far further along than the gripper


def _perp(vector: FloatArray) -> FloatArray:
    return np.array([-vector[1], vector[0]])


def _rotated(vector: FloatArray, angle: float) -> FloatArray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]])


def _unit(vector: FloatArray) -> FloatArray:
    return vector / max(float(np.linalg.norm(vector)), 1e-9)


def sweep_heading(direction: FloatArray, sight: FloatArray) -> FloatArray:
    """The robot's heading for a sideways sweep along `direction`: across it, towards the
    object from the side the robot looked from."""
    heading = _perp(direction)
    return heading if float(heading @ sight) >= 0.0 else -heading


def contact_height_m(top_m: float) -> float:
    """Where the gripper presses on an object `top_m` tall: below its middle, within the
    arm's comfortable reach."""
    return float(np.clip(0.45 * top_m, 0.15, 0.4))


def sweep_geometry(
    footprint: Footprint,
    direction: FloatArray,
    sight: FloatArray,
    config: PushConfig,
    offset_m: float = 0.0,
) -> tuple[SE2Pose, FloatArray]:
    """Base pose and gripper position (x, y) that start a sweep along `direction`; with
    `offset_m` the base stands that far further along the push than the gripper (the arm
    reaches out to the side), so that the body keeps off a wall or an object beyond the
    trailing face."""
    heading = sweep_heading(direction, sight)
    half_p = footprint.half_along(direction)
    half_h = footprint.half_along(heading)
    body = config.body
    reach = math.sqrt(max(config.reach_m**2 - offset_m**2, 0.0))
    ahead = min(body.front_m + config.front_gap_m + half_h, reach)
    depth = ahead - body.front_m - config.front_gap_m - half_h  # <= 0: short of the middle
    gripper = footprint.center - direction * (half_p + config.slot_gap_m) + heading * depth
    base_xy = gripper - heading * ahead + direction * offset_m
    base = SE2Pose(float(base_xy[0]), float(base_xy[1]), math.atan2(heading[1], heading[0]))
    return base, gripper


def sweep_depth(
    footprint: Footprint,
    direction: FloatArray,
    sight: FloatArray,
    config: PushConfig,
    offset_m: float = 0.0,
) -> float:
    """How far past the middle of the trailing face the hand reaches (m; negative: it
    presses short of the middle, the arm cannot reach further)."""
    heading = sweep_heading(direction, sight)
    body = config.body
    reach = math.sqrt(max(config.reach_m**2 - offset_m**2, 0.0))
    wanted = body.front_m + config.front_gap_m + footprint.half_along(heading)
    return min(wanted, reach) - wanted


def candidate_directions(
    footprint: Footprint, sight: FloatArray, config: PushConfig
) -> list[FloatArray]:
    """Push directions to weigh: the four face normals (a face pushed square slides
    without turning), and across the line of sight `sight` both ways, turned by up to
    `fan_rad` in `fan_step_rad` steps (when straight across is blocked)."""
    out: list[FloatArray] = [np.array(n) for n in np.vstack([footprint.axes, -footprint.axes])]
    steps = round(config.fan_rad / config.fan_step_rad)
    for sign in (1.0, -1.0):
        sideways = sign * _perp(sight)
        for k in range(-steps, steps + 1):
            out.append(_rotated(sideways, k * config.fan_step_rad))
    return out


def corner_angle(footprint: Footprint, direction: FloatArray) -> float:
    """How far `direction` is off the nearest face normal (rad): pushed that far off
    square, the hand or the body meets a corner and the object turns instead of sliding."""
    _, angle = footprint.face_normal_near(direction)
    return angle


def _sweep_blocked(
    space: Space,
    body: RobotBody,
    start: SE2Pose,
    motion: FloatArray,
    length_m: float,
    margin_m: float,
) -> float:
    """The largest share of the robot's floor taken by objects or walls (not the target,
    which `space` leaves out) as it moves `length_m` along `motion` from `start`."""
    worst = 0.0
    steps = max(1, math.ceil(length_m / 0.15))
    for i in range(steps + 1):
        t = length_m * i / steps
        pose = SE2Pose(start.x + motion[0] * t, start.y + motion[1] * t, start.yaw)
        report = space.check(body.footprint(pose, margin_m), z_range_m=(0.1, 0.5), levels=2)
        worst = max(worst, report.blocked)
    return worst


def _arm_walled(
    space: Space, footprint: Footprint, start: SE2Pose, gripper: FloatArray, config: PushConfig
) -> float:
    """The share of the arm's way from the body front to the slot, at arm height and off
    the object, that the voxel map has as a measured surface or beyond the room: over a
    partition the slot is out of reach whatever the floor plan says (two_rooms seed 0: a
    stance east of the partition for a chair west of it, and the base ran into the wall)."""
    if space.space_map is None:
        return 0.0
    c, s = math.cos(start.yaw), math.sin(start.yaw)
    front = np.array([start.x, start.y]) + config.body.front_m * np.array([c, s])
    length = float(np.linalg.norm(gripper - front))
    t = np.linspace(0.0, 1.0, max(2, math.ceil(length / 0.05) + 1))
    xy = front + np.outer(t, gripper - front)
    off = footprint.distance_to(xy) > 0.05
    if not off.any():
        return 0.0
    points = np.concatenate(
        [np.column_stack([xy[off], np.full(int(off.sum()), z)]) for z in (0.35, 0.5)]
    )
    labels = np.asarray(space.space_map.labels_at(points))
    return float(np.mean((labels == VoxelLabel.UNKNOWN) | (labels == VoxelLabel.OUTSIDE)))


def slot_space(
    space: Space, gripper: FloatArray, direction: FloatArray, height_m: float, config: PushConfig
) -> SpaceReport:
    """What the floor in the hand's slot is, from the floor up to the contact height."""
    hand = Footprint(
        (float(gripper[0]), float(gripper[1])),
        math.atan2(direction[1], direction[0]),
        config.hand_half_m,
        0.0,
        0.0,
    )
    return space.check(hand, z_range_m=(0.1, max(0.15, height_m)), levels=2)


def _sweep_option(
    footprint: Footprint,
    direction: FloatArray,
    sight: FloatArray,
    push_m: float,
    space: Space,
    config: PushConfig,
) -> tuple[SE2Pose, float, float, float]:
    """The sweep along `direction`: start pose, the share of the robot's or the hand's
    floor that is taken (objects, walls, a slot not seen free), the extra cost, and the
    arm's offset to the side (the smallest that fits: the arm reaches furthest)."""
    body, weights = config.body, config.score
    height = contact_height_m(footprint.z_max_m)
    options = []
    for offset in config.arm_offsets_m:
        start, gripper = sweep_geometry(footprint, direction, sight, config, offset)
        stand = space.check(body.footprint(start, config.margin_m), z_range_m=(0.1, 0.6))
        sweep = _sweep_blocked(
            space, body, start, direction, config.slot_gap_m + push_m, config.margin_m
        )
        slot = slot_space(space, gripper, direction, height, config)
        # The hand goes down into the slot: it must be seen free, not just not known to
        # be taken (a narrow gap between two cartons is mostly unseen). A slot not seen
        # yet may show from the start pose: it costs, and is checked there.
        seen_free = slot.free if space.space_map is not None else 1.0 - slot.blocked
        walled = _arm_walled(space, footprint, start, gripper, config) > config.arm_walled_max
        blocked = max(stand.blocked, sweep, slot.blocked, 1.0 if walled else 0.0)
        # A hand short of the face's middle pushes off center: the object turns.
        shallow = max(0.0, -sweep_depth(footprint, direction, sight, config, offset))
        extra = (
            weights.unknown * stand.unknown
            + weights.arm_offset * offset
            + weights.shallow * shallow
            + weights.unseen_slot * max(0.0, config.slot_seen_min - seen_free)
        )
        options.append((blocked > weights.blocked_max, blocked, extra, start, offset))
        if blocked <= weights.blocked_max:
            break
    _, blocked, extra, start, offset = min(options, key=lambda o: (o[0], o[1] + 0.1 * o[2]))
    return start, blocked, extra, offset


def _base_option(
    footprint: Footprint,
    direction: FloatArray,
    sight: FloatArray,
    push_m: float,
    space: Space,
    config: PushConfig,
) -> tuple[SE2Pose, float, float]:
    """The base push along `direction`: the pose the robot looks from before it drives
    through, the share of its floor taken on the way, the extra cost."""
    body, weights = config.body, config.score
    front = body.front_against(footprint.z_max_m)
    half = footprint.half_along(direction)
    look = pose_facing(footprint.center, direction, half + config.look_gap_m, front)
    stand = space.check(body.footprint(look, config.margin_m), z_range_m=(0.1, 0.6))
    sweep = _sweep_blocked(
        space, body, look, direction, config.look_gap_m + push_m, config.margin_m
    )
    # Standing beyond the object (as seen from the viewer) means walking round it and
    # through the space it hides.
    beyond = float((np.array([look.x, look.y]) - footprint.center) @ sight)
    extra = weights.unknown * stand.unknown + weights.beyond * max(0.0, beyond)
    return look, max(stand.blocked, sweep), extra + weights.base_mode


def _push_lengths(
    footprint: Footprint,
    sight: FloatArray,
    space: Space,
    kin_space: Space | None,
    config: PushConfig,
    z_range: tuple[float, float],
) -> list[tuple[FloatArray, float, float, float, FreeRun]]:
    """For each candidate direction, how far to push: into free floor only when that is
    `clean_push_m`; else shoving what is in the way up to walls and fixed furniture, and
    also, where the free floor still allows `short_push_m` with `tight_margin_m` kept, a
    push that stops short of what is in the way. Each with the metres shoved, the metres
    pushed against `kin_space`'s objects and the free run."""
    out = []
    reach = config.push_m + config.clearance_m
    for direction in candidate_directions(footprint, sight, config):
        run = space.free_run(footprint, direction, reach, z_range_m=z_range)
        clean = max(0.0, min(config.push_m, run.clear_m - config.clearance_m))
        # The free run lets a slice be a quarter taken (noise at the edges of the map);
        # the objects to keep off count from the first touch: clipping a chair's corner
        # with a carton still shoves the chair (push_boxes seed 4).
        kin_clear = math.inf
        if kin_space is not None:
            kin_run = kin_space.free_run(
                footprint,
                direction,
                reach + config.kin_clearance_m,
                z_range_m=z_range,
                tolerance=config.kin_overlap_max,
            )
            kin_clear = max(0.0, kin_run.clear_m - config.kin_clearance_m)
        if clean >= config.clean_push_m:  # into free floor only
            out.append((direction, clean, 0.0, max(0.0, clean - kin_clear), run))
            continue
        push = max(clean, min(config.push_m, run.to_fixed_m - config.clearance_m))
        out.append((direction, push, push - clean, max(0.0, push - kin_clear), run))
        short = min(config.push_m, run.clear_m - config.tight_margin_m)
        if push > clean and short >= config.short_push_m:
            out.append((direction, short, 0.0, max(0.0, short - kin_clear), run))
    return out


def _gap_m(a: Footprint, center_xy: NDArray[np.float64], b: Footprint) -> float:
    """Clearance between footprint `a` moved to `center_xy` and `b`, along the line
    between their centers (support functions: exact for boxes side by side)."""
    between = b.center - center_xy
    distance = float(np.linalg.norm(between))
    if distance < 1e-9:
        return 0.0
    return distance - a.half_along(between) - b.half_along(between)


def _approach_loss(
    footprint: Footprint,
    direction: NDArray[np.float64],
    push_m: float,
    pending: list[Obstacle],
    config: PushConfig,
) -> float:
    """How much nearer (m) the push brings the object to the obstructions still to
    explore, counted only within `stand_room_m` of each (the floor the robot will need)."""
    after = footprint.center + push_m * np.asarray(direction, dtype=np.float64)
    loss = 0.0
    for obstacle in pending:
        before_m = min(_gap_m(footprint, footprint.center, obstacle.footprint), config.stand_room_m)
        after_m = _gap_m(footprint, after, obstacle.footprint)
        loss += max(0.0, before_m - max(after_m, 0.0))
    return loss


def plan_push(
    footprint: Footprint,
    viewer_xy: FloatArray,
    space: Space,
    config: PushConfig,
    here: SE2Pose | None = None,
    walk_m: Callable[[Sequence[SE2Pose]], list[float | None]] | None = None,
    tried: list[tuple[Mode, FloatArray]] | None = None,
    label: str | None = None,
) -> PushPlan:
    """The best push of `footprint` out of the line of sight from `viewer_xy` (see the
    module docstring and `PushScore`). For the best few, `walk_m` (the navigator's path
    lengths from where the robot is, None where it finds no way) prices the walk to where
    the navigator takes the robot (`approach_pose`), and a place it cannot reach counts
    heavily against the push. Pushes like one in `tried` (same mode, direction within
    0.3 rad) come last. With the target's `label`, pushing it against another object of
    that label counts heavily against it (`PushScore.same_label`)."""
    sight = _unit(footprint.center - np.asarray(viewer_xy, dtype=np.float64))
    if float(np.linalg.norm(sight)) < 0.5:
        sight = np.array([1.0, 0.0])
    weights = config.score
    top = footprint.z_max_m
    z_range = (0.1, max(0.15, min(top, 0.6)))
    kin = [o for o in space.obstacles if o.pending or (label is not None and o.label == label)]
    kin_space = Space(kin, None) if kin else None
    kin_pending = [o for o in space.obstacles if o.pending]
    plans: list[PushPlan] = []
    for direction, push, shove, against_kin, run in _push_lengths(
        footprint, sight, space, kin_space, config, z_range
    ):
        lateral = math.sqrt(max(0.0, 1.0 - float(direction @ sight) ** 2))
        effect = push * lateral
        common = (
            weights.shove * shove
            + weights.same_label * against_kin
            + weights.approach * _approach_loss(footprint, direction, push, kin_pending, config)
            - weights.effect * min(effect, config.push_m)
            + weights.off_sight * (1.0 - lateral)
            + weights.corner * max(0.0, corner_angle(footprint, direction) - 0.1)
            + (weights.too_short if effect < config.min_push_m else 0.0)
        )
        modes: list[tuple[Mode, SE2Pose, float, float, float]] = []
        if top >= config.min_sweep_top_m:
            start, blocked, extra, offset = _sweep_option(
                footprint, direction, sight, push, space, config
            )
            modes.append(("sweep", start, blocked, extra, offset))
        look, blocked, extra = _base_option(footprint, direction, sight, push, space, config)
        modes.append(("base", look, blocked, extra, 0.0))
        for mode, start, blocked, extra, offset in modes:
            score = common + extra + weights.blocked * blocked
            if blocked > weights.blocked_max or push < config.min_push_m:
                # as `PushProgram` judges it: any push it can make beats one it cannot
                score += weights.infeasible
            if any(m == mode and float(d @ direction) > math.cos(0.3) for m, d in tried or []):
                score += 2.0 * weights.infeasible
            log.debug(
                "push %s towards %s: %.2f m (clear %.2f, to fixed %.2f), lateral %.2f,"
                " blocked %.3f: %.2f",
                mode,
                np.round(direction, 2).tolist(),
                push,
                run.clear_m,
                run.to_fixed_m,
                lateral,
                blocked,
                score,
            )
            plans.append(
                PushPlan(mode, direction, push, start, score, run.clear_m, lateral, blocked, offset)
            )
    plans.sort(key=lambda plan: plan.score)
    if here is None:
        return plans[0]
    best: PushPlan | None = None
    best_reached = False
    # The best few are routed; while none of them can be reached, the rest of the
    # feasible ones too (household seed 8: the ten best all stood where the navigator
    # found no way, the eleventh was pushed on the planner's next try).
    feasible = sum(1 for plan in plans if plan.score < weights.infeasible)
    candidates = plans[: max(config.routed_candidates, feasible)]
    batch = 3  # one floor grid per batch of path queries
    for first in range(0, len(candidates), batch):
        if first >= config.routed_candidates and best_reached:
            break
        chunk = candidates[first : first + batch]
        goals = [approach_pose(plan, config.approach_m) for plan in chunk]
        lengths = walk_m(goals) if walk_m is not None else [None] * len(chunk)
        for plan, goal, length in zip(chunk, goals, lengths, strict=True):
            score = plan.score
            if walk_m is not None and length is None:
                score += weights.unreachable
            walk_s = travel_time_s(here, [goal]) if length is None else length / SPEED_MPS + 0.5
            score += weights.walk_per_s * walk_s
            if best is None or score < best.score:
                best = replace(plan, score=score)
                best_reached = walk_m is None or length is not None
        after = first + len(chunk)
        if best is not None and after < len(plans) and best.score <= plans[after].score:
            break  # no candidate left can beat it
    assert best is not None
    return best


def pressed_against(
    footprint: Footprint, plan: PushPlan, obstacles: list[Obstacle], config: PushConfig
) -> Obstacle | None:
    """The movable obstruction still to explore (`Obstacle.pending`) that `plan` would push
    the object into or within `kin_clearance_m` of, if any."""
    for obstacle in obstacles:
        if not (obstacle.pending and obstacle.movable):
            continue
        run = Space([obstacle], None).free_run(
            footprint,
            plan.direction,
            plan.push_m + config.kin_clearance_m,
            tolerance=config.kin_overlap_max,
        )
        if run.clear_m < plan.push_m + config.kin_clearance_m - 1e-6:
            return obstacle
    return None


def approach_pose(plan: PushPlan, approach_m: float) -> SE2Pose:
    """Where the navigator takes the robot for `plan`: a sweep's start pulled back
    `approach_m` along the heading (the start itself is a few cm from the object, closer
    than a navigator keeps from what it knows; the last stretch is a straight base motion
    after the near look, which also sees more of the object from there), a base push's
    look pose as it is."""
    if plan.mode != "sweep":
        return plan.start
    c, s = math.cos(plan.start.yaw), math.sin(plan.start.yaw)
    return SE2Pose(plan.start.x - approach_m * c, plan.start.y - approach_m * s, plan.start.yaw)


def _moved_along(before: Footprint, after: Footprint, direction: FloatArray) -> float:
    """How far a footprint moved along `direction`: the larger of its center's and its
    trailing face's shift (a view from another side can bias the center, not both)."""
    center = float((after.center - before.center) @ direction)
    trailing = (float(after.center @ direction) - after.half_along(direction)) - (
        float(before.center @ direction) - before.half_along(direction)
    )
    return max(center, trailing)


def gripper_down(position: FloatArray, closing: FloatArray) -> Matrix4:
    """world_T_gripper pointing down (z = -world z) with the fingers closing along
    `closing` (a floor direction)."""
    z = np.array([0.0, 0.0, -1.0])
    y = np.array([closing[0], closing[1], 0.0])
    y = y / float(np.linalg.norm(y))
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([np.cross(y, z), y, z])
    pose[:3, 3] = position
    return pose


class UnknownAsUnseen:
    """A voxel map whose `UNKNOWN` (on or behind a measured surface) reads as never seen:
    what a push could do if the floor hidden behind things turned out free. The graph's
    objects and the map's walls still stop it."""

    def __init__(self, space_map: SpaceQuery) -> None:
        self.space_map = space_map

    def labels_at(self, points_world: ArrayLike) -> NDArray[np.uint8]:
        labels = np.array(self.space_map.labels_at(points_world), dtype=np.uint8)
        labels[labels == VoxelLabel.UNKNOWN] = VoxelLabel.UNEXPLORED
        return labels


def floor_view_pose(plan: PushPlan, footprint: Footprint, approach_m: float) -> SE2Pose:
    """Where to look at the floor `plan` would push the object into: at the navigator's
    stop for the plan, turned to the middle of that floor."""
    stop = approach_pose(plan, approach_m)
    half = footprint.half_along(plan.direction)
    floor = footprint.center + plan.direction * (half + plan.push_m / 2.0)
    return SE2Pose(stop.x, stop.y, math.atan2(floor[1] - stop.y, floor[0] - stop.x))


@dataclass(frozen=True)
class _Stroke:
    reached: bool
    pushed_m: float
    duration_s: float
    message: str


class PushProgram:
    """Pushes a chair or a carton sideways (see module docstring)."""

    skill = Skill.PUSH

    def __init__(self, config: PushConfig | None = None) -> None:
        self.config = config or PushConfig()
        # Targets whose push was put off once because it would press them against an
        # obstruction still to explore: the next time they are pushed anyway.
        self.deferred: set[NodeId] = set()

    def run(self, context: SkillContext, node_id: NodeId) -> SkillResult:
        cfg = self.config
        elapsed = 0.0

        def failed(reason: FailureReason, message: str, **extra: object) -> SkillResult:
            log.info("push %r failed: %s", node_id, message)
            return SkillResult.failed(
                Skill.PUSH, node_id, reason, message, duration_s=elapsed, **extra
            )

        footprint = self._footprint(context, node_id)
        if footprint is None:
            return failed(FailureReason.TARGET_LOST, self._lost_message(context, node_id))
        label = context.graph.node(node_id).label
        target = node_id  # the object's node; perception may merge or replace it on the way
        here = context.base_pose_world()
        body = cfg.body
        viewer = np.array([here.x, here.y]) + body.camera_ahead_m * np.array(
            [math.cos(here.yaw), math.sin(here.yaw)]
        )
        known = frozenset(n.id for n in context.graph.nodes)
        pushed_total, moved_m, attempts = 0.0, None, 0
        tried: list[tuple[Mode, FloatArray]] = []
        measures: dict[str, float] = {}

        def walk(goals: Sequence[SE2Pose]) -> list[float | None]:
            return walk_lengths_m(context, goals)

        attempt, looked_ahead = 0, False
        while attempt < cfg.attempts:
            attempt += 1
            attempts = attempt
            obstacles = obstacles_of(context.graph, ignore=(target,), viewer_xy=viewer)
            space = Space(obstacles, context.space_map)
            whole = footprint.completed(viewer)
            plan = plan_push(whole, viewer, space, cfg, here, walk, tried, label)
            if not self._feasible(plan) and cfg.tight_margin_m < cfg.margin_m:
                tight = cfg.model_copy(update={"margin_m": cfg.tight_margin_m})
                plan = min(
                    (plan, plan_push(whole, viewer, space, tight, here, walk, tried, label)),
                    key=lambda p: (not self._feasible(p), p.score),
                )
            log.info(
                "push %r: %s towards %s, %.2f m (clear %.2f m, score %.2f)",
                node_id,
                plan.mode,
                np.round(plan.direction, 2).tolist(),
                plan.push_m,
                plan.clear_m,
                plan.score,
            )
            if not self._feasible(plan) and not looked_ahead:
                # The floor it would go to may only be hidden (behind the object, seen
                # from here): go and look at it once, then plan again.
                looked_ahead = True
                view = self._floor_view(context, whole, viewer, obstacles, here, walk, tried, label)
                if view is not None:
                    log.info("push %r: the floor it could go to is not seen; looking", node_id)
                    motion = drive(context, [view])
                    elapsed += motion.duration_s
                    context.look()
                    footprint = self._footprint(context, target) or footprint
                    here = context.base_pose_world()
                    attempt -= 1
                    continue
            if not self._feasible(plan):
                why = (
                    f"no way to push it {cfg.min_push_m:.2f} m: at best {plan.push_m:.2f} m"
                    f" {plan.mode} towards {np.round(plan.direction, 2).tolist()}"
                    + (", and the robot's way is taken" if plan.blocked > 0.02 else "")
                )
                return failed(FailureReason.BLOCKED, why, attempts=attempt)
            in_way = pressed_against(whole, plan, obstacles, cfg)
            if attempt == 1 and in_way is not None and node_id not in self.deferred:
                # Boxed in by chairs or cartons that hide something themselves: shoved,
                # they would stand in their own way. Put it off until they are pushed.
                self.deferred.add(node_id)
                return failed(
                    FailureReason.BLOCKED,
                    f"every push presses it against {in_way.label} {in_way.node_id!r},"
                    " an obstruction still to explore: push that first",
                    attempts=attempt,
                )
            motion = drive(context, [approach_pose(plan, cfg.approach_m)])
            elapsed += motion.duration_s
            if not motion.success and motion.position_error_m > 0.15:
                return failed(
                    FailureReason.UNREACHABLE,
                    f"cannot reach the side of the object: {motion.message}",
                    attempts=attempt,
                )
            frame = context.look()
            body = body.with_camera_from(frame, context.robot.odometry())
            near = self._footprint(context, target, known)
            if near is None:  # merged into another node, or carved and seen anew
                target = self._relocate(context, label, footprint) or target
                near = self._footprint(context, target, known)
            if near is None:
                return failed(
                    FailureReason.TARGET_LOST,
                    "the object was not seen from near",
                    attempts=attempt,
                )
            near = near.completed(viewer)
            sight = _unit(near.center - viewer)
            if plan.mode == "sweep" and not self._slot_ok(context, near, plan, sight, target):
                tried.append((plan.mode, plan.direction))
                if attempt < cfg.attempts:
                    log.info("push %r: the slot beside the object is not free; another way", target)
                    footprint, here = near, context.base_pose_world()
                    continue
                return failed(
                    FailureReason.BLOCKED,
                    "no free slot beside the object for the hand",
                    attempts=attempt,
                )
            if plan.mode == "sweep":
                stroke = self._sweep(context, near, plan, sight)
            else:
                stroke = self._stroke(context, near, plan, body)
            elapsed += stroke.duration_s
            pushed_total = max(pushed_total, stroke.pushed_m)
            elapsed += self._back_off(context, plan, near, stroke.pushed_m, sight, target)
            measures = {
                "pushed_m": round(stroke.pushed_m, 3),
                "clear_m": round(plan.clear_m, 3),
                "direction_x": round(float(plan.direction[0]), 3),
                "direction_y": round(float(plan.direction[1]), 3),
                "sweep": 1.0 if plan.mode == "sweep" else 0.0,
            }
            if not stroke.reached and stroke.pushed_m < cfg.min_push_m:
                tried.append((plan.mode, plan.direction))
                if attempt < cfg.attempts and stroke.pushed_m < 0.05:
                    log.info("push %r: %s; another way", node_id, stroke.message)
                    here = context.base_pose_world()
                    footprint = near
                    continue
                return failed(
                    FailureReason.BLOCKED,
                    f"the push stopped {stroke.pushed_m:.2f} m in ({stroke.message})",
                    attempts=attempt,
                    moved=(target,) if stroke.pushed_m > 0.05 else (),
                    measures=measures,
                )
            if context.notify_action is None or target not in context.graph:
                break  # a look now could drop the moved node as "seen through": leave it
            context.notify_action(Skill.PUSH, target)
            frame = context.look()
            after = self._footprint(context, target, known)
            shift = None if after is None else _moved_along(near, after, plan.direction)
            vacated = self._vacated(context, frame, near, plan.direction, stroke.pushed_m)
            log.info(
                "push %r: the node's footprint moved %s m; its old place is %s seen free",
                node_id,
                "?" if shift is None else f"{shift:.2f}",
                "?" if vacated is None else f"{vacated:.0%}",
            )
            if shift is not None:
                measures["moved_m"] = round(shift, 3)
            if vacated is not None:
                measures["vacated"] = round(vacated, 3)
            stuck = (
                vacated is not None
                and vacated < cfg.vacated_min
                and (shift is None or shift < cfg.moved_min_m)
            )
            if not stuck:
                moved_m = None
                break
            moved_m = 0.0 if shift is None else shift
            log.info("push %r: the object seems not to have moved; again", node_id)
            footprint = after if after is not None else near
            here = context.base_pose_world()
        if moved_m is not None and moved_m < cfg.moved_min_m:
            return failed(
                FailureReason.BLOCKED,
                f"pushed {pushed_total:.2f} m but the object's place is not free"
                f" (it moved {moved_m:.2f} m)",
                attempts=attempts,
                measures=measures,
            )
        return SkillResult(
            Skill.PUSH,
            node_id,
            True,
            message=f"pushed {pushed_total:.2f} m",
            moved=(target,),
            duration_s=elapsed,
            attempts=attempts,
            measures=measures,
        )

    # -- steps ---------------------------------------------------------------------------
    def _footprint(
        self, context: SkillContext, node_id: NodeId, known: frozenset[NodeId] = frozenset()
    ) -> Footprint | None:
        """The node's footprint; with `known` (the ids before the skill's own looks), the
        points of new nodes of the same label touching it count too: a face first seen
        from near can become a node of its own before perception merges it."""
        if node_id not in context.graph:
            return None
        node = context.graph.node(node_id)
        if len(node.points) < self.config.min_points:
            return None
        footprint = footprint_of(node.points)
        if footprint is None or not known:
            return footprint
        extra = [
            other.points
            for other in context.graph.non_root_nodes()
            if other.id not in known
            and other.label == node.label
            and len(other.points) >= 3
            and float(footprint.distance_to(other.points[:, :2]).min()) < 0.1
        ]
        if not extra:
            return footprint
        log.info(
            "push %r: %d new %s node(s) touch it; their points count",
            node_id,
            len(extra),
            node.label,
        )
        return footprint_of(np.concatenate([node.points, *extra]))

    def _vacated(
        self,
        context: SkillContext,
        frame: Frame,
        near: Footprint,
        direction: FloatArray,
        pushed_m: float,
    ) -> float | None:
        """The share of the floor the object should have left (its trailing part, as far
        as it was pushed) that the voxel map now says is free; None when the last frame
        did not see most of it or there is no map."""
        if context.space_map is None or pushed_m < 0.05:
            return None
        half = near.half_along(direction)
        length = min(pushed_m, 2.0 * half) * 0.8
        across = _perp(direction)
        center = near.center + direction * (-half + 0.05 + length / 2.0)
        band = Footprint(
            (float(center[0]), float(center[1])),
            math.atan2(direction[1], direction[0]),
            (length / 2.0, max(near.half_along(across) - 0.05, 0.05)),
            0.0,
            0.0,
        )
        xy = Space([], None).samples(band)
        top = max(0.15, min(near.z_max_m - 0.05, 0.5))
        points = np.concatenate([np.column_stack([xy, np.full(len(xy), z)]) for z in (0.1, top)])
        world_T_camera = context.world_T_odom() @ frame.world_T_camera_odom
        camera = (points - world_T_camera[:3, 3]) @ world_T_camera[:3, :3]
        k = frame.intrinsics
        depth = np.maximum(camera[:, 2], 1e-6)
        u = k.fx * camera[:, 0] / depth + k.cx
        v = k.fy * camera[:, 1] / depth + k.cy
        in_view = (camera[:, 2] > 0.4) & (u >= 0) & (u < k.width) & (v >= 0) & (v < k.height)
        if float(np.mean(in_view)) < 0.5:
            return None
        labels = np.asarray(context.space_map.labels_at(points[in_view]))
        return float(np.mean(labels == VoxelLabel.FREE))

    def _slot_ok(
        self,
        context: SkillContext,
        near: Footprint,
        plan: PushPlan,
        sight: FloatArray,
        target: NodeId,
    ) -> bool:
        """Seen from the start pose, is the hand's slot free (and seen)?"""
        if context.space_map is None:
            return True
        cfg = self.config
        _, gripper = sweep_geometry(near, plan.direction, sight, cfg, plan.arm_offset_m)
        obstacles = obstacles_of(context.graph, ignore=(target,))
        slot = slot_space(
            Space(obstacles, context.space_map),
            gripper,
            plan.direction,
            contact_height_m(near.z_max_m),
            cfg,
        )
        return slot.blocked <= cfg.score.blocked_max and slot.free >= cfg.slot_seen_min

    def _floor_view(
        self,
        context: SkillContext,
        whole: Footprint,
        viewer: FloatArray,
        obstacles: list[Obstacle],
        here: SE2Pose,
        walk: Callable[[Sequence[SE2Pose]], list[float | None]],
        tried: list[tuple[Mode, FloatArray]],
        label: str,
    ) -> SE2Pose | None:
        """Where to look from when no push is feasible but one would be if the floor that
        the map has as hidden (`UNKNOWN`) were free; None when there is no such push."""
        if context.space_map is None:
            return None
        hopeful_space = Space(obstacles, UnknownAsUnseen(context.space_map))
        hopeful = plan_push(whole, viewer, hopeful_space, self.config, here, walk, tried, label)
        if not self._feasible(hopeful) or hopeful.score >= self.config.score.unreachable:
            return None
        return floor_view_pose(hopeful, whole, self.config.approach_m)

    def _feasible(self, plan: PushPlan) -> bool:
        return (
            plan.push_m >= self.config.min_push_m and plan.blocked <= self.config.score.blocked_max
        )

    def _relocate(self, context: SkillContext, label: str, last: Footprint) -> NodeId | None:
        """The node that now holds the object last seen at `last`: of its label, with
        most of its points within 0.15 m of that footprint."""
        best: tuple[float, NodeId] | None = None
        for node in context.graph.non_root_nodes():
            if node.label != label or len(node.points) < self.config.min_points:
                continue
            share = float(np.mean(last.distance_to(node.points[:, :2]) < 0.15))
            if share >= 0.5 and (best is None or share > best[0]):
                best = (share, node.id)
        if best is not None:
            log.info("push: the object's node is now %r", best[1])
        return None if best is None else best[1]

    def _lost_message(self, context: SkillContext, node_id: NodeId) -> str:
        if node_id not in context.graph:
            return f"no node {node_id!r} in the graph"
        count = len(context.graph.node(node_id).points)
        return f"node {node_id!r} has {count} points (need {self.config.min_points})"

    def _move(self, context: SkillContext, goal_world: SE2Pose, timeout_s: float) -> MotionResult:
        goal = SE2Pose.from_matrix(context.to_odom(goal_world.matrix()))
        return context.robot.move_base(goal, timeout_s)

    def _sweep(
        self, context: SkillContext, near: Footprint, plan: PushPlan, sight: FloatArray
    ) -> _Stroke:
        """Gripper into the slot beside the trailing face, then walk sideways."""
        cfg = self.config
        robot = context.robot
        direction = plan.direction
        start, gripper = sweep_geometry(near, direction, sight, cfg, plan.arm_offset_m)
        total = 0.0
        here = context.base_pose_world()
        if math.hypot(start.x - here.x, start.y - here.y) > 0.04:  # straight in
            total += self._move(context, start, 2.0 * travel_time_s(here, [start]) + 2.0).duration_s
        robot.close_gripper()
        heading = sweep_heading(direction, sight)
        reached, total_arm, slot = self._hand_into_slot(context, near, gripper, heading, direction)
        total += total_arm
        if reached is None:
            total += robot.stow_arm().duration_s
            robot.open_gripper()
            return _Stroke(False, 0.0, total, "the gripper cannot reach beside the object")
        extra_gap = float((gripper - slot) @ direction)  # the hand went in further out
        here = context.base_pose_world()
        length = cfg.slot_gap_m + extra_gap + plan.push_m
        end = np.array([here.x, here.y]) + direction * length
        goal = SE2Pose(float(end[0]), float(end[1]), here.yaw)
        motion = self._move(context, goal, length / 0.5 + cfg.stroke_slack_s)
        total += motion.duration_s
        now = context.base_pose_world()
        traveled = float((np.array([now.x - here.x, now.y - here.y])) @ direction)
        pushed = traveled - cfg.slot_gap_m - extra_gap
        # Let go: off the face, hand up (folding from down there sweeps the object along),
        # fold the arm, open the fingers.
        release = np.array([now.x, now.y]) - direction * 0.05
        total += self._move(
            context, SE2Pose(float(release[0]), float(release[1]), now.yaw), 2.0
        ).duration_s
        hand = context.to_world(robot.gripper_pose())
        hand[2, 3] = min(hand[2, 3] + 0.3, cfg.max_pre_height_m)
        total += robot.move_arm(context.to_odom(hand)).duration_s
        total += robot.stow_arm().duration_s
        robot.open_gripper()
        return _Stroke(motion.success, max(0.0, pushed), total, motion.message)

    def _hand_into_slot(
        self,
        context: SkillContext,
        near: Footprint,
        gripper: FloatArray,
        heading: FloatArray,
        direction: FloatArray,
    ) -> tuple[MotionResult | None, float, FloatArray]:
        """Put the closed hand into the slot beside the trailing face: from above when the
        arm reaches over the object, else from the robot's side of the slot at the contact
        height. A hand that stops on something (the estimate put the slot over the object's
        edge) backs out and tries again `slot_retry_m` further out. Returns the motion that
        got there (None: none did), the time taken and where the hand is."""
        cfg = self.config
        robot = context.robot
        height = contact_height_m(near.z_max_m)
        above = max(near.z_max_m + 0.1, height + 0.2)
        total = 0.0
        slot = gripper.copy()
        for _ in range(cfg.slot_tries):
            for closing in (heading, -heading):  # the palm's narrow side against the face
                if above <= cfg.max_pre_height_m:
                    pre_xyz = np.array([*slot, above])
                else:
                    pre_xyz = np.array([*(slot - heading * cfg.side_entry_m), height])
                pre = robot.move_arm(context.to_odom(gripper_down(pre_xyz, closing)))
                total += pre.duration_s
                if not pre.success and pre.message.startswith("unreachable"):
                    continue
                contact = gripper_down(np.array([*slot, height]), closing)
                down = robot.move_arm(context.to_odom(contact))
                total += down.duration_s
                if down.success:
                    return down, total, slot
                if down.message.startswith("unreachable"):
                    continue
                # Stopped on something: back out to the approach pose, move the slot out.
                total += robot.move_arm(context.to_odom(gripper_down(pre_xyz, closing))).duration_s
                break
            slot = slot - direction * cfg.slot_retry_m
        return None, total, slot

    def _stroke(
        self, context: SkillContext, near: Footprint, plan: PushPlan, body: RobotBody
    ) -> _Stroke:
        """Drive through the object's center line until the front is `push_m` past the
        face; returns how far past the face the front got."""
        direction = plan.direction
        half = near.half_along(direction)
        front = body.front_against(near.z_max_m)
        face = float(near.center @ direction) - half  # the near face along the push
        end = near.center + direction * (plan.push_m - half - front)
        yaw = math.atan2(direction[1], direction[0])
        here = context.base_pose_world()
        offset = np.array([here.x, here.y]) - near.center
        total = 0.0
        if abs(float(offset @ _perp(direction))) > 0.05:  # line up with the center first
            line_up = near.center + direction * float(offset @ direction)
            start = SE2Pose(float(line_up[0]), float(line_up[1]), yaw)
            total += self._move(context, start, 3.0).duration_s
        goal = SE2Pose(float(end[0]), float(end[1]), yaw)
        distance = float((end - np.array([here.x, here.y])) @ direction)
        motion = self._move(context, goal, max(distance, 0.0) / 0.5 + self.config.stroke_slack_s)
        total += motion.duration_s
        now = context.base_pose_world()
        pushed = float(np.array([now.x, now.y]) @ direction) + front - face
        return _Stroke(motion.success, max(0.0, pushed), total, motion.message)

    def _back_off(
        self,
        context: SkillContext,
        plan: PushPlan,
        near: Footprint,
        pushed_m: float,
        sight: FloatArray,
        target: NodeId,
    ) -> float:
        """Back off, then turn to face the object's new place and the floor it uncovered
        (behind its old place along `sight`). After a base push the robot stands in the
        object's old place, next to what hid behind it: it backs off towards the side it
        looked from as well before it turns (a turn sweeps a disc round the base). After
        a sweep it stands in front of the object's new place: it goes back along the push
        to where it began. Where the body could not turn there (to face the object and
        `look_turn_rad` either way, as the loop's look does), a spot nearby that has room."""
        cfg = self.config
        here = context.base_pose_world()
        heading = np.array([math.cos(here.yaw), math.sin(here.yaw)])
        back = np.array([here.x, here.y]) - heading * cfg.back_off_m
        if plan.mode == "base":
            back = back - sight * cfg.back_off_m
        else:  # walked along with the object: back to where the sweep began, so that
            # the object, now further along, no longer stands between robot and floor
            back = back - plan.direction * pushed_m
        uncovered = near.center + sight * (near.half_along(sight) + cfg.behind_m)
        moved_to = near.center + plan.direction * pushed_m

        def facing(xy: FloatArray) -> float:
            camera = xy + heading * cfg.body.camera_ahead_m
            yaw_uncovered = math.atan2(*(uncovered - camera)[::-1])
            yaw_moved = math.atan2(*(moved_to - camera)[::-1])
            between = math.remainder(yaw_moved - yaw_uncovered, math.tau)
            return yaw_uncovered + math.copysign(min(abs(between) / 2.0, 0.6), between)

        back = self._turning_room(
            context, here, back, near.shifted(moved_to - near.center), target, facing
        )
        total = self._move(context, SE2Pose(float(back[0]), float(back[1]), here.yaw), 4.0)
        elapsed = total.duration_s
        turn = SE2Pose(float(back[0]), float(back[1]), facing(back))
        elapsed += self._move(context, turn, 4.0).duration_s
        return elapsed

    def _way_clears(self, space: Space, start: FloatArray, end: FloatArray, yaw: float) -> bool:
        """Whether the body, holding `yaw`, moves straight from `start` to `end` without
        taking more of anything than it already does at `start` (beside the object it
        pushed, whose footprint is only an estimate)."""
        cfg = self.config
        steps = max(1, math.ceil(float(np.linalg.norm(end - start)) / 0.1))
        shares = []
        for i in range(steps + 1):
            xy = start + (end - start) * i / steps
            pose = SE2Pose(float(xy[0]), float(xy[1]), yaw)
            footprint = cfg.body.footprint(pose, cfg.turn_margin_m)
            shares.append(space.check(footprint, z_range_m=(0.1, 0.5), levels=2).blocked)
        return max(shares[1:]) <= max(shares[0], cfg.score.blocked_max)

    def _turning_room(
        self,
        context: SkillContext,
        here: SE2Pose,
        back: FloatArray,
        moved: Footprint,
        target: NodeId,
        facing: Callable[[FloatArray], float],
    ) -> FloatArray:
        """`back`, or the first spot near it (further from the object, or to a side) where
        the body can turn in place from `here.yaw` to `facing` and to face the object's
        new place `look_turn_rad` either way, clear of walls and objects, and that it can
        reach straight from `here`; `back` itself when no spot has that room (push_boxes
        seed 5: backed off beside the south wall, the loop's look swept the body's corner
        into it)."""
        cfg = self.config
        if context.space_map is None:
            return back
        obstacles = obstacles_of(context.graph, ignore=(target,))
        label = context.graph.node(target).label if target in context.graph else "object"
        space = Space([*obstacles, Obstacle(target, label, moved)], context.space_map)
        heading = np.array([math.cos(here.yaw), math.sin(here.yaw)])
        side = _perp(heading)
        for behind_m, aside_m in cfg.turn_room_offsets_m:
            xy = back - heading * behind_m + side * aside_m
            to_object = math.atan2(*(moved.center - xy)[::-1])
            yaws = [facing(xy), to_object - cfg.look_turn_rad, to_object + cfg.look_turn_rad]
            offsets = [math.remainder(y - here.yaw, math.tau) for y in yaws]
            low, high = min(0.0, *offsets), max(0.0, *offsets)
            steps = max(1, math.ceil((high - low) / 0.15))
            turns = [here.yaw + low + (high - low) * i / steps for i in range(steps + 1)]
            fits = all(
                space.check(
                    cfg.body.footprint(SE2Pose(float(xy[0]), float(xy[1]), yaw), cfg.turn_margin_m),
                    z_range_m=(0.1, 0.5),
                    levels=2,
                ).blocked
                <= cfg.score.blocked_max
                for yaw in turns
            )
            if not fits:
                continue
            if not (behind_m or aside_m):
                return back
            if not self._way_clears(space, np.array([here.x, here.y]), xy, here.yaw):
                continue
            log.info("push: backing off to (%.2f, %.2f), where the body can turn", *xy)
            return xy
        return back
