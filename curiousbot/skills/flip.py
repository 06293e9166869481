"""`flip`: turn an upside-down box onto its side so that what it covered is in view.

Grounding: the box node's points give its footprint (an oriented rectangle) and its top
(`grasp_geometry`), refined from frames taken near it (frames, not perception steps: see
`GraspSession.observe`). The robot picks one top edge and a side to stand on: it parks
beside the box facing along that edge, so that the box, turned about the edge, swings out
sideways onto free floor (the graph and the depth it saw say what is free and what was
seen) and the floor it covered stays in view.

Motion (paper, Sec. III-D: "approaches the open box from above in a top-down pose, then
pushes the box down on its side"): the gripper comes down on the edge near its corner,
tilted towards the box so that its fingers close on the top and on the wall at once (a
pinch of the edge), lifts the box until, turning, it clears the floor and, over its old
footprint, whatever it covered (the base carries a box too large to lift that high out
first), turns it about the edge to just short of a quarter turn, moves it a little
further out, sets it down (until the floor blocks the hand), lets go, pulls the hand back
and backs off. A missed grasp is retried deeper, then shallower. A last look from a free
spot round the old footprint shows what the box covered and checks that its top is gone.
See docs/skills.md for the measurements behind each choice.
"""

from __future__ import annotations

import itertools
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.graph.node import NodeId
from curiousbot.graph.skill import Skill
from curiousbot.robots.base import Frame, MotionResult, SE2Pose
from curiousbot.skills.approach_pose import walk_lengths_m
from curiousbot.skills.base import FailureReason, SkillContext, SkillResult
from curiousbot.skills.grasp_clearance import Obstacles, turn_clear
from curiousbot.skills.grasp_clearance import body_rectangle as body_footprint
from curiousbot.skills.grasp_depth import covered_fraction, points_in, seen_free_fraction
from curiousbot.skills.grasp_geometry import Edge, Footprint, Rectangle, footprint_from_points
from curiousbot.skills.grasp_poses import (
    along_approach,
    axis_rotation,
    flipped_closing,
    raised,
    rotated_about,
    top_down_grasp,
    translated,
)
from curiousbot.skills.grasp_session import (
    GraspSession,
    arm_failure,
    base_failure,
    facing_pose,
    pose_along,
    route_around,
    route_length_m,
    same_place,
)

log = logging.getLogger(__name__)


class FlipConfig(BaseModel):
    """Distances (m) and angles (rad) of the flip skill; measured on the sim robot."""

    model_config = ConfigDict(extra="forbid")

    look_distance_m: float = Field(1.3, gt=0.0)  # base to box center for the close look
    body_front_m: float = Field(0.55, gt=0.0)  # base center to the front of the body
    front_clearance_m: float = Field(0.12, ge=0.0)  # body front to the box when parked
    base_inset_m: float = Field(0.15, ge=0.0)  # base center inside the edge's line, over the box
    staging_m: tuple[float, ...] = (0.5, 0.3, 0.15)  # last stretch, straight along the edge
    grasp_from_corner_m: float = Field(0.08, ge=0.0)  # along the edge from its near corner
    grasp_tilt_rad: float = Field(math.pi / 4, ge=0.0, le=math.pi / 2)  # pinch on the bisector
    grasp_depths_m: tuple[float, ...] = (0.035, 0.06, 0.015)  # TCP past the edge; retries
    pregrasp_m: float = Field(0.1, gt=0.0)  # back along the approach before going in
    lift_clearance_m: float = Field(0.05, ge=0.0)  # box above the floor while it turns
    hidden_height_m: float = Field(0.25, gt=0.0)  # what a box hides is this tall at most
    hidden_clearance_m: float = Field(0.03, ge=0.0)  # the box passes this far above it
    min_lift_m: float = Field(0.05, ge=0.0)
    max_pivot_z_m: float = Field(0.78, gt=0.0)  # highest the hand turns a box (arm's reach)
    carry_steps_m: tuple[float, ...] = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)  # base moved outwards
    turn_rad: float = Field(1.4, gt=0.0, le=math.pi)  # short of a quarter: it tips outwards
    turn_step_rad: float = Field(0.35, gt=0.0)  # waypoints of the turn (each stops to settle)
    fine_turn_step_rad: float = Field(0.1, gt=0.0)  # from where a waypoint was out of reach
    min_turn_rad: float = Field(1.2, gt=0.0)  # a turn stopped before this failed (at 1.05
    # rad the crate rocked back onto its rim, upside down)
    shift_out_m: float = Field(0.04, ge=0.0)  # further out before setting it down
    place_press_m: float = Field(0.04, ge=0.0)  # aim this far into the floor: set down
    landing_margin_m: float = Field(0.04, ge=0.0)  # free floor around where it lands
    blocked_points: int = Field(3, ge=1)  # this many obstacle points make a place taken
    body_margin_m: float = Field(0.05, ge=0.0)  # free floor around the parked body
    body_half_width_m: float = Field(0.25, gt=0.0)
    body_rear_m: float = Field(0.55, gt=0.0)
    walk_margin_m: float = Field(0.25, ge=0.0)  # between body and box when walking round it
    side_look_rad: float = Field(0.7, ge=0.0)  # extra views this far left and right
    unseen_cost: float = Field(4.0, ge=0.0)  # per region no view saw free, as metres walked
    # the base turned about the grasp point (only towards the box side: the arm's reach)
    yaw_offsets_rad: tuple[float, ...] = (0.0, 0.3, -0.3, 0.55, -0.55)
    yaw_offset_cost: float = Field(1.0, ge=0.0)  # per radian, as metres walked
    max_reach_ahead_m: float = Field(0.84, gt=0.0)  # grasp point from the base, forward
    max_reach_aside_m: float = Field(0.3, gt=0.0)  # ... and sideways
    max_away_box_height_m: float = Field(0.3, gt=0.0)  # the base turned away: low boxes only
    max_away_reach_m: float = Field(0.78, gt=0.0)  # ... held this near
    back_off_m: float = Field(0.35, ge=0.0)  # after a failure
    max_plans: int = Field(3, ge=1)  # walks tried before giving up
    max_refusals: int = Field(8, ge=0)  # staging poses the navigator refused (nothing moved)
    reveal_look_distance_m: float = Field(1.3, gt=0.0)
    extra_reveal_looks: int = Field(1, ge=0)
    reveal_seen_free: float = Field(0.6, ge=0.0, le=1.0)  # of the body's floor, to look from
    refine_margin_m: float = Field(0.08, ge=0.0)  # depth this far around the node is the box
    refine_min_points: int = Field(200, ge=3)
    still_there_cover: float = Field(0.5, ge=0.0, le=1.0)  # top still seen over this share
    rocked_search_m: float = Field(0.2, ge=0.0)  # a box that rocked back lands this near
    rocked_band_m: float = Field(0.03, gt=0.0)  # its top within this of the old top's height


@dataclass(frozen=True)
class FlipPlan:
    """Where to stand and how to hold the box (world frame)."""

    edge: Edge
    heading: NDArray[np.float64]  # unit floor vector the robot faces (along the edge)
    corner_m: NDArray[np.float64]  # the grasp point on the top edge (x, y, z)
    base: SE2Pose
    staging: SE2Pose
    landing: Rectangle  # where the box comes down
    turn_axis: NDArray[np.float64]  # +angle swings the box out and down
    cost: float
    route: tuple[SE2Pose, ...] = ()  # the walk to `staging`, round the box
    carry_m: float = 0.0  # the base carries the lifted box this far outwards before the turn
    yaw_offset: float = 0.0  # the base turned this far from the edge's direction
    walk_m: float = 0.0  # the walk to `staging` in `cost` (estimated, then the navigator's)

    @property
    def outward(self) -> NDArray[np.float64]:
        return np.array([self.edge.normal[0], self.edge.normal[1], 0.0])

    def grasp_pose(self, depth_m: float, tilt_rad: float) -> NDArray[np.float64]:
        """The pinch: top-down on the edge, tilted towards the box, `depth_m` past the edge
        along the approach; the twin whose x axis points back to the robot (the arm's
        natural wrist roll for a hand reaching forward)."""
        pose = top_down_grasp(self.corner_m, self.edge.normal_yaw)
        if float(pose[:2, 0] @ self.heading) > 0.0:
            pose = flipped_closing(pose)
        pose = rotated_about(pose, self.corner_m, self.turn_axis, -tilt_rad)
        return along_approach(pose, depth_m)


def flip_plan(
    footprint: Footprint, edge: Edge, side: float, config: FlipConfig, yaw_offset: float = 0.0
) -> FlipPlan:
    """The geometry of flipping about `edge` with the robot facing `side` x its direction,
    its base turned by `yaw_offset` about the grasp point (to fit between obstacles)."""
    normal = edge.normal
    axis = np.array([normal[1], -normal[0], 0.0])  # n x z: turns -n towards -z
    heading = side * edge.direction
    near_corner = edge.midpoint - edge.half_length * heading
    along = min(config.grasp_from_corner_m, edge.half_length)
    grasp_xy = near_corner + along * heading
    ahead = along + config.body_front_m + config.front_clearance_m
    base_xy = grasp_xy - ahead * heading - config.base_inset_m * normal
    c, s = math.cos(yaw_offset), math.sin(yaw_offset)
    base_xy = grasp_xy + np.array([[c, -s], [s, c]]) @ (base_xy - grasp_xy)
    yaw = math.atan2(heading[1], heading[0]) + yaw_offset
    base = SE2Pose(float(base_xy[0]), float(base_xy[1]), yaw)
    if yaw_offset:  # a turned body swings a front corner towards the box: move it clear
        base = _clear_of_box(footprint, base, grasp_xy, -normal, config, yaw_offset)
    out = footprint.height_m + config.shift_out_m
    landing = Rectangle.along(
        edge.midpoint + (out / 2.0) * normal,
        normal,
        out / 2.0 + config.landing_margin_m,
        edge.half_length + config.landing_margin_m,
    )
    corner = np.array([grasp_xy[0], grasp_xy[1], footprint.top_z])
    staging = pose_along(base, -config.staging_m[0])
    plan = FlipPlan(edge, heading, corner, base, staging, landing, axis, 0.0, yaw_offset=yaw_offset)
    pivot = plan.grasp_pose(config.grasp_depths_m[0], config.grasp_tilt_rad)[:3, 3]
    for carry in config.carry_steps_m:
        if pivot[2] + lift_for(footprint, plan, pivot, carry, config) <= config.max_pivot_z_m:
            break
    return replace(plan, carry_m=carry)


def _clear_of_box(
    footprint: Footprint,
    base: SE2Pose,
    grasp_xy: NDArray[np.float64],
    inward: NDArray[np.float64],
    config: FlipConfig,
    yaw_offset: float = 0.0,
) -> SE2Pose:
    """`base` stepped back and away from the box side until the body clears the box,
    keeping the grasp point within the arm's reach; `base` itself if nothing works."""
    outline = rectangle_outline(footprint.rect)
    heading = np.array([math.cos(base.yaw), math.sin(base.yaw)])
    left = np.array([-heading[1], heading[0]])
    away = -math.copysign(1.0, float(left @ inward))  # +1: the box is on the right
    # turned away from the box side, the arm reaches less far forward
    reach = config.max_reach_ahead_m if yaw_offset * away <= 0.0 else config.max_away_reach_m
    moves = [(back, aside) for back in np.arange(0.0, 0.16, 0.03) for aside in (0.0, 0.05, 0.1)]
    for back, aside in sorted(moves, key=lambda move: move[0] + move[1]):
        moved = pose_along(base, -back, away * aside)
        offset = grasp_xy - np.array([moved.x, moved.y])
        ahead, lateral = float(offset @ heading), float(offset @ left)
        if ahead > reach or abs(lateral) > config.max_reach_aside_m:
            continue
        if not np.any(body_rectangle(moved, config).contains(outline)):
            return moved
    return base


def lift_for(
    footprint: Footprint,
    plan: FlipPlan,
    pivot_m: NDArray[np.float64],
    carry_m: float,
    config: FlipConfig,
) -> float:
    """The lift the config asks for a grasp at `pivot_m` and a carry of `carry_m`."""
    angles = np.linspace(0.0, config.turn_rad, max(2, math.ceil(config.turn_rad / 0.05) + 1))
    hidden = min(footprint.top_z, footprint.bottom_z + config.hidden_height_m)
    need = lift_needed_m(
        footprint,
        plan,
        pivot_m,
        angles,
        config.lift_clearance_m,
        hidden + config.hidden_clearance_m,
        carry_m,
    )
    return max(config.min_lift_m, need)


def body_rectangle(pose: SE2Pose, config: FlipConfig) -> Rectangle:
    """The floor the robot's body covers at `pose`, with the margin."""
    return body_footprint(
        pose,
        config.body_front_m,
        config.body_rear_m,
        config.body_half_width_m,
        config.body_margin_m,
    )


def back_off_room_m(session: GraspSession, config: FlipConfig) -> float:
    """How far (of `back_off_m`, in quarters) the base can back straight off after a
    failure with the body clear of the voxel map's walls (`turn_clear`): backing the full
    0.35 m from a box parked near the room's edge drove the rear into the north wall
    (flip_boxes seed 5, 342 N)."""
    here = session.base_pose()
    for fraction in (1.0, 0.75, 0.5, 0.25):
        distance = fraction * config.back_off_m
        if turn_clear(session.context, here, pose_along(here, -distance), config):
            return distance
    return 0.0


def detour_radius_m(footprint: Footprint, config: FlipConfig) -> float:
    """How far the base keeps from the box's center when walking round it."""
    return footprint.rect.radius_m + config.body_half_width_m + config.walk_margin_m


def plan_flip(
    footprint: Footprint,
    robot_xy: NDArray[np.float64],
    obstacles: Obstacles,
    config: FlipConfig | None = None,
    views: Sequence[tuple[Frame, NDArray[np.float64]]] = (),
) -> list[FlipPlan]:
    """Every way to flip the box (4 edges x 2 sides), best first.

    Plans that park the body where something stands are left out; a landing place that
    is taken costs more than any walk (the box would hit what is there); floor that no
    view saw (`views`: behind the box, out of sight) costs as a long walk; among the rest
    the shorter walk (round the box, see `route_around`) and the roomier landing win.
    """
    config = config or FlipConfig()
    plans: list[FlipPlan] = []
    radius = detour_radius_m(footprint, config)
    outline = rectangle_outline(footprint.rect)
    candidates = [
        (edge, side, offset)
        for edge in footprint.edges()
        for side in (1.0, -1.0)
        for offset in config.yaw_offsets_rad
    ]
    for edge, side, offset in candidates:
        heading = side * edge.direction
        # The arm reaches the turn with the base turned towards the box side (0.6 rad
        # worked), away from it only for a low box held near (0.6 rad worked 0.75 m ahead
        # for a 0.22 m box, failed for a 0.42 m one and 0.84 m ahead).
        box_left = float(np.array([-heading[1], heading[0]]) @ -edge.normal)
        away = offset * math.copysign(1.0, box_left) < 0.0
        if away and footprint.height_m > config.max_away_box_height_m:
            continue
        plan = flip_plan(footprint, edge, side, config, offset)
        carried = SE2Pose(
            plan.base.x + plan.carry_m * float(edge.normal[0]),
            plan.base.y + plan.carry_m * float(edge.normal[1]),
            plan.base.yaw,
        )
        bodies = [body_rectangle(pose, config) for pose in (plan.base, carried)]
        if any(obstacles.count_in(body) >= config.blocked_points for body in bodies):
            continue
        if any(np.any(body.contains(outline)) for body in bodies):
            continue  # the turned body would touch the box itself
        for back in config.staging_m:  # the longest straight stretch that is free
            staging = pose_along(plan.base, -back)
            if obstacles.count_in(body_rectangle(staging, config)) < config.blocked_points:
                break
        else:
            continue
        plan = replace(plan, staging=staging)
        bodies.append(body_rectangle(staging, config))
        walks: list[tuple[float, tuple[SE2Pose, ...]]] = []
        for way in (1, -1):
            poses = route_around(robot_xy, plan.staging, footprint.center_xy, radius, way=way)
            walk_m = route_length_m(robot_xy, poses)
            points = [robot_xy, *[np.array([p.x, p.y]) for p in poses]]
            for a, b in itertools.pairwise(points):
                if obstacles.segment_blocked(a, b, config.body_half_width_m):
                    walk_m += 3.0  # a detour for the navigator, a bump for a straight drive
            walks.append((walk_m, tuple(poses)))
        walk_m, route = min(walks, key=lambda walk: walk[0])
        cost = walk_m
        if obstacles.count_in(plan.landing) >= config.blocked_points:
            cost += 10.0
        cost -= 2.0 * obstacles.clearance_m(plan.landing, limit_m=0.3)
        cost += config.yaw_offset_cost * abs(offset)
        if views:
            for region in (*bodies, plan.landing):
                cost += config.unseen_cost * (1.0 - seen_free_fraction(views, region))
        plans.append(replace(plan, cost=float(cost), route=route, walk_m=float(walk_m)))
    plans.sort(key=lambda plan: plan.cost)
    return plans


def routed_plans(
    plans: Sequence[FlipPlan],
    staging_walk_m: Sequence[float | None],
    base_walk_m: Sequence[float | None],
) -> list[FlipPlan]:
    """The plans whose staging pose and base the navigator can reach (its path lengths
    from where the robot is; None: no way there, or no room for the body), best first,
    their estimated walk replaced by the navigator's. Finding that out from `go_to` cost a
    refused walk per plan and, with few plans, the skill (flip_boxes seed 14: the one plan
    left stood where a cup left no room for the body)."""
    routed = []
    for plan, staging_m, base_m in zip(plans, staging_walk_m, base_walk_m, strict=True):
        if staging_m is None or base_m is None:
            continue
        routed.append(replace(plan, cost=plan.cost - plan.walk_m + staging_m, walk_m=staging_m))
    routed.sort(key=lambda plan: plan.cost)
    return routed


def rectangle_outline(rect: Rectangle, spacing_m: float = 0.02) -> NDArray[np.float64]:
    """Points along a rectangle's sides, `spacing_m` apart (N x 2)."""
    corners = rect.corners()
    chunks = []
    for a, b in itertools.pairwise([*corners, corners[0]]):
        count = max(2, math.ceil(float(np.linalg.norm(b - a)) / spacing_m))
        t = np.linspace(0.0, 1.0, count, endpoint=False)[:, None]
        chunks.append(a + t * (b - a))
    return np.concatenate(chunks)


def matching_plan(footprint: Footprint, plan: FlipPlan, config: FlipConfig) -> FlipPlan:
    """The same plan (the edge facing the same way, the same heading) on a refined footprint."""
    edge = max(footprint.edges(), key=lambda e: float(e.normal @ plan.edge.normal))
    side = 1.0 if float(edge.direction @ plan.heading) >= 0.0 else -1.0
    refined = flip_plan(footprint, edge, side, config, plan.yaw_offset)
    back = math.hypot(plan.staging.x - plan.base.x, plan.staging.y - plan.base.y)
    staging = pose_along(refined.base, -back)
    return replace(refined, cost=plan.cost, route=plan.route, staging=staging)


def box_section_m(footprint: Footprint, plan: FlipPlan, samples: int = 8) -> NDArray[np.float64]:
    """The outline of the box's cross-section through the grasp point, across the edge
    (world points, N x 3): the top, the far wall, the bottom rim and the near wall."""
    width = 2.0 * plan.edge.half_depth
    height = footprint.height_m
    corner = plan.corner_m
    inward = -plan.outward
    down = np.array([0.0, 0.0, -1.0])
    square = [corner, corner + width * inward, corner + width * inward + height * down]
    square.append(corner + height * down)
    t = np.linspace(0.0, 1.0, samples, endpoint=False)[:, None]
    return np.concatenate(
        [a + t * (b - a) for a, b in zip(square, square[1:] + square[:1], strict=True)]
    )


def turned_points(
    points: NDArray[np.float64],
    pivot_m: NDArray[np.float64],
    axis: NDArray[np.float64],
    angle: float,
) -> NDArray[np.float64]:
    """World points carried by a rotation of `angle` about the line through `pivot_m`."""
    rotation = axis_rotation(axis, angle)
    return np.asarray((points - pivot_m) @ rotation.T + pivot_m)


def lift_needed_m(
    footprint: Footprint,
    plan: FlipPlan,
    pivot_m: NDArray[np.float64],
    angles: NDArray[np.float64],
    floor_clearance_m: float,
    hidden_top_m: float,
    carry_m: float = 0.0,
) -> float:
    """How far to lift the grasped box before turning it (after carrying it `carry_m`
    outwards) so that, at every angle, it stays `floor_clearance_m` above the floor and,
    over its old footprint, above `hidden_top_m`: the swinging walls would sweep away what
    the box covered otherwise. Carrying it first takes it above `hidden_top_m` too."""
    section = box_section_m(footprint, plan)
    need = 0.0
    for angle in angles:
        moved = turned_points(section, pivot_m, plan.turn_axis, float(angle))
        need = max(need, footprint.bottom_z + floor_clearance_m - float(moved[:, 2].min()))
        out = (moved[:, :2] - plan.corner_m[:2]) @ plan.edge.normal + carry_m
        over = moved[out <= floor_clearance_m, 2]
        if len(over):
            need = max(need, hidden_top_m - float(over.min()))
    if carry_m > 0.0:  # upside down over the footprint while it is carried
        need = max(need, hidden_top_m - float(section[:, 2].min()))
    return need


def lowest_point_m(
    footprint: Footprint, plan: FlipPlan, pivot_m: NDArray[np.float64], angle_rad: float
) -> float:
    """Height of the lowest point of the box turned by `angle_rad` about the line through
    `pivot_m` along the turn axis (the box held as grasped at its corner)."""
    moved = turned_points(box_section_m(footprint, plan), pivot_m, plan.turn_axis, angle_rad)
    return float(moved[:, 2].min())


class FlipProgram:
    """The `flip` skill program (see module docstring)."""

    skill = Skill.FLIP

    def __init__(self, config: FlipConfig | None = None) -> None:
        self.config = config or FlipConfig()

    def run(self, context: SkillContext, node_id: NodeId) -> SkillResult:
        session = GraspSession(context, self.skill, node_id)
        result = self._run(session)
        if session.holding or session.arm_out:  # every path should have stowed already
            session.make_safe(back_off_m=0.0)
        return result

    # -- the program -------------------------------------------------------------------------
    def _footprint(self, session: GraspSession) -> Footprint | None:
        graph = session.context.graph
        if session.node_id not in graph:
            return None
        return footprint_from_points(graph.node(session.node_id).points)

    def _run(self, session: GraspSession) -> SkillResult:
        cfg = self.config
        footprint = self._footprint(session)
        if footprint is None:
            return session.failed(
                FailureReason.TARGET_LOST, f"box {session.node_id!r} has no usable points"
            )
        moved, look = session.walk_up(footprint.center_xy, cfg.look_distance_m)
        if not moved.success:
            return session.failed(base_failure(moved), f"could not walk up: {moved.message}")
        session.observe()
        footprint = self._refined(session, footprint)
        for offset in (cfg.side_look_rad, -cfg.side_look_rad) if cfg.side_look_rad else ():
            side_view = SE2Pose(look.x, look.y, look.yaw + offset)
            if not turn_clear(session.context, look, side_view, cfg):
                log.info(
                    "flip %r: no room to turn %.2f rad for a side look", session.node_id, offset
                )
                continue
            session.drive(side_view)
            session.observe()
        session.measures["box_height_m"] = round(footprint.height_m, 3)
        log.info(
            "flip %r: footprint %s m at %s, yaw %.3f, top %.3f m (%d points)",
            session.node_id,
            np.round(footprint.size_m, 3),
            np.round(footprint.center_xy, 3),
            footprint.rect.yaw,
            footprint.top_z,
            footprint.num_points,
        )
        obstacles = Obstacles.gather(
            session.context.graph,
            session.view_pairs(),
            exclude_nodes=(session.node_id,),
            exclude_regions=(footprint.rect.grown(0.05),),
        )
        here = session.base_pose()
        plans = plan_flip(
            footprint, np.array([here.x, here.y]), obstacles, cfg, session.view_pairs()
        )
        if not plans:
            return session.failed(
                FailureReason.UNREACHABLE,
                f"no free side to turn box {session.node_id!r} onto (or to stand at)",
            )
        context = session.context
        routed = routed_plans(
            plans,
            walk_lengths_m(context, [plan.staging for plan in plans]),
            walk_lengths_m(context, [plan.base for plan in plans], ignore=(session.node_id,)),
        )
        session.measures["plans"] = len(plans)
        session.measures["plans_reachable"] = len(routed)
        if not routed:
            return session.failed(
                FailureReason.UNREACHABLE,
                f"the navigator finds no way to any of the {len(plans)} places to stand at"
                f" box {session.node_id!r}",
            )
        plans = routed
        parked = self._park(session, footprint, plans)
        if isinstance(parked, SkillResult):
            return parked
        footprint, plan = parked
        grasped = self._grasp(session, plan)
        if isinstance(grasped, SkillResult):
            return grasped
        turned = self._turn_and_set_down(session, footprint, plan, grasped)
        if isinstance(turned, SkillResult):
            return turned
        session.open_gripper()
        session.retract_hand()
        # Back the way the robot came in (the stretch from the staging pose is known free).
        session.back_off(math.hypot(plan.staging.x - plan.base.x, plan.staging.y - plan.base.y))
        session.stow()
        return self._reveal(session, footprint, plan, obstacles, look)

    def _park(
        self, session: GraspSession, footprint: Footprint, plans: list[FlipPlan]
    ) -> tuple[Footprint, FlipPlan] | SkillResult:
        """Walk to a plan's staging pose (the navigator plans round the box and what else it
        knows), refine the box from there and park. A goal the navigator refuses outright
        (no path, no room for the body: nothing moved) costs a plan query, so up to
        `max_refusals` of those are passed over; a walk or a parking that moves and fails
        falls back on the next plan (up to `max_plans`), from where the robot got to."""
        cfg = self.config
        moved = MotionResult(False, "no plan tried")
        tried: list[SE2Pose] = []
        refused: set[tuple[int, bool]] = set()  # edge and heading of refused stagings
        walks = refusals = 0
        for plan in plans:
            if walks >= cfg.max_plans or refusals >= cfg.max_refusals:
                break
            approach = (plan.edge.index, bool(plan.heading @ plan.edge.direction > 0.0))
            if approach in refused or any(same_place(plan.staging, o) for o in tried):
                continue  # the walk there failed already (the base only turned a little)
            tried.append(plan.staging)
            log.info(
                "flip %r: edge %d, heading %.2f rad, grasp at %s, cost %.2f",
                session.node_id,
                plan.edge.index,
                plan.base.yaw,
                np.round(plan.corner_m, 3),
                plan.cost,
            )
            moved = session.go_to(plan.staging)
            if not moved.success:
                if moved.duration_s <= 0.0:  # the navigator searched round it already
                    refused.add(approach)
                    refusals += 1
                else:
                    walks += 1
                log.info("flip %r: walk failed (%s); next plan", session.node_id, moved.message)
                continue
            walks += 1
            # From here the box is in view, near and ahead: refine it once more, in the
            # frame the robot acts from (the walk round it drifted the odometry).
            session.observe()
            nearer = self._refined(session, footprint)
            refined_plan = matching_plan(nearer, plan, cfg)
            moved = session.go_to(refined_plan.base, ignore=(session.node_id,))
            if moved.success:
                session.close_in(refined_plan.base)  # parked short, the arm may not reach the turn
                return nearer, refined_plan
            log.info("flip %r: parking failed (%s); next plan", session.node_id, moved.message)
            session.back_off(math.hypot(plan.staging.x - plan.base.x, plan.staging.y - plan.base.y))
        return session.failed(base_failure(moved), f"could not reach the box: {moved.message}")

    def _grasp(self, session: GraspSession, plan: FlipPlan) -> NDArray[np.float64] | SkillResult:
        """Pinch the edge; retry other depths. Returns the grasp pose or a failed result."""
        cfg = self.config
        session.open_gripper()
        last = "no grasp tried"
        for depth in cfg.grasp_depths_m:
            grasp = plan.grasp_pose(depth, cfg.grasp_tilt_rad)
            pre = along_approach(grasp, -cfg.pregrasp_m)
            reached = session.reach(pre)
            if not reached.success:
                if arm_failure(reached) is FailureReason.UNREACHABLE:
                    session.make_safe(back_off_m=back_off_room_m(session, cfg))
                    return session.failed(
                        FailureReason.UNREACHABLE, f"cannot reach the edge: {reached.message}"
                    )
                last = f"pre-grasp {reached.message}"
            session.move_arm(grasp)  # blocked is expected: the fingers touch the box first
            closed = session.close_gripper()
            session.measures["grasp_width_m"] = round(closed.width_m, 4)
            if closed.holding:
                session.measures["grasp_depth_m"] = depth
                return grasp
            last = f"closed on nothing at depth {depth:.3f} m"
            log.info("flip %r: %s; retrying", session.node_id, last)
            session.open_gripper()
            session.move_arm(pre)
        session.make_safe(back_off_m=back_off_room_m(session, cfg))
        return session.failed(FailureReason.NO_GRASP, f"{last} after {session.attempts} attempts")

    def _turn_and_set_down(
        self,
        session: GraspSession,
        footprint: Footprint,
        plan: FlipPlan,
        grasp: NDArray[np.float64],
    ) -> SkillResult | None:
        cfg = self.config
        lift_m = lift_for(footprint, plan, grasp[:3, 3], plan.carry_m, cfg)
        lifted = raised(grasp, lift_m)
        reached = session.move_arm(lifted)
        session.measures["lift_m"] = round(lift_m, 3)
        if not reached.success:
            session.make_safe(back_off_m=back_off_room_m(session, cfg))
            return session.failed(arm_failure(reached), f"lift stopped: {reached.message}")
        if plan.carry_m > 0.0:  # the base takes the box out over free floor first
            here = session.base_pose()
            offset = plan.carry_m * plan.edge.normal
            carried = session.drive(SE2Pose(here.x + offset[0], here.y + offset[1], here.yaw))
            session.measures["carried_m"] = plan.carry_m
            if not carried.success:
                log.info("flip %r: carry stopped: %s", session.node_id, carried.message)
            lifted = session.gripper_pose()
        pivot = lifted[:3, 3]
        turned = 0.0
        step_rad = cfg.turn_step_rad
        while turned < cfg.turn_rad - 1e-9:
            angle = min(cfg.turn_rad, turned + step_rad)
            step = session.move_arm(rotated_about(lifted, pivot, plan.turn_axis, angle))
            if not step.success:
                log.info(
                    "flip %r: turn stopped at %.2f rad: %s", session.node_id, angle, step.message
                )
                if step_rad > cfg.fine_turn_step_rad + 1e-9:
                    step_rad = cfg.fine_turn_step_rad  # the arm's reach ends in between
                    continue
                break
            turned = angle
        session.measures["turned_rad"] = round(turned, 3)
        held = rotated_about(lifted, pivot, plan.turn_axis, turned)
        out = translated(held, cfg.shift_out_m * plan.outward)
        if turned >= cfg.min_turn_rad and session.move_arm(out).success:
            held = out
        # Set it down: lower until the floor stops the box (a blocked motion is the contact).
        grasped_at = grasp[:3, 3]  # the box's section is known relative to the grasp
        box_low = lowest_point_m(footprint, plan, grasped_at, turned) - grasped_at[2] + held[2, 3]
        drop = box_low - footprint.bottom_z + cfg.place_press_m
        session.move_arm(raised(held, -max(0.0, drop)))
        if turned < cfg.min_turn_rad:
            session.make_safe(back_off_m=back_off_room_m(session, cfg))
            return session.failed(
                FailureReason.BLOCKED, f"the turn stopped at {turned:.2f} rad of {cfg.turn_rad:.2f}"
            )
        return None

    def _refined(self, session: GraspSession, footprint: Footprint) -> Footprint:
        """The footprint from the last (near) view's depth around the node: one view, in
        the pose the robot acts from, without the pose errors fused into the node."""
        cfg = self.config
        points = points_in(
            session.view_pairs()[-1:],
            footprint.rect.grown(cfg.refine_margin_m),
            footprint.bottom_z + 0.02,
            footprint.top_z + cfg.refine_margin_m,
        )
        refined = footprint_from_points(points, floor_z=footprint.bottom_z)
        if refined is None or len(points) < cfg.refine_min_points:
            return footprint
        return refined

    def _top_cover(self, session: GraspSession, footprint: Footprint) -> float:
        """How much of the box's top the last view sees where the box stood."""
        points = points_in(
            session.view_pairs()[-1:],
            footprint.rect.grown(-0.03),
            footprint.top_z - 0.05,
            footprint.top_z + 0.05,
        )
        return covered_fraction(points, footprint.rect.grown(-0.03))

    def _top_nearby(self, session: GraspSession, footprint: Footprint) -> float:
        """How much of the box's top (as a share of its own area) the last view sees at
        the old top's height round where it stood, other nodes left out. A turn stopped
        at 1.05 rad let a crate rock back onto its rim 0.18 m away, upside down still:
        its top was gone from the old footprint, not from the room. On its side, only
        the box's walls cross that height."""
        cfg = self.config
        area = footprint.rect.grown(cfg.rocked_search_m)
        points = points_in(
            session.view_pairs()[-1:],
            area,
            footprint.top_z - cfg.rocked_band_m,
            footprint.top_z + cfg.rocked_band_m,
        )
        graph = session.context.graph
        for node in graph.non_root_nodes():
            if node.id == session.node_id or not node.has_bounds or not len(points):
                continue
            assert node.bounds_min is not None and node.bounds_max is not None
            lo, hi = node.bounds_min[:2] - 0.02, node.bounds_max[:2] + 0.02
            points = points[~np.all((points[:, :2] >= lo) & (points[:, :2] <= hi), axis=1)]
        top_area = float(np.prod(footprint.rect.size_m))
        seen = covered_fraction(points, area) * float(np.prod(area.size_m))
        return seen / top_area if top_area > 0.0 else 0.0

    def _reveal_pose(
        self,
        session: GraspSession,
        before: Footprint,
        plan: FlipPlan,
        obstacles: Obstacles,
        first_look: SE2Pose,
    ) -> SE2Pose:
        """Where to look from at what the box covered: near where the robot is, on free
        floor, with the box where it landed out of the line of sight; else where the
        robot first looked from (it stood there)."""
        cfg = self.config
        here = session.base_pose()
        center = before.center_xy
        candidates = [
            facing_pose(center, np.array([here.x, here.y]), cfg.reveal_look_distance_m),
            first_look,
        ]
        for angle in (0.6, -0.6, 1.2, -1.2, 1.8, -1.8, math.pi):
            bearing = math.atan2(here.y - center[1], here.x - center[0]) + angle
            away = center + np.array([math.cos(bearing), math.sin(bearing)])
            candidates.append(facing_pose(center, away, cfg.reveal_look_distance_m))
        for pose in candidates:
            body = body_rectangle(pose, cfg)
            if obstacles.count_in(body) >= cfg.blocked_points or np.any(
                body.contains(rectangle_outline(plan.landing))
            ):
                continue
            if seen_free_fraction(session.view_pairs(), body) < cfg.reveal_seen_free:
                continue  # out of sight: maybe a wall, maybe outside the room
            camera = np.array([pose.x, pose.y]) + cfg.body_front_m * np.array(
                [math.cos(pose.yaw), math.sin(pose.yaw)]
            )
            sight = camera + np.linspace(0.0, 1.0, 20)[:, None] * (center - camera)
            if not np.any(plan.landing.grown(cfg.landing_margin_m).contains(sight)):
                return pose
        return first_look

    def _reveal_route(
        self,
        session: GraspSession,
        before: Footprint,
        plan: FlipPlan,
        obstacles: Obstacles,
        goal: SE2Pose,
    ) -> list[SE2Pose]:
        """The shorter way round the old footprint to `goal` whose stops keep the body off
        the landed box and what the graph knew; none if neither way does. Round the
        landing side, the detour led the robot between the landed box and a wall, where no
        walk could start from again (flip_boxes seed 8)."""
        cfg = self.config
        here = session.base_pose()
        here_xy = np.array([here.x, here.y])
        radius = detour_radius_m(before, cfg) + 0.5 * before.height_m
        landed = rectangle_outline(plan.landing.grown(cfg.landing_margin_m))
        best: tuple[float, list[SE2Pose]] | None = None
        for way in (1, -1):
            route = route_around(here_xy, goal, before.center_xy, radius, way=way)
            bodies = [body_rectangle(pose, cfg) for pose in route[:-1]]
            if any(
                obstacles.count_in(body) >= cfg.blocked_points or np.any(body.contains(landed))
                for body in bodies
            ):
                continue
            length = route_length_m(here_xy, route)
            if best is None or length < best[0]:
                best = (length, route)
        return [] if best is None else best[1]

    def _reveal(
        self,
        session: GraspSession,
        before: Footprint,
        plan: FlipPlan,
        obstacles: Obstacles,
        first_look: SE2Pose,
    ) -> SkillResult:
        """Look at where the box stood; check from the depth that its top is gone."""
        cfg = self.config
        cover_before = self._top_cover(session, before)
        goal = self._reveal_pose(session, before, plan, obstacles, first_look)
        # Round what the box covered (not yet seen, so not an obstacle to any planner).
        route = self._reveal_route(session, before, plan, obstacles, goal)
        if route:
            session.walk(route)
        else:  # no way round that keeps off the landed box: turn to it from here
            here = session.base_pose()
            distance = math.hypot(*(before.center_xy - [here.x, here.y]))
            session.drive(facing_pose(before.center_xy, (here.x, here.y), distance))
        session.look()
        cover_after = self._top_cover(session, before)
        for _ in range(cfg.extra_reveal_looks):  # a small object is missed now and then
            session.look()
        session.measures["top_cover_before"] = round(cover_before, 3)
        session.measures["top_cover_after"] = round(cover_after, 3)
        after = self._footprint(session)
        if after is not None:
            shift = float(np.linalg.norm(after.center_xy - before.center_xy))
            session.measures["box_moved_m"] = round(shift, 3)
        if cover_before > 0.2 and cover_after > cfg.still_there_cover * cover_before:
            return session.failed(
                FailureReason.SLIPPED,
                f"box {session.node_id!r} still stands where it was (its top seen over"
                f" {cover_after:.0%} of the footprint, {cover_before:.0%} before)",
                moved=(session.node_id,),
            )
        nearby = self._top_nearby(session, before)
        session.measures["top_nearby"] = round(nearby, 3)
        if cover_before > 0.2 and nearby > cfg.still_there_cover * cover_before:
            return session.failed(
                FailureReason.SLIPPED,
                f"box {session.node_id!r} rocked back upside down (a top at its height seen"
                f" round where it stood, {nearby:.0%} of its area)",
                moved=(session.node_id,),
            )
        return session.succeeded("box turned onto its side", moved=(session.node_id,))
