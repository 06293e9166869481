"""`lift`: take a cloth off what it covers: grasp it near its middle, lift, carry it aside.

Grounding: the cloth node's points give its footprint (`grasp_geometry`); a frame from
near (a frame, not a perception step: see `GraspSession.observe`) gives the grasp point,
the crest of the drape where the cloth lies over something, else its middle. The robot
picks where to stand and the side to carry the cloth to: the cloth's footprint moved
that far must lie on free floor (the graph and the depth say what is there; a cloth
dropped on another object would hide it), and so must the robot's body at the end (one
side view when the first saw too little of that floor).

Motion (paper, Sec. III-D: "approaches the cloth and grasps its center of mass using the
top-down pose"): top-down at the crest, lift until the hanging cloth clears what it
covered, drive the base sideways (the arm alone cannot carry it far enough; lifting in
place leaves the object covered), let go, stow, and look at where the cloth lay (twice:
a small object is missed now and then); its skirt gone from there is success. A missed
grasp is retried beyond the crest, then lower. See docs/skills.md for the measurements.
"""

from __future__ import annotations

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
from curiousbot.skills.grasp_clearance import Obstacles, body_rectangle, turn_clear
from curiousbot.skills.grasp_depth import covered_fraction, points_in, seen_free_fraction
from curiousbot.skills.grasp_geometry import Footprint, Rectangle, footprint_from_points
from curiousbot.skills.grasp_poses import raised, top_down_grasp
from curiousbot.skills.grasp_session import (
    GraspSession,
    arm_failure,
    base_failure,
    facing_pose,
    pose_along,
    same_place,
)

log = logging.getLogger(__name__)


class LiftConfig(BaseModel):
    """Distances (m) of the lift skill; measured on the sim robot."""

    model_config = ConfigDict(extra="forbid")

    look_distance_m: float = Field(1.3, gt=0.0)  # base to cloth center for the close look
    grasp_distance_m: float = Field(0.8, gt=0.0)  # base to the grasp point (arm's reach)
    floor_band_m: float = Field(0.012, ge=0.0)  # cloth points lie above this
    peak_radius_m: float = Field(0.07, gt=0.0)  # a flat cloth's height is read this close
    bump_m: float = Field(0.04, ge=0.0)  # a top this far above the median: draped over something
    crest_band_m: float = Field(0.015, gt=0.0)  # the crest: points this close to the top
    grasp_below_top_m: tuple[float, ...] = (0.012, 0.025)  # TCP under the crest seen; retries
    crest_shift_m: float = Field(0.025, ge=0.0)  # the seen crest lies short, on the near slope
    retry_shift_m: float = Field(0.03, ge=0.0)  # a try further beyond the crest
    min_tcp_z_m: float = Field(0.012, ge=0.0)  # fingertips stay off the floor
    pregrasp_m: float = Field(0.12, gt=0.0)
    lift_m: float = Field(0.45, gt=0.0)  # the middle is held at least this high
    hang_clearance_m: float = Field(0.1, ge=0.0)  # the hanging cloth above what it covered
    max_tcp_z_m: float = Field(0.85, gt=0.0)  # the arm's reach, top-down
    hidden_height_m: float = Field(0.15, ge=0.0)  # a cloth covers objects this tall at most
    carry_m: float = Field(0.75, gt=0.0)  # sideways, at least
    carry_margin_m: float = Field(0.4, ge=0.0)  # beyond the cloth's reach: object and margin
    body_front_m: float = Field(0.55, gt=0.0)
    body_rear_m: float = Field(0.55, gt=0.0)
    body_half_width_m: float = Field(0.25, gt=0.0)
    body_margin_m: float = Field(0.05, ge=0.0)
    drop_margin_m: float = Field(0.1, ge=0.0)  # free floor around where the cloth lands
    blocked_points: int = Field(3, ge=1)
    approach_offsets_rad: tuple[float, ...] = (0.0, 0.7, -0.7, 1.4, -1.4)  # round the cloth
    max_refusals: int = Field(6, ge=0)  # bases the navigator refused (nothing moved)
    relook_rad: float = Field(0.3, ge=0.0)  # approached from further round: look again
    walk_margin_m: float = Field(0.25, ge=0.0)  # between body and cloth when walking round
    unseen_cost: float = Field(2.0, ge=0.0)  # per region no view saw free, as metres walked
    cramped_cost: float = Field(5.0, ge=0.0)  # no room to turn after the carry, as metres
    side_look_rad: float = Field(0.7, ge=0.0)  # an extra view this far towards the carry side
    side_look_below: float = Field(0.5, ge=0.0, le=1.0)  # ... if less of its floor was seen
    reveal_looks: int = Field(2, ge=1)
    reveal_distance_m: tuple[float, float] = (1.0, 2.0)  # turning in place is enough here
    still_there_cover: float = Field(0.5, ge=0.0, le=1.0)  # skirt still seen over this share
    skirt_inset_m: float = Field(0.02, ge=0.0)  # the skirt: inside the footprint by this ...
    skirt_width_m: float = Field(0.12, gt=0.0)  # ... out to this far from its edge
    skirt_height_m: float = Field(0.06, gt=0.0)  # and lower than this


@dataclass(frozen=True)
class LiftPlan:
    """Where to stand, where to grasp, which way to carry (world frame)."""

    base: SE2Pose  # facing the grasp point
    grasp_m: NDArray[np.float64]  # x, y, z of the peak
    side: float  # +1: carry to the robot's left, -1: to its right
    carry_m: float
    hold_z_m: float  # the middle is lifted to this height
    drop: Rectangle  # where the cloth lands
    cost: float


def lift_heights(footprint: Footprint, config: LiftConfig) -> tuple[float, float]:
    """(height to hold the middle at, sideways carry) for a cloth of this footprint: it
    hangs from its middle by about half its diagonal, and must hang clear of what it
    covered (or it drags it along), as high as the arm reaches; what still lies on the
    floor trails behind when carried."""
    reach = footprint.rect.radius_m
    hold = footprint.bottom_z + config.hidden_height_m + reach + config.hang_clearance_m
    hold = min(max(hold, footprint.bottom_z + config.lift_m), config.max_tcp_z_m)
    carry = max(config.carry_m, reach + config.carry_margin_m)
    return hold, carry


def plan_lift(
    footprint: Footprint,
    peak_m: NDArray[np.float64],
    robot_xy: NDArray[np.float64],
    obstacles: Obstacles,
    config: LiftConfig | None = None,
    views: Sequence[tuple[Frame, NDArray[np.float64]]] = (),
) -> list[LiftPlan]:
    """Every approach (round the cloth) and carry side, best first; plans whose body
    poses are taken are left out, a taken landing place costs more than any walk."""
    config = config or LiftConfig()
    hold, carry = lift_heights(footprint, config)
    here = robot_xy - peak_m[:2]
    bearing0 = math.atan2(here[1], here[0])
    plans = []
    for offset in config.approach_offsets_rad:
        bearing = bearing0 + offset
        away = np.array([math.cos(bearing), math.sin(bearing)])
        base_xy = peak_m[:2] + config.grasp_distance_m * away
        base = SE2Pose(float(base_xy[0]), float(base_xy[1]), bearing + math.pi)
        for side in (1.0, -1.0):
            end = pose_along(base, 0.0, side * carry)
            bodies = [_body(pose, config) for pose in (base, end)]
            sweep = Rectangle.along(
                (base_xy + np.array([end.x, end.y])) / 2.0,
                np.array([math.cos(base.yaw), math.sin(base.yaw)]),
                (config.body_front_m + config.body_rear_m) / 2.0 + config.body_margin_m,
                carry / 2.0 + config.body_half_width_m + config.body_margin_m,
            )
            if any(obstacles.count_in(b) >= config.blocked_points for b in (*bodies, sweep)):
                continue
            shift = np.array([end.x, end.y]) - base_xy
            drop = Rectangle(
                footprint.center_xy + shift,
                footprint.rect.yaw,
                footprint.rect.half_extents + config.drop_margin_m,
            )
            cost = float(np.linalg.norm(base_xy - robot_xy)) + 0.5 * abs(offset)
            if obstacles.count_in(drop) >= config.blocked_points:
                cost += 10.0
            # After the carry the body turns in place to look back at where the cloth lay:
            # next to a wall it cannot (its rear corner pressed on the wall).
            turn = _turning_square(end, config)
            if obstacles.count_in(turn) >= config.blocked_points:
                cost += config.cramped_cost
            if views:  # where the cloth lands and the body ends up should have been seen free
                for region in (drop, bodies[1], turn):
                    cost += config.unseen_cost * (1.0 - seen_free_fraction(views, region))
            plans.append(LiftPlan(base, peak_m.copy(), side, carry, hold, drop, cost))
    plans.sort(key=lambda plan: plan.cost)
    return plans


def _turning_square(pose: SE2Pose, config: LiftConfig) -> Rectangle:
    """The square round `pose` that the body sweeps turning in place (with the margin)."""
    radius = math.hypot(
        max(config.body_front_m, config.body_rear_m) + config.body_margin_m,
        config.body_half_width_m + config.body_margin_m,
    )
    return Rectangle(np.array([pose.x, pose.y]), pose.yaw, np.array([radius, radius]))


def _body(pose: SE2Pose, config: LiftConfig) -> Rectangle:
    return body_rectangle(
        pose,
        config.body_front_m,
        config.body_rear_m,
        config.body_half_width_m,
        config.body_margin_m,
    )


def cloth_peak(
    points: NDArray[np.float64], footprint: Footprint, config: LiftConfig
) -> NDArray[np.float64]:
    """The grasp point: the top of the drape where the cloth lies over something (the
    middle vertex rests there; the far half of such a cloth is often out of sight, so the
    footprint's middle is not the cloth's), else the footprint's middle at its height."""
    if len(points) >= 10:
        z = points[:, 2]
        top = float(np.quantile(z, 0.98))
        if top - float(np.median(z)) > config.bump_m:
            crest = points[z >= top - config.crest_band_m]
            center = crest[:, :2].mean(axis=0)
            return np.array([center[0], center[1], top])
    center = footprint.center_xy
    near = points[np.linalg.norm(points[:, :2] - center, axis=1) <= config.peak_radius_m]
    top = float(np.quantile(near[:, 2], 0.9)) if len(near) >= 3 else footprint.top_z
    return np.array([center[0], center[1], top])


class LiftProgram:
    """The `lift` skill program (see module docstring)."""

    skill = Skill.LIFT

    def __init__(self, config: LiftConfig | None = None) -> None:
        self.config = config or LiftConfig()

    def run(self, context: SkillContext, node_id: NodeId) -> SkillResult:
        session = GraspSession(context, self.skill, node_id)
        result = self._run(session)
        if session.holding or session.arm_out:  # every path should have stowed already
            session.make_safe(back_off_m=0.0)
        return result

    def _footprint(self, session: GraspSession) -> Footprint | None:
        graph = session.context.graph
        if session.node_id not in graph:
            return None
        return footprint_from_points(
            graph.node(session.node_id).points, min_height_m=self.config.floor_band_m
        )

    def _near_points(self, session: GraspSession, footprint: Footprint) -> NDArray[np.float64]:
        return points_in(
            session.view_pairs()[-1:],
            footprint.rect.grown(0.1),
            footprint.bottom_z + self.config.floor_band_m,
            footprint.top_z + 0.15,
        )

    def _cover(self, session: GraspSession, footprint: Footprint) -> float:
        """How much of the cloth's skirt (its footprint but the middle, where what it hides
        lies; a cloth hides things with 0.12 m to spare on every side) the last view sees
        raised off the floor."""
        cfg = self.config
        outer = footprint.rect.grown(-cfg.skirt_inset_m)
        inner = footprint.rect.grown(-cfg.skirt_width_m)
        points = points_in(
            session.view_pairs()[-1:],
            outer,
            footprint.bottom_z + cfg.floor_band_m,
            footprint.bottom_z + cfg.skirt_height_m,
        )
        return covered_fraction(points, outer, hole=inner)

    def _plans(
        self, session: GraspSession, footprint: Footprint, peak: NDArray[np.float64]
    ) -> list[LiftPlan]:
        obstacles = Obstacles.gather(
            session.context.graph,
            session.view_pairs(),
            exclude_nodes=(session.node_id,),
            exclude_regions=(footprint.rect.grown(0.05),),
        )
        here = session.base_pose()
        return plan_lift(
            footprint,
            peak,
            np.array([here.x, here.y]),
            obstacles,
            self.config,
            session.view_pairs(),
        )

    def _run(self, session: GraspSession) -> SkillResult:
        cfg = self.config
        footprint = self._footprint(session)
        if footprint is None:
            return session.failed(
                FailureReason.TARGET_LOST, f"cloth {session.node_id!r} has no usable points"
            )
        moved, look = session.walk_up(footprint.center_xy, cfg.look_distance_m)
        if not moved.success:
            return session.failed(base_failure(moved), f"could not walk up: {moved.message}")
        session.observe()
        near = self._near_points(session, footprint)
        refined = footprint_from_points(near, min_height_m=cfg.floor_band_m)
        if refined is not None and len(near) >= 100:
            footprint = refined
        peak = cloth_peak(near if len(near) else np.zeros((0, 3)), footprint, cfg)
        session.measures["peak_z_m"] = round(float(peak[2]), 3)
        log.info(
            "lift %r: footprint %s m at %s, peak %.3f m",
            session.node_id,
            np.round(footprint.size_m, 2),
            np.round(footprint.center_xy, 3),
            peak[2],
        )
        cover_before = self._cover(session, footprint)
        plans = self._plans(session, footprint, peak)
        if plans and cfg.side_look_rad:
            # The floor the body ends up on, beside and behind it, is mostly out of the first
            # view: look that way once and plan again (a wall there stops the carry).
            end = pose_along(plans[0].base, 0.0, plans[0].side * plans[0].carry_m)
            turned = SE2Pose(look.x, look.y, look.yaw + plans[0].side * cfg.side_look_rad)
            if seen_free_fraction(
                session.view_pairs(), _body(end, cfg)
            ) < cfg.side_look_below and turn_clear(session.context, look, turned, cfg):
                session.drive(turned)
                session.observe()
                plans = self._plans(session, footprint, peak)
        if not plans:
            return session.failed(
                FailureReason.UNREACHABLE,
                f"no free floor to carry cloth {session.node_id!r} to (or to stand on)",
            )
        # Where the navigator has no way to (or no room for the body) goes: each such base
        # cost a refused walk and the budget of refusals (lift_cloth seed 10).
        walks = walk_lengths_m(
            session.context, [plan.base for plan in plans], ignore=(session.node_id,)
        )
        session.measures["plans"] = len(plans)
        plans = [plan for plan, walk_m in zip(plans, walks, strict=True) if walk_m is not None]
        session.measures["plans_reachable"] = len(plans)
        if not plans:
            return session.failed(
                FailureReason.UNREACHABLE,
                f"the navigator finds no way to any place to stand at cloth {session.node_id!r}",
            )
        # The navigator may refuse a plan's base (no room for the body there, or no way to
        # it): that costs a plan query and nothing moves, so the next plans are tried.
        moved = MotionResult(False, "no plan tried")
        tried: list[SE2Pose] = []
        for candidate in plans:
            if len(tried) > cfg.max_refusals:
                break
            if any(same_place(candidate.base, other) for other in tried):
                continue  # the same base, carried the other way
            tried.append(candidate.base)
            log.info(
                "lift %r: from %.2f rad, carry %.2f m to the %s, held at %.2f m, cost %.2f",
                session.node_id,
                candidate.base.yaw,
                candidate.carry_m,
                "left" if candidate.side > 0 else "right",
                candidate.hold_z_m,
                candidate.cost,
            )
            plan = self._approach(session, footprint, candidate, look)
            moved = session.go_to(plan.base, ignore=(session.node_id,))
            if moved.success or moved.duration_s > 0.0:
                break  # there, or it walked and stopped: the walk failed
        if not moved.success:
            return session.failed(
                base_failure(moved), f"could not reach the cloth: {moved.message}"
            )
        session.close_in(plan.base)  # parked short, the arm does not reach low down
        grasp = self._grasp(session, plan)
        if isinstance(grasp, SkillResult):
            return grasp
        lift = max(0.0, plan.hold_z_m - float(grasp[2, 3]))
        reached = session.move_arm(raised(grasp, lift))
        session.measures["lift_m"] = round(lift, 3)
        if not reached.success:
            log.info("lift %r: lift stopped: %s", session.node_id, reached.message)
        carried = session.drive(pose_along(session.base_pose(), 0.0, plan.side * plan.carry_m))
        session.measures["carried_m"] = round(plan.carry_m, 3)
        # Let go where it hangs: it drops in a heap on the floor below (lowering first costs
        # two seconds of cloth physics and changes nothing).
        session.open_gripper()
        session.stow()
        if not carried.success:
            log.info("lift %r: carry stopped: %s", session.node_id, carried.message)
        return self._reveal(session, footprint, cover_before)

    def _approach(
        self, session: GraspSession, footprint: Footprint, plan: LiftPlan, look: SE2Pose
    ) -> LiftPlan:
        """From another side than the first look: walk round the cloth (over it the legs
        would hit what it hides) to look again from that side, and take the crest from
        there (the walk drifted the odometry; the crest seen lies on the near slope)."""
        cfg = self.config
        bearing = math.atan2(plan.base.y - plan.grasp_m[1], plan.base.x - plan.grasp_m[0])
        first = math.atan2(look.y - plan.grasp_m[1], look.x - plan.grasp_m[0])
        if abs(math.remainder(bearing - first, math.tau)) < cfg.relook_rad:
            return plan
        away = plan.grasp_m[:2] + np.array([math.cos(bearing), math.sin(bearing)])
        again = facing_pose(plan.grasp_m[:2], away, cfg.look_distance_m)
        radius = footprint.rect.radius_m + cfg.body_half_width_m + cfg.walk_margin_m
        moved = session.walk_round(again, plan.grasp_m[:2], radius)
        if not moved.success:
            return plan
        session.observe()
        near = self._near_points(session, footprint)
        if len(near) < 10:
            return plan
        peak = cloth_peak(near, footprint, cfg)
        base_xy = peak[:2] + cfg.grasp_distance_m * np.array([math.cos(bearing), math.sin(bearing)])
        base = SE2Pose(float(base_xy[0]), float(base_xy[1]), plan.base.yaw)
        return replace(plan, grasp_m=peak, base=base)

    def _grasp(self, session: GraspSession, plan: LiftPlan) -> NDArray[np.float64] | SkillResult:
        """Close on the peak; retry lower, then beside it. The grasp pose or a failure."""
        cfg = self.config
        session.open_gripper()
        closing_yaw = plan.base.yaw + math.pi / 2.0  # fingers across the robot's view
        # The view sees the drape's near slope: the crest it finds lies a little short of
        # the middle vertex, which rests on top of what the cloth covers.
        away = np.array([math.cos(plan.base.yaw), math.sin(plan.base.yaw), 0.0])
        first, *lower = cfg.grasp_below_top_m
        tries = [(first, cfg.crest_shift_m * away)]
        tries.append((first, (cfg.crest_shift_m + cfg.retry_shift_m) * away))
        tries += [(below, cfg.crest_shift_m * away) for below in lower]
        last = "no grasp tried"
        for below, shift in tries:
            point = plan.grasp_m + shift
            point[2] = max(cfg.min_tcp_z_m, point[2] - below)
            grasp = top_down_grasp(point, closing_yaw)
            pre = raised(grasp, cfg.pregrasp_m + below)
            reached = session.reach(pre)
            if not reached.success and arm_failure(reached) is FailureReason.UNREACHABLE:
                session.make_safe(back_off_m=0.3)
                return session.failed(
                    FailureReason.UNREACHABLE, f"cannot reach the cloth: {reached.message}"
                )
            session.move_arm(grasp)  # blocked is expected: the fingers press on the cloth
            closed = session.close_gripper()
            session.measures["grasp_width_m"] = round(closed.width_m, 4)
            if closed.holding:
                return grasp
            last = f"closed on nothing {below:.3f} m under the peak"
            log.info("lift %r: %s; retrying", session.node_id, last)
            session.open_gripper()
            session.move_arm(pre)
        session.make_safe(back_off_m=0.3)
        return session.failed(FailureReason.NO_GRASP, f"{last} after {session.attempts} attempts")

    def _reveal(self, session: GraspSession, before: Footprint, cover_before: float) -> SkillResult:
        """Look where the cloth lay; check from the depth that its skirt is gone."""
        cfg = self.config
        here = session.base_pose()
        distance = math.hypot(*(before.center_xy - [here.x, here.y]))
        if cfg.reveal_distance_m[0] <= distance <= cfg.reveal_distance_m[1]:
            # A turn in place, through the navigator: it knows the walls, which no view of
            # the skill's saw behind the body (turned straight after a carry towards a wall,
            # the body's rear corner pressed on it, grasp_cloths_close seed 0).
            turned = facing_pose(before.center_xy, (here.x, here.y), distance)
            moved = session.go_to(turned)
            if not moved.success and moved.duration_s <= 0.0:
                session.drive(turned)
        else:
            session.go_to(facing_pose(before.center_xy, (here.x, here.y), cfg.look_distance_m))
        session.look()
        cover_after = self._cover(session, before)
        for _ in range(cfg.reveal_looks - 1):
            session.look()
        session.measures["cover_before"] = round(cover_before, 3)
        session.measures["cover_after"] = round(cover_after, 3)
        if cover_before > 0.2 and cover_after > cfg.still_there_cover * cover_before:
            return session.failed(
                FailureReason.SLIPPED,
                f"cloth {session.node_id!r} still lies where it was (seen over"
                f" {cover_after:.0%} of its footprint, {cover_before:.0%} before)",
                moved=(session.node_id,),
            )
        return session.succeeded("cloth carried aside", moved=(session.node_id,))
