"""Reaching under a table for `collect`: the table's underside from its node's points, the
side to come from, and whether the sitting arm reaches in level under the apron.

A table hides what lies under it behind its apron (or its top's edge, without one). The
robot cannot put its body under it: sitting, the body spans 0.125-0.315 m above the floor,
higher than a 0.2 m gap. So it sits facing one side, holds the gripper level and low
(approach horizontal, fingers closing across the object) just outside the side, and
stretches the arm straight in until the wrist reaches the side: so far only the level hand
is under the table. The arm is then nearly straight, sloping down from the shoulder
(0.395 m up, sitting) to the wrist, its flattest; deeper, the base drives in with the arm
held, and at the side's plane the arm must stay under the gap's edge by its thickness
(`arm_height_at`, `reach_clearance`). (Stretching the arm alone further in fails: a bent
arm's forearm falls steeply from a high elbow and meets the apron.) It closes, lifts the
object clear of the floor, the base backs out, the arm draws the object out, and the
robot stands. Everything here is geometry in the robot's body frame (x forward, z up) or
the floor plane; the robot's dimensions are config values measured on the sim robot
(docs/skills.md).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import BaseModel, ConfigDict, Field
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from curiousbot.robots.base import SE2Pose
from curiousbot.skills.approach_shape import footprint_of
from curiousbot.skills.grasp_geometry import Edge, Footprint, Rectangle
from curiousbot.skills.grasp_poses import gripper_frame


class UnderTableConfig(BaseModel):
    """The sitting arm's geometry and the margins of a reach under a table (m)."""

    model_config = ConfigDict(extra="forbid")

    shoulder_forward_m: float = Field(0.29, gt=0.0)  # ahead of the body center
    shoulder_z_m: float = Field(0.395, gt=0.0)  # above the floor, sitting (0.22 + 0.175)
    upper_arm_m: float = Field(0.34, gt=0.0)
    forearm_m: float = Field(0.41, gt=0.0)
    wrist_to_tcp_m: float = Field(0.20, gt=0.0)
    body_front_m: float = Field(0.55, gt=0.0)  # the sitting body's front, from its center
    front_clearance_m: float = Field(0.08, ge=0.0)  # body front to the table's side, at most in
    arm_margin_m: float = Field(0.05, ge=0.0)  # arm centerline under the gap's edge (forearm 0.035)
    # TCP ahead of the body center, level, tried in turn: the IK reaches 1.15 m at most
    tcp_ahead_m: tuple[float, ...] = tuple(round(1.15 - 0.01 * k, 2) for k in range(21))
    tcp_z_min_m: float = Field(0.045, ge=0.0)  # the palm (0.03 m half height) clears the floor
    tcp_z_max_m: float = Field(0.05, ge=0.0)  # low: the stretched arm reaches deeper
    # The TCP is at the pads' tips; it may stop this much short of the object's middle
    # (the 0.09 m pads still hold it by its near part), which is 0.03 m more reach.
    short_of_middle_m: tuple[float, ...] = (0.0, 0.01, 0.02, 0.03)
    # The hand's approach turns from the robot's heading by at most this; the base drives
    # the last `insert_m` along the approach.
    max_turn_rad: float = Field(0.8, ge=0.0)
    # ... as far as the object is wider than this across the fingers (they open 0.15 m: a
    # toy turned 0.5 rad is 0.15 m across its corners, and its yaw seen sitting is rough)
    max_width_m: float = Field(0.12, gt=0.0)
    refine_margin_m: float = Field(0.12, ge=0.0)  # round the object, in the frame taken sitting
    insert_m: float = Field(0.08, ge=0.0)
    lift_m: float = Field(0.02, ge=0.0)  # the held object off the floor while it comes out
    object_margin_m: float = Field(0.03, ge=0.0)  # its top under the gap's edge by this
    hidden_top_m: float = Field(0.06, ge=0.0)  # seen this near the edge: may go on behind it
    min_seen_m: float = Field(0.04, ge=0.0)  # ... or this little of it, seen sitting in front
    outside_m: float = Field(0.06, ge=0.0)  # TCP outside the side before the hand goes in
    # The robot sits this far back first and looks: nearer, the side's face is closer to
    # the camera than its depth range (0.4 m) and does not show; less far back when the
    # floor behind is short (a wall), at worst not at all (the node's face then stands).
    look_back_m: tuple[float, ...] = (0.3, 0.15, 0.0)
    wrist_outside_m: float = Field(0.03, ge=0.0)  # wrist outside the side, the arm stretched in
    min_tcp_ahead_m: float = Field(0.75, gt=0.0)  # the level TCP nearer the body is out of reach
    pull_clear_m: float = Field(0.05, ge=0.0)  # the object this far outside the side, pulled out
    stand_clear_m: float = Field(0.05, ge=0.0)  # backed off this much more before standing
    leg_clear_m: float = Field(0.16, ge=0.0)  # object from a side's end (legs, the hand's width)
    band_m: float = Field(0.06, gt=0.0)  # points this near a side belong to its apron or edge
    corner_m: float = Field(0.12, ge=0.0)  # ... away from its ends (the legs)
    floor_band_m: float = Field(0.03, ge=0.0)  # points below this are the floor
    bin_m: float = Field(0.05, gt=0.0)  # strips along a side, for its gap
    min_strips: int = Field(3, ge=1)
    strip_quantile: float = Field(0.0, ge=0.0, lt=0.5)  # a strip's lowest, but for strays


@dataclass(frozen=True)
class Underside:
    """A table as the robot must reach under it: its footprint, top height and, for each
    of its four sides (`Rectangle.edges` order), the height of the lowest edge that hangs
    there (the apron's lower edge, the top's underside without one)."""

    rect: Rectangle
    top_z: float
    gap_z: tuple[float, float, float, float]


@dataclass(frozen=True)
class UnderReach:
    """One way to take an object from under a table: through which side; the base poses
    (world, facing the table) where the arm stretches in (`start`: the wrist just outside
    the side), whence the base drives in with the arm held (to `pregrasp` along the
    heading, then to `grasp` along the approach, where the TCP is at the object); how far
    ahead of the body the level TCP is held then (and `tcp_left_m` left of its axis),
    outside the side before it goes in (`tcp_in_ahead_m`) and when the object is drawn out
    (`tcp_out_ahead_m`, from `start`), and how high."""

    side: int
    gap_z: float
    depth_m: float  # the object's center inside the side
    tcp_ahead_m: float
    tcp_z: float
    tcp_xy: NDArray[np.float64]  # where the TCP closes (at or just short of the middle)
    approach_yaw: float  # of the hand (world): along one of the object's axes
    tcp_left_m: float  # the TCP left of the body's axis (a turned hand's wrist on it)
    width_m: float  # the object across the fingers
    start: SE2Pose
    pregrasp: SE2Pose  # `insert_m` short of `grasp` along the approach
    grasp: SE2Pose
    tcp_in_ahead_m: float
    tcp_out_ahead_m: float
    back_off_m: float  # from `start`, once the object is drawn out (the arm reaches no nearer)
    arm_clearance_m: float  # gap edge minus the arm's height at the side's plane


def underside(points: ArrayLike, config: UnderTableConfig | None = None) -> Underside | None:
    """The table's footprint, top and the gap under each side, from its node's points.


        A side's gap is read from the points near that side, away from its ends and above the
    floor: cut along the side into `bin_m` strips, the lowest point of each strip, and the
    median of those: the apron's lower edge (or the top's edge without one), whatever a leg
    or a stray point puts lower in a few strips. A side with too few strips takes the lowest
    gap of the others (the robot saw one face of an apron running all round), and the top's
    edge when no side has any."""
    cfg = config or UnderTableConfig()
    array = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    # The rectangle that best fits the faces seen (`closeness_yaw`): a table seen from
    # one corner shows two faces, whose smallest enclosing rectangle is turned.
    shape = footprint_of(array, floor_cut_m=cfg.floor_band_m)
    if shape is None:
        return None
    rect = Rectangle(np.array(shape.center, dtype=np.float64), shape.yaw, np.array(shape.half_m))
    top_z = float(np.quantile(array[:, 2], 0.97))
    raised = array[array[:, 2] > cfg.floor_band_m]
    local = rect.local_xy(raised[:, :2])
    gaps: list[float | None] = []
    for edge in rect.edges():
        axis = edge.index % 2
        sign = 1.0 if edge.index < 2 else -1.0
        inward = rect.half_extents[axis] - sign * local[:, axis]
        along = np.abs(local[:, 1 - axis])
        near = (inward <= cfg.band_m) & (along <= rect.half_extents[1 - axis] - cfg.corner_m)
        strips = np.floor(local[near, 1 - axis] / cfg.bin_m).astype(np.int64)
        heights = raised[near, 2]
        lowest = [
            float(np.quantile(heights[strips == k], cfg.strip_quantile)) for k in np.unique(strips)
        ]
        gaps.append(float(np.median(lowest)) if len(lowest) >= cfg.min_strips else None)
    # An apron runs all round: a side seen only from afar or askew shows just the top's edge
    # (the apron's face turned away), so every side takes the lowest edge seen on any.
    known = [gap for gap in gaps if gap is not None]
    gap = min(known) if known else top_z
    return Underside(rect, top_z, (gap, gap, gap, gap))


def arm_profile(
    wrist_reach_m: float, wrist_z: float, config: UnderTableConfig | None = None
) -> tuple[float, float] | None:
    """The elbow (horizontal distance from the shoulder, height above the floor) of the
    sitting arm whose wrist is `wrist_reach_m` from the shoulder horizontally at `wrist_z`:
    a planar two-link arm, the elbow above the shoulder-wrist line (Spot's elbow bends one
    way). None when out of reach."""
    cfg = config or UnderTableConfig()
    offset = np.array([wrist_reach_m, wrist_z - cfg.shoulder_z_m])
    distance = float(np.linalg.norm(offset))
    a, b = cfg.upper_arm_m, cfg.forearm_m
    if distance >= a + b or distance <= abs(a - b):
        return None
    foot = (a * a - b * b + distance * distance) / (2.0 * distance)
    rise = math.sqrt(max(a * a - foot * foot, 0.0))
    unit = offset / distance
    elbow = foot * unit + rise * np.array([-unit[1], unit[0]])
    return float(elbow[0]), float(elbow[1] + cfg.shoulder_z_m)


def arm_height_at(
    x_m: float,
    tcp_ahead_m: float,
    tcp_z: float,
    config: UnderTableConfig | None = None,
    *,
    tcp_left_m: float = 0.0,
    turn_rad: float = 0.0,
) -> float | None:
    """Height of the arm's centerline where it crosses the vertical plane `x_m` ahead of the
    body center (the highest of the links that do), for a level gripper with its TCP at
    (`tcp_ahead_m`, `tcp_left_m`, `tcp_z`) in the body frame, its approach turned
    `turn_rad` from straight ahead; None when out of reach."""
    cfg = config or UnderTableConfig()
    wrist_ahead = tcp_ahead_m - cfg.wrist_to_tcp_m * math.cos(turn_rad)
    wrist_left = tcp_left_m - cfg.wrist_to_tcp_m * math.sin(turn_rad)
    forward = wrist_ahead - cfg.shoulder_forward_m
    reach = math.hypot(forward, wrist_left)
    if forward <= 1e-6:
        return None
    elbow = arm_profile(reach, tcp_z, cfg)
    if elbow is None:
        return None
    ahead = forward / reach  # body-x per metre along the arm's vertical plane
    points = [
        (cfg.shoulder_forward_m, cfg.shoulder_z_m),
        (cfg.shoulder_forward_m + elbow[0] * ahead, elbow[1]),
        (wrist_ahead, tcp_z),
        (tcp_ahead_m, tcp_z),
    ]
    heights = []
    for (x0, z0), (x1, z1) in itertools.pairwise(points):
        low, high = sorted((x0, x1))
        if low - 1e-9 <= x_m <= high + 1e-9:
            t = 0.5 if abs(x1 - x0) < 1e-9 else (x_m - x0) / (x1 - x0)
            heights.append(z0 + t * (z1 - z0))
    return max(heights) if heights else None


@dataclass(frozen=True)
class ArmPath:
    """The level hand of one reach in the body frame: its TCP `tcp_ahead_m` ahead of the
    body center and `left_m` left of its axis (a turned hand keeps its wrist on the axis,
    the arm straight ahead, its longest reach), its approach turned `turn_rad` from the
    heading, the TCP `depth_m` inside the side's plane at the grasp. The arm holds it from
    the moment it has stretched in; the base does the rest."""

    depth_m: float
    tcp_ahead_m: float
    turn_rad: float
    wrist_to_tcp_m: float

    @property
    def left_m(self) -> float:
        return self.wrist_to_tcp_m * math.sin(self.turn_rad)

    @property
    def wrist_ahead_m(self) -> float:
        return self.tcp_ahead_m - self.wrist_to_tcp_m * math.cos(self.turn_rad)

    @property
    def plane_m(self) -> float:
        """The side's plane ahead of the body center at the grasp."""
        return self.tcp_ahead_m - self.depth_m


def side_planes(path: ArmPath, config: UnderTableConfig) -> tuple[float, float]:
    """Where the side's plane lies ahead of the body center at the grasp and when the arm
    has stretched in (its wrist just outside it; the grasp's own plane when the object is
    near enough that the base need not drive in)."""
    return path.plane_m, max(path.plane_m, path.wrist_ahead_m + config.wrist_outside_m)


def reach_clearance(
    depth_m: float,
    gap_z: float,
    tcp_ahead_m: float,
    tcp_z: float,
    config: UnderTableConfig,
    turn_rad: float = 0.0,
) -> float | None:
    """How far the arm stays under the gap's edge (minus its margin) at the side's plane
    while the base drives in with the arm held (`side_planes`: from the wrist back to the
    grasp's plane); None when the TCP is out of reach or the body would come nearer the
    side than its clearance."""
    cfg = config
    path = ArmPath(depth_m, tcp_ahead_m, turn_rad, cfg.wrist_to_tcp_m)
    at_grasp, stretched = side_planes(path, cfg)
    if at_grasp < cfg.body_front_m + cfg.front_clearance_m:
        return None
    worst = tcp_z
    for x in np.linspace(at_grasp, stretched, 10):
        height = arm_height_at(
            float(x), tcp_ahead_m, tcp_z, cfg, tcp_left_m=path.left_m, turn_rad=turn_rad
        )
        if height is None:
            return None
        worst = max(worst, height)
    return gap_z - cfg.arm_margin_m - worst


def grasp_height(footprint: Footprint, config: UnderTableConfig) -> float:
    """The TCP's height for a level grasp: the object's middle, within the palm's limits."""
    middle = footprint.bottom_z + 0.5 * footprint.height_m
    return float(np.clip(middle, config.tcp_z_min_m, config.tcp_z_max_m))


def along_pose(
    target_xy: NDArray[np.float64], heading: NDArray[np.float64], back_m: float
) -> SE2Pose:
    """The base pose `back_m` behind `target_xy` along `heading`, facing along it."""
    xy = target_xy - back_m * heading
    return SE2Pose(float(xy[0]), float(xy[1]), math.atan2(float(heading[1]), float(heading[0])))


@dataclass(frozen=True)
class ReachPlan:
    """The ways under the table, best first, and why each side was turned down."""

    reaches: tuple[UnderReach, ...]
    refused: tuple[str, ...]


def level_grasp(tcp_m: ArrayLike, approach_yaw_rad: float) -> NDArray[np.float64]:
    """world_T_gripper with the approach horizontal along `approach_yaw_rad` and the fingers
    closing across it, level (the closing axis horizontal too)."""
    approach = np.array([math.cos(approach_yaw_rad), math.sin(approach_yaw_rad), 0.0])
    closing = np.array([-approach[1], approach[0], 0.0])
    return gripper_frame(approach, closing, tcp_m)


def approaches(
    footprint: Footprint,
    heading: ArrayLike,
    max_turn_rad: float,
    max_width_m: float,
    step_rad: float = 0.05,
    fallback_width_m: float = 0.145,
) -> list[tuple[float, float]]:
    """(turn from `heading`, width across the fingers) of the hand's approaches, least
    turned first: within `max_turn_rad`, and the object no wider across the fingers than
    `max_width_m` (`width_across`; a hand not square to its faces closes on two corners
    and turns it square). The less the hand turns, the deeper the arm reaches."""
    direction = np.asarray(heading, dtype=np.float64).reshape(2)
    base_yaw = math.atan2(float(direction[1]), float(direction[0]))
    out = []
    every = []
    steps = math.floor(max_turn_rad / step_rad + 1e-9)
    for k in sorted(range(-steps, steps + 1), key=abs):
        turn = k * step_rad
        yaw = base_yaw + turn
        width = width_across(footprint, (math.cos(yaw), math.sin(yaw)))
        every.append((turn, width))
        if width <= max_width_m:
            out.append((turn, width))
    if not out and every:
        # None that narrow (a face seen wider than it is, a mask spilling over): the
        # narrowest, if the open fingers still pass it.
        narrowest = min(every, key=lambda option: option[1])
        if narrowest[1] <= fallback_width_m:
            out.append(narrowest)
    return out


def plan_under_reach(
    table: Underside,
    footprint: Footprint,
    config: UnderTableConfig | None = None,
    max_width_m: float = math.inf,
    seen_near: bool = False,
) -> ReachPlan:
    """The sides through which the sitting arm takes the object (`footprint`, under the
    table), nearest side first (`seen_near`: the footprint is from a frame taken sitting
    in front of it, where an object that still shows less than `min_seen_m` may be taller
    behind the apron); a side whose gap is lower than the lifted object, whose
    ends (legs) are too near the object, from which no approach along the object's axes
    fits the fingers (`max_width_m`), or beyond which the object lies too deep for the
    arm is refused with the figure that decides it."""
    cfg = config or UnderTableConfig()
    center = footprint.center_xy
    tcp_z = grasp_height(footprint, cfg)
    radius = float(np.max(footprint.rect.half_extents))
    reaches: list[UnderReach] = []
    refused: list[str] = []
    local = table.rect.local_xy(center)

    def depth_of(edge: Edge) -> float:
        return edge.half_depth - _sign(edge) * float(local[edge.index % 2])

    for edge in sorted(table.rect.edges(), key=depth_of):
        axis = edge.index % 2
        depth = depth_of(edge)
        along = abs(float(local[1 - axis]))
        gap = table.gap_z[edge.index]
        name = f"side {edge.index}"
        # An object seen up to near the gap's edge may go on behind the apron: as tall as
        # the gap at least (a camera sees under a low edge only what lies below its sight
        # line: a toy caged under a 0.10 m gap, seen sitting 0.9 m off, shows 0.05 m).
        seen_top = footprint.top_z
        hidden = seen_top >= gap - cfg.hidden_top_m
        if hidden or (seen_near and footprint.height_m < cfg.min_seen_m):
            seen_top = max(seen_top, gap)
        object_top = seen_top + cfg.lift_m
        if object_top > gap - cfg.object_margin_m:
            refused.append(
                f"{name}: the gap under it is {gap:.2f} m, the object {seen_top:.2f} m"
                f" tall (or more) needs {object_top + cfg.object_margin_m:.2f} m"
            )
            continue
        if along > edge.half_length - cfg.leg_clear_m:
            refused.append(f"{name}: the object is {edge.half_length - along:.2f} m from its end")
            continue
        heading = -edge.normal
        ways = approaches(footprint, heading, cfg.max_turn_rad, max_width_m)
        if not ways:
            refused.append(
                f"{name}: the object is {width_across(footprint, heading):.2f} m across for the"
                f" fingers (they take {max_width_m:.2f} m)"
            )
            continue
        best: tuple[float, float, float, float, float] | None = None
        for turn, width in ways:
            for short in cfg.short_of_middle_m:
                for tcp_ahead in cfg.tcp_ahead_m:
                    inside = depth - short * math.cos(turn)
                    clearance = reach_clearance(inside, gap, tcp_ahead, tcp_z, cfg, turn)
                    if clearance is not None and clearance >= 0.0:
                        best = (tcp_ahead, clearance, short, turn, width)
                        break
                if best is not None:
                    break
            if best is not None:
                break
        if best is None:
            turn = ways[0][0]
            turned = f", the hand turned {abs(turn):.2f} rad" if abs(turn) > 1e-6 else ""
            refused.append(
                f"{name}: the object lies {depth:.2f} m in, under a {gap:.2f} m gap: beyond"
                f" the level arm's reach ({_deepest(gap, tcp_z, cfg, turn):.2f} m in at most"
                f"{turned})"
            )
            continue
        tcp_ahead, clearance, short, turn, width = best
        yaw = math.atan2(float(heading[1]), float(heading[0]))
        approach = np.array([math.cos(yaw + turn), math.sin(yaw + turn)])
        left = np.array([-heading[1], heading[0]])
        tcp_xy = center - short * approach
        path = ArmPath(depth - short * math.cos(turn), tcp_ahead, turn, cfg.wrist_to_tcp_m)
        at_grasp, stretched = side_planes(path, cfg)
        # The base: straight in along the heading, the last `insert_m` along the approach
        # (the pads slide along the object's faces, not across them).
        insert = min(cfg.insert_m, (stretched - at_grasp) / max(math.cos(turn), 1e-6))
        grasp_xy = tcp_xy - tcp_ahead * heading - path.left_m * left
        pregrasp_xy = grasp_xy - insert * approach
        start_xy = pregrasp_xy - (stretched - at_grasp - insert * math.cos(turn)) * heading
        tcp_out = stretched - (short + radius + cfg.pull_clear_m)
        reaches.append(
            UnderReach(
                side=edge.index,
                gap_z=gap,
                depth_m=depth,
                tcp_ahead_m=tcp_ahead,
                tcp_z=tcp_z,
                tcp_xy=tcp_xy,
                approach_yaw=yaw + turn,
                tcp_left_m=path.left_m,
                width_m=width,
                start=SE2Pose(float(start_xy[0]), float(start_xy[1]), yaw),
                pregrasp=SE2Pose(float(pregrasp_xy[0]), float(pregrasp_xy[1]), yaw),
                grasp=SE2Pose(float(grasp_xy[0]), float(grasp_xy[1]), yaw),
                tcp_in_ahead_m=max(stretched - cfg.outside_m, cfg.min_tcp_ahead_m),
                tcp_out_ahead_m=max(tcp_out, cfg.min_tcp_ahead_m),
                back_off_m=max(cfg.min_tcp_ahead_m - tcp_out, 0.0) + cfg.stand_clear_m,
                arm_clearance_m=clearance,
            )
        )
    return ReachPlan(tuple(reaches), tuple(refused))


def width_across(footprint: Footprint, direction: ArrayLike) -> float:
    """The footprint's extent across a floor direction (what the fingers close on when
    the hand comes straight along it)."""
    unit = np.asarray(direction, dtype=np.float64).reshape(2)
    unit = unit / np.linalg.norm(unit)
    across = np.array([-unit[1], unit[0]])
    half = footprint.rect.half_extents
    return float(2.0 * np.sum(half * np.abs(footprint.rect.axes @ across)))


def _sign(edge: Edge) -> float:
    return 1.0 if edge.index < 2 else -1.0


def _deepest(gap_z: float, tcp_z: float, config: UnderTableConfig, turn_rad: float = 0.0) -> float:
    """How deep under a side with this gap the level arm reaches at most, its hand turned
    `turn_rad` (its TCP just short of the object's middle; for messages and docs)."""
    deepest = 0.0
    short = max(config.short_of_middle_m, default=0.0) * math.cos(turn_rad)
    for tcp_ahead in config.tcp_ahead_m:
        for depth in np.arange(0.0, 0.8, 0.01):
            clearance = reach_clearance(float(depth), gap_z, tcp_ahead, tcp_z, config, turn_rad)
            if clearance is not None and clearance >= 0.0:
                deepest = max(deepest, float(depth) + short)
    return deepest


def covering(table: Underside, footprint: Footprint, config: UnderTableConfig) -> Underside:
    """The table stretched along its axes to reach `leg_clear_m` past the object under it
    (and `band_m` more): a table seen from one side often shows only part of its length
    (the rest behind a sofa), yet the object seen under it lies under its top."""
    local = table.rect.local_xy(footprint.center_xy)
    low = -table.rect.half_extents.copy()
    high = table.rect.half_extents.copy()
    need = config.leg_clear_m + config.band_m
    low = np.minimum(low, local - need)
    high = np.maximum(high, local + need)
    center = table.rect.center_xy + ((low + high) / 2.0) @ table.rect.axes
    rect = Rectangle(center, table.rect.yaw, (high - low) / 2.0)
    return Underside(rect, table.top_z, table.gap_z)


def face_offset(
    points: ArrayLike, table: Underside, side: int, config: UnderTableConfig
) -> float | None:
    """How far out along its normal the side's face shows in `points` (world, from one
    frame taken in front of it) compared with the table's footprint: the median of the
    face's points between the gap's edge and the top, near the side and away from its
    ends. A frame's points and the object's, seen together, agree; the node's points
    gathered over the run carry the drift of every view. None without enough of them."""
    array = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    edge = table.rect.edges()[side]
    gap = table.gap_z[side]
    keep = (array[:, 2] >= gap - 0.02) & (array[:, 2] <= table.top_z - 0.005)
    relative = array[keep, :2] - edge.midpoint
    out = relative @ edge.normal
    along = np.abs(relative @ edge.direction)
    near = (np.abs(out) <= 2.0 * config.band_m) & (along <= edge.half_length - config.corner_m)
    if np.count_nonzero(near) < 10 * config.min_strips:
        return None
    return float(np.median(out[near]))


def shifted(table: Underside, side: int, offset_m: float) -> Underside:
    """The table moved `offset_m` out along the side's normal (its size kept)."""
    normal = table.rect.edges()[side].normal
    rect = Rectangle(
        table.rect.center_xy + offset_m * normal, table.rect.yaw, table.rect.half_extents
    )
    return Underside(rect, table.top_z, table.gap_z)


def completed(
    footprint: Footprint, viewer_xy: ArrayLike, thin_ratio: float = 0.6, max_depth_m: float = 0.12
) -> Footprint:
    """The object's footprint with its unseen depth filled in: seen from one side (from
    `viewer_xy`, a sitting camera under a table) a small object shows one face, a thin
    slab; it is taken as deep as it is wide (at most `max_depth_m`), its near face kept
    (what the fingers close on depends on its true depth, and a toy is about as deep as
    wide)."""
    rect = footprint.rect
    half = rect.half_extents.copy()
    thin = int(np.argmin(half))
    if half[thin] >= thin_ratio * half[1 - thin]:
        return footprint
    axis = rect.axes[thin]
    sight = rect.center_xy - np.asarray(viewer_xy, dtype=np.float64).reshape(2)
    away = axis if float(axis @ sight) >= 0.0 else -axis
    depth_half = max(min(half[1 - thin], max_depth_m / 2.0), half[thin])
    grow = depth_half - half[thin]
    half[thin] = depth_half
    center = rect.center_xy + grow * away
    return Footprint(
        Rectangle(center, rect.yaw, half), footprint.bottom_z, footprint.top_z, footprint.num_points
    )


def nearest_cluster(
    points: ArrayLike, center_xy: ArrayLike, link_m: float = 0.03
) -> NDArray[np.float64]:
    """The points (N x 3) of the cluster nearest `center_xy`: points within `link_m` of
    each other in the floor plane belong together. Under a table a region round the
    object may hold another beside it (a ball next to the toy)."""
    array = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(array) == 0:
        return array
    tree = cKDTree(array[:, :2])
    pairs = tree.query_pairs(link_m, output_type="ndarray")
    graph = coo_matrix(
        (np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(array), len(array))
    )
    _, labels = connected_components(graph, directed=False)
    nearest = int(np.argmin(np.linalg.norm(array[:, :2] - np.asarray(center_xy)[:2], axis=1)))
    return np.asarray(array[labels == labels[nearest]])
