"""`collect`: pick up a small object and put it on the blanket.

Grounding: the object node's points give its footprint and height (`grasp_geometry`); its
short side tells how to close the fingers across it, and an object wider than the open
fingers everywhere (a book lying flat) is not tried. The blanket is the graph node whose
label means a blanket (`Affordances.category`); without one the skill fails with
`TARGET_LOST`. The place is a free spot on the blanket, inside its footprint, away from
what already lies there. Under a table (the graph's `under` relation, or a table node
over it) the robot sits and reaches in level under the table's edge (`collect_under`: the
gap from the table node's points); any other node over the object (a box over it) means
there is no way down to it: the skill says so instead of pressing the hand on the
furniture, as it does for a table whose gap or depth the arm cannot pass.

Motion (paper, Sec. III-D: "grasp it ... then move the end-effector to the designated
position and place the object onto the blanket"): walk up, take a frame from near to
refine the object (a frame, not a perception step: see `GraspSession.observe`), grasp top
down around the middle of its height from where the body fits (retried lower, then
turned a quarter), lift it, carry it high and close to the body (out of the camera's
view) to the blanket, look at the blanket (the graph may know only part of it), set the
object down on a free spot, let go, stow, back off and look twice: the object must be
seen on the blanket. See docs/skills.md for the measurements.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field
from scipy.spatial import ConvexHull, QhullError

from curiousbot import categories as cat
from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import Skill
from curiousbot.planning.affordances import Affordances
from curiousbot.robots.base import MotionResult, SE2Pose
from curiousbot.skills.approach_pose import walk_lengths_m
from curiousbot.skills.base import FailureReason, SkillContext, SkillResult
from curiousbot.skills.collect_under import (
    UnderReach,
    Underside,
    UnderTableConfig,
    completed,
    covering,
    face_offset,
    level_grasp,
    nearest_cluster,
    plan_under_reach,
    shifted,
    underside,
)
from curiousbot.skills.grasp_clearance import Obstacles, body_rectangle
from curiousbot.skills.grasp_depth import points_in
from curiousbot.skills.grasp_geometry import Footprint, Rectangle, footprint_from_points
from curiousbot.skills.grasp_poses import natural_closing_yaw, raised, top_down_grasp
from curiousbot.skills.grasp_session import (
    GraspSession,
    arm_failure,
    base_failure,
    facing_pose,
    pose_along,
    same_place,
)

log = logging.getLogger(__name__)


class CollectConfig(BaseModel):
    """Distances (m) of the collect skill; measured on the sim robot."""

    model_config = ConfigDict(extra="forbid")

    look_distance_m: float = Field(1.3, gt=0.0)  # base to object for the close look
    grasp_distances_m: tuple[float, ...] = (0.7, 0.8, 0.9, 1.0)  # base to object, nearest free
    approach_offsets_rad: tuple[float, ...] = (0.0, 0.5, -0.5, 1.0, -1.0, 1.6, -1.6)
    max_refusals: int = Field(8, ge=0)  # grasp bases the navigator refused (nothing moved)
    low_grasp_z_m: float = Field(0.08, ge=0.0)  # a grasp this low ...
    low_reach_m: float = Field(0.8, gt=0.0)  # ... reaches this far at most
    body_front_m: float = Field(0.48, gt=0.0)  # the legs reach 0.43 m forward, below the body
    body_margin_m: float = Field(0.05, ge=0.0)
    blocked_points: int = Field(3, ge=1)
    floor_band_m: float = Field(0.012, ge=0.0)  # object points lie above this
    refine_margin_m: float = Field(0.06, ge=0.0)
    max_grip_width_m: float = Field(0.13, gt=0.0)  # the fingers open 0.15 m
    grasp_height_fraction: float = Field(0.5, gt=0.0, le=1.0)  # TCP this far up the object
    grasp_below_top_m: float = Field(0.05, ge=0.0)  # ... and at least this far under its top
    retry_lower_m: float = Field(0.025, ge=0.0)
    min_tcp_z_m: float = Field(0.015, ge=0.0)  # above the object's bottom
    pregrasp_m: float = Field(0.12, gt=0.0)
    carry_lift_m: float = Field(0.12, gt=0.0)  # lifted this much off the floor first
    carry_ahead_m: float = Field(0.62, gt=0.0)  # then carried this far ahead of the base
    carry_z_m: float = Field(0.7, gt=0.0)  # ... and this high
    place_distance_m: float = Field(0.7, gt=0.0)  # base to the place point
    place_drop_m: float = Field(0.005, ge=0.0)  # the object's bottom above the blanket
    place_inset_m: float = Field(0.04, ge=0.0)  # from the blanket's edge, beyond the object
    overhead_margin_m: float = Field(0.05, ge=0.0)  # points this far above it block the way
    overhead_points: int = Field(5, ge=1)
    overhead_clearance_m: float = Field(0.1, ge=0.0)  # a node this much taller around it
    back_off_m: float = Field(0.6, ge=0.0)  # before the look at the blanket
    reveal_looks: int = Field(2, ge=1)
    min_seen_points: int = Field(8, ge=1)  # on the blanket, to count the object as there
    under: UnderTableConfig = Field(default_factory=UnderTableConfig)  # reaching under a table
    under_table_margin_m: float = Field(0.15, ge=0.0)  # beyond a table's seen part: under it
    near_table_m: float = Field(0.45, ge=0.0)  # ... this far, when no floor round it is free
    # The look at the blanket: from 1.3 m preferred, nearer or further when no way there
    blanket_look_distances_m: tuple[float, ...] = (1.3, 1.0, 1.6, 2.0)
    walk_bearings: int = Field(16, ge=1)  # round the blanket (or the spot on it)
    max_walk_tries: int = Field(16, ge=1)  # poses walked to (refused without moving: next)
    distance_cost: float = Field(1.0, ge=0.0)  # m of way per m off the preferred distance
    turn_cost_m: float = Field(0.1, ge=0.0)  # m of way per rad round from the robot's side


@dataclass(frozen=True)
class ObjectGrasp:
    """How to take the object: where, with the fingers closing along which yaw."""

    center_m: NDArray[np.float64]  # x, y, z of the TCP
    closing_yaw: float
    width_m: float  # the object across the fingers
    bottom_z: float
    height_m: float


def object_grasp(footprint: Footprint, config: CollectConfig) -> ObjectGrasp | None:
    """Fingers across the short side, around the middle of the height; None when the
    object is wider than the open fingers both ways."""
    half = footprint.rect.half_extents
    short = int(np.argmin(half))
    width = 2.0 * float(half[short])
    if width > config.max_grip_width_m:
        return None
    axis = footprint.rect.axes[short]
    height = footprint.height_m
    z = footprint.bottom_z + min(
        config.grasp_height_fraction * height, max(height - config.grasp_below_top_m, 0.0)
    )
    z = max(z, footprint.bottom_z + config.min_tcp_z_m)
    center = np.array([footprint.center_xy[0], footprint.center_xy[1], z])
    return ObjectGrasp(
        center, math.atan2(float(axis[1]), float(axis[0])), width, footprint.bottom_z, height
    )


def in_hull(xy: NDArray[np.float64], point: NDArray[np.float64]) -> bool:
    """Whether `point` lies inside the convex hull of the floor points `xy` (all of them:
    a table seen at a grazing angle has few points on its top, most on its legs)."""
    try:
        hull = ConvexHull(np.asarray(xy, dtype=np.float64))
    except (QhullError, ValueError):
        return False
    return bool(np.all(hull.equations[:, :2] @ point + hull.equations[:, 2] <= 1e-9))


def find_blanket(context: SkillContext, affordances: Affordances) -> ObjectNode | None:
    """The blanket node with points (the largest one, should there be several)."""
    blankets = [
        node
        for node in context.graph.non_root_nodes()
        if affordances.category(node.label) == cat.BLANKET and len(node.points) >= 3
    ]
    return max(blankets, key=lambda node: len(node.points), default=None)


def place_point(
    blanket: Footprint, occupied_xy: NDArray[np.float64], radius_m: float, inset_m: float
) -> NDArray[np.float64] | None:
    """A spot on the blanket for an object of `radius_m`: inside its footprint by the
    object's radius and `inset_m`, as far as possible from what lies on it already (the
    middle when nothing does). None if the blanket is too small for the object."""
    room = blanket.rect.half_extents - radius_m - inset_m
    if np.any(room < 0.0):
        return None
    if len(occupied_xy) == 0:
        return blanket.center_xy.copy()
    u = np.linspace(-room[0], room[0], 9)
    v = np.linspace(-room[1], room[1], 9)
    grid = np.stack(np.meshgrid(u, v, indexing="ij"), axis=-1).reshape(-1, 2)
    candidates = blanket.center_xy + grid @ blanket.rect.axes
    gaps = np.min(np.linalg.norm(candidates[:, None, :] - occupied_xy[None], axis=2), axis=1)
    # Far from what is there, and near the middle when that ties.
    score = np.minimum(gaps, 0.3) - 0.05 * np.linalg.norm(grid, axis=1)
    return np.asarray(candidates[int(np.argmax(score))])


class CollectProgram:
    """The `collect` skill program (see module docstring)."""

    skill = Skill.COLLECT

    def __init__(
        self, config: CollectConfig | None = None, affordances: Affordances | None = None
    ) -> None:
        self.config = config or CollectConfig()
        self.affordances = affordances or Affordances()

    def run(self, context: SkillContext, node_id: NodeId) -> SkillResult:
        session = GraspSession(context, self.skill, node_id)
        result = self._run(session)
        if session.holding or session.arm_out:  # every path should have stowed already
            session.make_safe(back_off_m=0.0)
        return result

    def _footprint(self, points: NDArray[np.floating]) -> Footprint | None:
        array = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        if len(array) < 3:
            return None
        bottom = float(np.quantile(array[:, 2], 0.02))
        floor = 0.0 if bottom < 0.03 else bottom  # on the floor, or on a support
        return footprint_from_points(array, floor_z=floor, min_height_m=self.config.floor_band_m)

    def _run(self, session: GraspSession) -> SkillResult:
        cfg = self.config
        graph = session.context.graph
        if session.node_id not in graph:
            return session.failed(FailureReason.TARGET_LOST, f"no node {session.node_id!r}")
        target = graph.node(session.node_id)
        footprint = self._footprint(target.points)
        if footprint is None:
            return session.failed(
                FailureReason.TARGET_LOST, f"{target.label} {session.node_id!r} has no points"
            )
        blanket_node = find_blanket(session.context, self.affordances)
        if blanket_node is None:
            return session.failed(
                FailureReason.TARGET_LOST, "no blanket in the graph to put things on"
            )
        blanket = footprint_from_points(blanket_node.points, min_height_m=1.0)
        if blanket is None:
            return session.failed(FailureReason.TARGET_LOST, "the blanket has no footprint")
        table = self._table_over(session, footprint)
        if table is not None:
            return self._under_table(session, target, footprint, table, blanket_node)
        overhead = self._overhead(session, footprint)
        if overhead is not None:
            return session.failed(
                FailureReason.UNREACHABLE,
                f"{target.label} {session.node_id!r} lies under {overhead.label} {overhead.id!r}:"
                " no way down to it from above",
            )
        moved, _ = session.walk_up(footprint.center_xy, cfg.look_distance_m)
        if not moved.success:
            return session.failed(base_failure(moved), f"could not walk up: {moved.message}")
        session.observe()
        near = points_in(
            session.view_pairs()[-1:],
            footprint.rect.grown(cfg.refine_margin_m),
            footprint.bottom_z + cfg.floor_band_m,
            footprint.top_z + cfg.refine_margin_m,
        )
        refined = self._footprint(near) if len(near) >= 20 else None
        if refined is not None:
            footprint = refined
        grasp = object_grasp(footprint, cfg)
        session.measures["object_width_m"] = round(float(np.min(footprint.size_m)), 3)
        if grasp is None:
            return session.failed(
                FailureReason.NO_GRASP,
                f"{target.label} {session.node_id!r} is {np.min(footprint.size_m):.2f} m across"
                f" at its narrowest; the fingers take {cfg.max_grip_width_m:.2f} m",
            )
        bases = self._grasp_bases(session, footprint, grasp)
        if not bases:
            # No floor round it: it may lie under a table seen only in part (its near face).
            table = self._table_near(session, footprint, cfg.near_table_m)
            if table is not None:
                return self._under_table(session, target, footprint, table, blanket_node)
            return session.failed(
                FailureReason.UNREACHABLE,
                f"no free floor to stand on within reach of {target.label} {session.node_id!r}",
            )
        # A base the navigator refuses without moving (its body and margin are wider than
        # this check; the lifted cloth left beside the toy) passes to the next one.
        moved = MotionResult(False, "no base tried")
        tried: list[SE2Pose] = []
        for base in bases:
            if len(tried) > cfg.max_refusals:
                break
            if any(same_place(base, other) for other in tried):
                continue
            tried.append(base)
            moved = session.go_to(base, ignore=(session.node_id,))
            if moved.success or moved.duration_s > 0.0:
                break
        if not moved.success:
            return session.failed(base_failure(moved), f"could not reach it: {moved.message}")
        taken = self._grasp(session, grasp)
        if isinstance(taken, SkillResult):
            return taken
        session.move_arm(raised(taken, cfg.carry_lift_m))
        self._carry(session, grasp)
        return self._place(session, blanket_node, footprint, grasp)

    def _grasp_bases(
        self, session: GraspSession, footprint: Footprint, grasp: ObjectGrasp
    ) -> list[SE2Pose]:
        """Where to stand to grasp, best first: facing the object, as near as the body fits
        (a table it stands on, a wall, a sofa keep it further), from the robot's side if
        possible."""
        cfg = self.config
        obstacles = Obstacles.gather(
            session.context.graph,
            session.view_pairs(),
            exclude_nodes=(session.node_id,),
            exclude_regions=(footprint.rect.grown(0.03),),
        )
        here = session.base_pose()
        bearing = math.atan2(here.y - grasp.center_m[1], here.x - grasp.center_m[0])
        low = grasp.center_m[2] < cfg.low_grasp_z_m  # the arm reaches less far down low
        distances = [d for d in cfg.grasp_distances_m if not (low and d > cfg.low_reach_m)]
        options = [(d, o) for d in distances for o in cfg.approach_offsets_rad]
        bases = []
        for distance, offset in sorted(
            options, key=lambda option: option[0] + 0.3 * abs(option[1])
        ):
            away = grasp.center_m[:2] + np.array(
                [math.cos(bearing + offset), math.sin(bearing + offset)]
            )
            base = facing_pose(grasp.center_m[:2], away, distance)
            body = body_rectangle(base, front_m=cfg.body_front_m, margin_m=cfg.body_margin_m)
            if obstacles.count_in(body) < cfg.blocked_points:
                bases.append(base)
        return bases

    def _overhead(self, session: GraspSession, footprint: Footprint) -> ObjectNode | None:
        """The node over the object, if any: one whose footprint holds the object's middle
        and whose top is well above the object's (a table it lies under, a box over it),
        or whose points lie right above it."""
        cfg = self.config
        region = footprint.rect.grown(cfg.overhead_margin_m)
        for node in session.context.graph.non_root_nodes():
            if node.id == session.node_id or len(node.points) < cfg.overhead_points:
                continue
            points = np.asarray(node.points, dtype=np.float64)
            above = points[points[:, 2] > footprint.top_z + cfg.overhead_margin_m]
            if int(np.count_nonzero(region.contains(above[:, :2]))) >= cfg.overhead_points:
                return node
            top = float(np.quantile(points[:, 2], 0.97))
            if (
                top > footprint.top_z + cfg.overhead_clearance_m
                and footprint.bottom_z < top - cfg.overhead_clearance_m
                and in_hull(points[:, :2], footprint.center_xy)
            ):
                return node
        return None

    def _table_over(self, session: GraspSession, footprint: Footprint) -> ObjectNode | None:
        """The table the object lies under: its parent by `under` in the graph, else a
        table node over it (`_overhead`)."""
        graph = session.context.graph
        for parent, relation in graph.parents(session.node_id):
            if parent == graph.root_id or relation is not Relation.UNDER:
                continue
            node = graph.node(parent)
            if self.affordances.category(node.label) == cat.TABLE and len(node.points) >= 3:
                return node
        overhead = self._overhead(session, footprint)
        if overhead is not None and self.affordances.category(overhead.label) == cat.TABLE:
            return overhead
        # A table seen only in part: the object lies by the part seen, under its top.
        return self._table_near(session, footprint, self.config.under_table_margin_m)

    def _table_near(
        self, session: GraspSession, footprint: Footprint, margin_m: float
    ) -> ObjectNode | None:
        """A table node whose footprint, grown by `margin_m`, holds the object's middle and
        whose top is well above the object's."""
        cfg = self.config
        for node in session.context.graph.non_root_nodes():
            if self.affordances.category(node.label) != cat.TABLE or len(node.points) < 20:
                continue
            table = underside(node.points, cfg.under)
            if (
                table is not None
                and table.top_z > footprint.top_z + cfg.overhead_clearance_m
                and bool(table.rect.grown(margin_m).contains(footprint.center_xy))
            ):
                return node
        return None

    def _under_table(
        self,
        session: GraspSession,
        target: ObjectNode,
        footprint: Footprint,
        table_node: ObjectNode,
        blanket_node: ObjectNode,
    ) -> SkillResult:
        """Sit in front of the table's side nearest the object, hold the hand level just
        outside it, drive in under the edge, close, lift the object off the floor, back out,
        stand and carry it to the blanket (`collect_under`)."""
        cfg = self.config
        under = cfg.under
        name = f"{target.label} {session.node_id!r}"
        where = f"under {table_node.label} {table_node.id!r}"
        table = underside(table_node.points, under)
        if table is None:
            return session.failed(FailureReason.TARGET_LOST, f"{where}: the table has no points")
        table = covering(table, footprint, under)
        session.measures["gap_m"] = round(min(table.gap_z), 3)
        # The object's width across the fingers waits for the frame taken sitting: its node
        # seen through the gap from afar often holds a few stray points around it.
        plan = plan_under_reach(table, footprint, under)
        if not plan.reaches:
            return session.failed(
                FailureReason.UNREACHABLE, f"{name} lies {where}: " + "; ".join(plan.refused)
            )
        obstacles = Obstacles.gather(
            session.context.graph,
            session.view_pairs(),
            exclude_nodes=(session.node_id,),
            exclude_regions=(footprint.rect.grown(0.03), table.rect.grown(0.02)),
        )
        fitting = [
            reach
            for reach in plan.reaches
            if obstacles.count_in(
                body_rectangle(reach.start, front_m=cfg.body_front_m, margin_m=cfg.body_margin_m)
            )
            < cfg.blocked_points
        ]
        if not fitting:
            sides = ", ".join(str(reach.side) for reach in plan.reaches)
            return session.failed(
                FailureReason.UNREACHABLE,
                f"{name} lies {where}: no room for the body in front of side(s) {sides}",
            )
        log.info(
            "collect %r %s: sides %s (refused: %s)",
            session.node_id,
            where,
            [(r.side, round(r.depth_m, 2), round(r.tcp_ahead_m, 2)) for r in fitting],
            "; ".join(plan.refused) or "none",
        )
        moved = MotionResult(False, "no side tried")
        reach = fitting[0]
        # The robot may stand on the blanket (a mat lower than its legs' sweep): beside a
        # table it often lies where the body must sit.
        ignore = (session.node_id, blanket_node.id)
        looked_back = 0.0
        for reach in fitting[: cfg.max_refusals]:
            for looked_back in under.look_back_m:  # nearer when the floor behind is short
                moved = session.go_to(pose_along(reach.start, -looked_back), ignore=ignore)
                if moved.success or moved.duration_s > 0.0:
                    break
            if moved.success or moved.duration_s > 0.0:
                break
        if not moved.success:
            return session.failed(
                base_failure(moved),
                f"could not reach {where} (gap {reach.gap_z:.2f} m, side {reach.side}):"
                f" {moved.message}",
            )
        session.measures["under_side"] = float(reach.side)
        session.measures["under_depth_m"] = round(reach.depth_m, 3)
        sat = session.sit()
        if not sat.success:
            session.stand()
            return session.failed(FailureReason.BLOCKED, f"could not sit: {sat.message}")
        refined = self._refined_reach(session, table, footprint, reach)
        if isinstance(refined, str):
            session.stand()
            return session.failed(FailureReason.UNREACHABLE, f"{name} lies {where}: {refined}")
        reach = refined or reach
        session.measures["under_depth_m"] = round(reach.depth_m, 3)
        session.measures["arm_clearance_m"] = round(reach.arm_clearance_m, 3)
        session.measures["approach_turn_rad"] = round(
            math.remainder(reach.approach_yaw - reach.grasp.yaw, math.tau), 3
        )
        # From the look, or from where the navigator parked: within its goal tolerance,
        # which put the hand 0.16 m aside, on a leg (household goal seed 2).
        here = session.base_pose()
        session.measures["start_miss_m"] = round(
            math.hypot(here.x - reach.start.x, here.y - reach.start.y), 3
        )
        closer = (
            moved
            if same_place(here, reach.start, within_m=0.01, within_rad=0.02)
            else session.drive(reach.start)
        )
        if not closer.success:
            return self._back_out(
                session, reach, FailureReason.BLOCKED, f"could not sit closer: {closer.message}"
            )
        session.open_gripper()
        hand = reach.approach_yaw
        ready = session.move_arm(self._ahead(session, reach, reach.tcp_in_ahead_m, reach.tcp_z))
        if ready.success:  # the hand in under the edge, the wrist still outside
            ready = session.move_arm(self._ahead(session, reach, reach.tcp_ahead_m, reach.tcp_z))
        if not ready.success:
            return self._back_out(
                session, reach, arm_failure(ready), f"cannot reach in low: {ready.message}"
            )
        for goal in (reach.pregrasp, reach.grasp):  # the arm held, the base drives it in
            if same_place(session.base_pose(), goal, within_m=0.005, within_rad=0.01):
                continue
            driven = session.drive(goal)
            if not driven.success:
                return self._back_out(
                    session, reach, FailureReason.BLOCKED, f"could not reach in: {driven.message}"
                )
        inserted = session.move_arm(level_grasp([*reach.tcp_xy, reach.tcp_z], hand))
        if not inserted.success:  # what the base's stop left off, if the arm can
            log.info("collect %r: the last way in: %s", session.node_id, inserted.message)
        closed = session.close_gripper()
        session.measures["grasp_width_m"] = round(closed.width_m, 4)
        if not closed.holding:
            return self._back_out(
                session, reach, FailureReason.NO_GRASP, f"closed on nothing {where}"
            )
        session.move_arm(raised(session.gripper_pose(), under.lift_m))
        lifted_z = reach.tcp_z + under.lift_m
        pulled = session.drive(reach.pregrasp)
        if pulled.success:
            pulled = session.drive(reach.start)
        if pulled.success:
            pulled = session.move_arm(self._ahead(session, reach, reach.tcp_out_ahead_m, lifted_z))
        if not pulled.success:
            log.info("collect %r: drawing it out: %s", session.node_id, pulled.message)
        self._clear_back(session, reach)
        session.stand()
        grasp = ObjectGrasp(
            np.array([*reach.tcp_xy, reach.tcp_z]),
            hand + math.pi / 2.0,
            reach.width_m,
            footprint.bottom_z,
            footprint.height_m,
        )
        if not session.holding:
            session.make_safe(back_off_m=0.3)
            return session.failed(FailureReason.SLIPPED, f"lost {name} pulling it out")
        self._carry(session, grasp)
        return self._place(session, blanket_node, footprint, grasp)

    def _refined_reach(
        self, session: GraspSession, table: Underside, footprint: Footprint, reach: UnderReach
    ) -> UnderReach | str | None:
        """The reach through the same side for the object as a frame taken sitting shows
        it (from in front of the table, under its edge); None if it does not show, why not
        when that side cannot take it after all."""
        cfg = self.config
        session.observe()
        face = points_in(
            session.view_pairs()[-1:],
            table.rect.grown(0.3),
            reach.gap_z - 0.02,
            table.top_z,
        )
        offset = face_offset(face, table, reach.side, cfg.under)
        log.debug(
            "collect %r: %d face points, the side %s m off", session.node_id, len(face), offset
        )
        if offset is not None:
            session.measures["face_offset_m"] = round(offset, 3)
            table = shifted(table, reach.side, offset)
        # Wider round it than from above: the node's points (the toy seen through the gap
        # from afar) are often a part of it; under the gap there is nothing else.
        near = points_in(
            session.view_pairs()[-1:],
            footprint.rect.grown(cfg.under.refine_margin_m),
            footprint.bottom_z + cfg.floor_band_m,
            min(footprint.top_z + cfg.refine_margin_m, reach.gap_z - 0.01),
        )
        near = nearest_cluster(near, footprint.center_xy)  # not the ball beside it
        refined = self._footprint(near) if len(near) >= 20 else None
        if refined is None:
            return None
        session.measures["refined_points"] = float(len(near))
        session.measures["object_width_m"] = round(float(np.min(refined.size_m)), 3)
        here = session.base_pose()
        refined = completed(refined, (here.x, here.y), max_depth_m=cfg.under.max_width_m)
        table = covering(table, refined, cfg.under)
        log.debug("collect %r: the object seen sitting: %s", session.node_id, refined.rect)
        plan = plan_under_reach(table, refined, cfg.under, cfg.under.max_width_m, seen_near=True)
        same = next((r for r in plan.reaches if r.side == reach.side), None)
        if same is None:
            return "; ".join(plan.refused) or f"side {reach.side} refused"
        return same

    def _back_out(
        self, session: GraspSession, reach: UnderReach, reason: FailureReason, message: str
    ) -> SkillResult:
        """Let go, drive the base back with the hand level under the edge, draw the hand
        out, stand and stow: the hand never rises under the table."""
        session.open_gripper()
        session.drive(reach.pregrasp)
        session.drive(reach.start)
        session.move_arm(self._ahead(session, reach, reach.tcp_in_ahead_m, reach.tcp_z))
        self._clear_back(session, reach)
        session.stand()
        session.stow()
        return session.failed(reason, message)

    def _clear_back(self, session: GraspSession, reach: UnderReach) -> None:
        """Back off from the table before standing, straight, as far as the object needs
        and `stand_clear_m` more. (Further, or through the navigator, left the robot
        against a room's edge or a cabinet behind it, from where it could not plan a
        way out; measured on household seeds 4, 9 and 10.)"""
        session.back_off(reach.back_off_m)

    @staticmethod
    def _ahead(
        session: GraspSession, reach: UnderReach, ahead_m: float, z: float
    ) -> NDArray[np.float64]:
        """A level hand `ahead_m` ahead of the base (and `reach.tcp_left_m` left of its
        axis) at height `z`, its approach along the reach's."""
        base = session.base_pose()
        heading = np.array([math.cos(base.yaw), math.sin(base.yaw)])
        left = np.array([-heading[1], heading[0]])
        xy = np.array([base.x, base.y]) + ahead_m * heading + reach.tcp_left_m * left
        return level_grasp([*xy, z], reach.approach_yaw)

    def _walk_facing(
        self,
        session: GraspSession,
        target_xy: NDArray[np.float64],
        distances_m: tuple[float, ...],
        ignore: tuple[NodeId, ...],
    ) -> MotionResult:
        """Walk to face `target_xy` from one of `distances_m` (the first preferred), from
        any bearing round it: the poses the navigator has a way to (`walk_lengths_m`),
        shortest way first, a less preferred distance counting `distance_cost` more per
        metre off the first. Only the robot's side and a few bearings round it (the old
        walk up) missed the one way out of a pocket between the coffee table, the chair
        and the cabinet (household seed 4: every pose 1.3 m from the blanket was off the
        floor, in the sofa or out of reach of the pocket). The poses without a way follow,
        preferred first (the walk retries with a tighter margin, the query does not:
        household seed 10). The first pose reached, or walked towards, ends it."""
        cfg = self.config
        here = session.base_pose()
        bearing = math.atan2(here.y - target_xy[1], here.x - target_xy[0])
        poses: list[SE2Pose] = []
        extra: list[float] = []
        for distance in distances_m:
            for k in range(cfg.walk_bearings):
                angle = bearing + math.tau * k / cfg.walk_bearings
                away = target_xy + np.array([math.cos(angle), math.sin(angle)])
                poses.append(facing_pose(target_xy, away, distance))
                turn = abs(math.remainder(angle - bearing, math.tau))
                extra.append(
                    cfg.distance_cost * abs(distance - distances_m[0]) + cfg.turn_cost_m * turn
                )
        lengths = walk_lengths_m(session.context, poses, ignore=ignore)
        ranked = sorted(
            (length + cost, index)
            for index, (length, cost) in enumerate(zip(lengths, extra, strict=True))
            if length is not None
        )
        # Then the others, preferred first: the navigator's walk may still find a way its
        # query does not (it retries with a tighter margin beside the body).
        order = [index for _, index in ranked]
        order += sorted(set(range(len(poses))) - set(order), key=lambda index: extra[index])
        moved = MotionResult(False, "no pose tried")
        for index in order[: cfg.max_walk_tries]:
            moved = session.go_to(poses[index], ignore=ignore)
            if moved.success or moved.duration_s > 0.0:
                break
        return moved

    def _carry(self, session: GraspSession, grasp: ObjectGrasp) -> None:
        """Carry it high and close to the body: out of the camera's view (and nearer than
        its depth range), so that the look at the blanket does not see it in the hand."""
        cfg = self.config
        base = session.base_pose()
        heading = np.array([math.cos(base.yaw), math.sin(base.yaw)])
        carry_xy = np.array([base.x, base.y]) + cfg.carry_ahead_m * heading
        carry = top_down_grasp(np.array([*carry_xy, cfg.carry_z_m]), grasp.closing_yaw)
        carry[:3, :3] = session.gripper_pose()[:3, :3]
        if not session.move_arm(carry).success:
            log.info("collect %r: carry pose not reached", session.node_id)

    def _grasp(
        self, session: GraspSession, grasp: ObjectGrasp
    ) -> NDArray[np.float64] | SkillResult:
        """Close across the object; retry lower, then turned a quarter (if it fits)."""
        cfg = self.config
        session.open_gripper()
        tries = [(0.0, 0.0), (cfg.retry_lower_m, 0.0), (0.0, math.pi / 2.0)]
        last = "no grasp tried"
        base_yaw = session.base_pose().yaw
        for lower, turn in tries:
            point = grasp.center_m.copy()
            point[2] = max(grasp.bottom_z + cfg.min_tcp_z_m, point[2] - lower)
            pose = top_down_grasp(point, natural_closing_yaw(grasp.closing_yaw + turn, base_yaw))
            pre = raised(pose, cfg.pregrasp_m)
            reached = session.reach(pre)
            if not reached.success and arm_failure(reached) is FailureReason.UNREACHABLE:
                session.make_safe(back_off_m=0.3)
                return session.failed(
                    FailureReason.UNREACHABLE, f"cannot reach the object: {reached.message}"
                )
            session.move_arm(pose)
            closed = session.close_gripper()
            session.measures["grasp_width_m"] = round(closed.width_m, 4)
            if closed.holding:
                return pose
            last = f"closed on nothing ({lower:.3f} m lower, turned {turn:.2f} rad)"
            log.info("collect %r: %s; retrying", session.node_id, last)
            session.open_gripper()
            session.move_arm(pre)
        session.make_safe(back_off_m=0.3)
        return session.failed(FailureReason.NO_GRASP, f"{last} after {session.attempts} attempts")

    def _place(
        self,
        session: GraspSession,
        blanket_node: ObjectNode,
        footprint: Footprint,
        grasp: ObjectGrasp,
    ) -> SkillResult:
        cfg = self.config
        graph = session.context.graph
        context = session.context
        if context.notify_action is not None and session.node_id in graph:
            # The object is in the hand: from the looks that follow, perception takes a
            # toy seen anywhere (on the blanket) as this one moved, not as a second toy.
            context.notify_action(Skill.COLLECT, session.node_id)
        # Look at the blanket from near first: the graph may know only a part of it.
        blanket = footprint_from_points(blanket_node.points, min_height_m=1.0)
        assert blanket is not None
        moved = self._walk_facing(
            session, blanket.center_xy, cfg.blanket_look_distances_m, (session.node_id,)
        )
        if not moved.success:
            session.make_safe(back_off_m=0.3)  # lets go of the object where it is
            return session.failed(base_failure(moved), f"could not carry it: {moved.message}")
        session.look()
        if blanket_node.id in graph:
            blanket = (
                footprint_from_points(graph.node(blanket_node.id).points, min_height_m=1.0)
                or blanket
            )
        session.measures["blanket_area_m2"] = round(float(np.prod(blanket.size_m)), 3)
        occupied = [
            np.asarray(node.points, dtype=np.float64)[:, :2]
            for node in graph.non_root_nodes()
            if node.id not in (session.node_id, blanket_node.id) and len(node.points)
        ]
        others = np.concatenate(occupied) if occupied else np.zeros((0, 2))
        others = others[blanket.rect.grown(0.1).contains(others)]
        radius = float(np.linalg.norm(footprint.rect.half_extents))
        spot = place_point(blanket, others, radius, cfg.place_inset_m)
        if spot is None:  # a small blanket: its middle, whatever hangs over
            spot = blanket.center_xy.copy()
        # The body's front stands over the blanket's edge: a mat lower than the legs'
        # sweep (the navigator takes every node for an obstacle).
        moved = self._walk_facing(
            session, spot, (cfg.place_distance_m,), (session.node_id, blanket_node.id)
        )
        if not moved.success:
            session.make_safe(back_off_m=0.3)  # lets go of the object where it is
            return session.failed(base_failure(moved), f"could not carry it: {moved.message}")
        # The TCP holds the object `grasp.center_m[2] - grasp.bottom_z` above its bottom.
        hold_m = float(grasp.center_m[2] - grasp.bottom_z)
        place_z = blanket.top_z + hold_m + cfg.place_drop_m
        place = top_down_grasp(np.array([spot[0], spot[1], place_z]), grasp.closing_yaw)
        place[:3, :3] = session.gripper_pose()[:3, :3]  # as held: keep the hand's turn
        session.move_arm(raised(place, cfg.pregrasp_m))
        session.move_arm(place)
        session.open_gripper()
        session.retract_hand(up_m=0.12, back_m=0.0)
        session.back_off(cfg.back_off_m)
        session.stow()
        session.measures["placed_x_m"] = round(float(spot[0]), 3)
        session.measures["placed_y_m"] = round(float(spot[1]), 3)
        seen = 0
        for _ in range(cfg.reveal_looks):
            session.look()
            # round the spot (a ball rolls a little), on the blanket
            around = Rectangle(spot, blanket.rect.yaw, np.array([radius + 0.12, radius + 0.12]))
            points = points_in(
                session.view_pairs()[-1:],
                around,
                blanket.top_z + 0.02,
                blanket.top_z + grasp.height_m + 0.05,
            )
            seen = max(seen, int(np.count_nonzero(blanket.rect.contains(points[:, :2]))))
        session.measures["seen_points"] = float(seen)
        if seen < cfg.min_seen_points:
            return session.failed(
                FailureReason.SLIPPED,
                f"nothing seen on the blanket where {session.node_id!r} was put down",
                moved=(session.node_id,),
            )
        return session.succeeded("put on the blanket", moved=(session.node_id,))
