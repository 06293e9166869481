"""The `open` skill: a cabinet door about its hinge or a drawer along its slide, by the handle.

Paper, Sec. III-D: find the handle node and its door or drawer; PCA of the handle's points
gives its axis, the panel's points the front normal; approach, grasp, pull with
compliance and adjust the motion by feedback; retry a missed grasp with other parameters.
The program, step by step (all geometry from the graph, `handle_geometry.py`):

1. Resolve the named node (handle, door, drawer or unit) to one handle, its panel and
   unit (`open_target.py`). Nothing openable or no geometry: `TARGET_LOST`.
2. Walk to a viewing pose in front of the handle (far enough for the camera to see it
   whole) and look `near_looks` times: points from afar are sparse and noisy.
3. Estimate the front plane (normal out), the handle bar (centre, axis, standoff) and
   the articulation: a hinged door or a sliding drawer, from the handle's axis (a door's
   hinge runs along its handle) and the panel's and unit's labels. A door's hinge is on
   the panel edge far from the handle.
4. Step in to the grasp pose and grasp: approach along the normal (tilted down for low
   handles), close; a grasp that closes on nothing is retried with the next variant of
   `grasp_variants` (deeper, shifted along the bar, tilted, rolled), then `NO_GRASP`.
5. Pull in small steps along the estimated arc (door, about the hinge) or line (drawer),
   re-estimating the hinge or the slide direction from where the gripper actually went
   (the handle is held rigidly, so the gripper's poses are the handle's). When the arm
   runs out of reach, or the swinging door would reach the robot's body, the base moves
   instead, holding the handle: about the hinge for a door (so robot and door keep
   their relative pose), straight back for a drawer. A drawer that stops following has
   reached the end of its slide.
6. Let go, back off, stow the arm and turn to face what was opened, so that the next
   look (the loop's, after `notify_action`) sees inside. The program does not look after
   acting: objects seen before `notify_action` would not be attached `inside`.

Success is the skill's own measure (`opened_rad`, `pulled_m`), never simulator state.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

from curiousbot import categories as cat
from curiousbot.graph.node import NodeId
from curiousbot.graph.skill import Skill
from curiousbot.planning.affordances import Affordances
from curiousbot.robots.base import Frame, MotionResult, SE2Pose
from curiousbot.skills.base import FailureReason, SkillContext, SkillResult
from curiousbot.skills.handle_depth import find_handle, refine_handle
from curiousbot.skills.handle_geometry import (
    UP,
    FrontPlane,
    HandleEstimate,
    HingeEstimate,
    estimate_handle,
    estimate_hinge,
    fit_front_plane,
    hinge_from_track,
    line_from_track,
    opening_sign,
    rotate_about_axis_z,
    turn_about_z,
)
from curiousbot.skills.open_clearance import (
    Box2,
    Segment2,
    path_clear,
    pose_clear,
    segment_distance,
    sight_clear,
)
from curiousbot.skills.open_target import (
    PANELS,
    UNITS,
    OpenParts,
    PartResolver,
    follow_node,
)

log = logging.getLogger(__name__)

Matrix = NDArray[np.float64]


class Articulation(StrEnum):
    """How the panel moves: about a vertical hinge or along a slide."""

    DOOR = "door"
    DRAWER = "drawer"


class GraspVariant(BaseModel):
    """One set of grasp parameters; retries walk the list in order.

    Offsets are metres relative to the estimated bar centre: `deeper_m` along the approach,
    `along_m` along the bar, `across_m` along the closing axis; `tilt_rad` tilts the
    approach further down; `flip_roll` turns the hand half a turn about the approach.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)
    deeper_m: float = 0.0
    along_m: float = 0.0
    across_m: float = 0.0
    tilt_rad: float = 0.0
    flip_roll: bool = False


def _default_variants() -> tuple[GraspVariant, ...]:
    return (
        GraspVariant(),
        GraspVariant(deeper_m=0.012),
        GraspVariant(tilt_rad=0.3, deeper_m=0.006),
        GraspVariant(along_m=0.025, flip_roll=True),
        GraspVariant(along_m=-0.025, deeper_m=-0.01),
    )


class OpenConfig(BaseModel):
    """Settings of the `open` skill (SI units). Defaults found on the simulated Spot;
    see docs/skills.md for what each does and how it was measured."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    # -- approach and the near look
    view_camera_distance_m: float = Field(0.7, gt=0.0)  # camera to handle, horizontally
    camera_ahead_m: float = Field(0.57, ge=0.0)  # front camera ahead of the base centre
    camera_height_m: float = Field(0.57, gt=0.0)
    camera_up_view_rad: float = Field(0.27, gt=0.0)  # optical axis to the top of the view
    near_looks: int = Field(2, ge=0, le=5)
    min_panel_points: int = Field(20, ge=3)
    door_standoff_m: float = Field(1.0, gt=0.3)  # base centre to the handle, along the normal
    door_side_m: float = Field(0.10)  # ... and sideways, away from the hinge
    drawer_standoff_m: float = Field(0.85, gt=0.3)
    # (out, sideways) offsets tried in turn until the stand is clear of the graph's boxes
    stand_offsets_m: tuple[tuple[float, float], ...] = (
        (0.0, 0.0),
        (0.0, 0.1),
        (0.0, -0.1),
        (0.1, 0.0),
        (0.1, 0.15),
        (0.1, -0.15),
    )
    navigation_tolerance_m: float = Field(0.15, gt=0.0)  # a go_to ending nearer is good enough

    # -- grasp
    grasp_depth_m: float = Field(0.012)  # TCP past the bar centre (fingers wrap the bar)
    bar_half_thickness_m: float = Field(0.008, ge=0.0)
    pregrasp_m: float = Field(0.12, gt=0.0)  # start this far back along the approach
    tilt_start_height_m: float = Field(0.45)  # handles below this get a downward approach
    tilt_full_height_m: float = Field(0.2)  # ... reaching max_tilt_rad this low
    max_tilt_rad: float = Field(0.6, ge=0.0, le=1.2)
    grasp_variants: tuple[GraspVariant, ...] = Field(default_factory=_default_variants)

    # -- pull
    door_step_rad: float = Field(0.1, gt=0.0, le=0.3)
    door_step_arc_m: float = Field(0.06, gt=0.0)  # wide doors: at most this much arc a step
    door_target_rad: float = Field(1.3, gt=0.0, le=2.0)
    door_success_rad: float = Field(0.9, gt=0.0)
    hinge_refit_rad: float = Field(0.15, gt=0.0)  # refit the hinge once turned this far
    drawer_step_m: float = Field(0.05, gt=0.0)
    drawer_max_m: float = Field(0.75, gt=0.0)
    drawer_success_m: float = Field(0.12, gt=0.0)  # pulled at least this far
    drawer_turn_is_door_rad: float = Field(0.06, gt=0.0)  # a pulled handle turning: a door
    drawer_clear_m: float = Field(0.15, ge=0.0)  # handle this close to the body: base steps back
    stall_fraction: float = Field(0.3, gt=0.0, lt=1.0)  # moved less of a step: stalled
    base_assist_timeout_s: float = Field(4.0, gt=0.0)
    body_half_length_m: float = Field(0.55, gt=0.0)  # the robot's footprint, for the door
    body_half_width_m: float = Field(0.33, gt=0.0)  # sweep (legs included)
    body_top_m: float = Field(0.8, gt=0.0)  # what starts higher, the body passes under
    sweep_margin_m: float = Field(0.08, ge=0.0)
    orbit_margin_m: float = Field(0.0, ge=0.0)  # boxes from perception are generous already
    max_steps: int = Field(40, ge=1)

    # -- release and the look inside
    retract_m: float = Field(0.08, ge=0.0)
    clearance_margin_m: float = Field(0.05, ge=0.0)
    ready_ahead_m: float = Field(0.69, gt=0.0)  # the arm's ready pose: ahead of the base
    ready_height_m: float = Field(0.52, gt=0.0)  # ... this high, pointing down
    hand_margin_m: float = Field(0.12, ge=0.0)  # hand to the door on its way to ready
    retreat_steps_m: tuple[float, ...] = (0.0, 0.15, 0.3, 0.45, 0.6)
    floor_clear_m: float = Field(0.05, ge=0.0)  # boxes lower than this do not block the legs
    door_view_camera_m: float = Field(0.85, gt=0.0)  # camera to the opening, for the look
    drawer_view_camera_m: float = Field(0.6, gt=0.0)
    inside_depth_m: float = Field(0.15, ge=0.0)  # what to look at: this far in from the front


@dataclass(frozen=True)
class OpenGeometry:
    """Everything the motion needs, in the world frame."""

    parts: OpenParts
    plane: FrontPlane
    handle: HandleEstimate
    articulation: Articulation
    hinge: HingeEstimate | None
    door_width_m: float | None  # hinge to the free edge
    panel_centre: NDArray[np.float64] | None
    votes: dict[str, float]


@dataclass(frozen=True)
class _PullOutcome:
    """How a pull ended; `switch_to` when the track said the articulation is the other
    one (with the hinge fit to it, and the progress so far: rad or m)."""

    ok: bool
    message: str
    switch_to: Articulation | None = None
    hinge: HingeEstimate | None = None
    progress: float = 0.0


@dataclass
class _Clock:
    """Robot time of the motions (the protocol has no clock; motions report durations)."""

    motion_s: float = 0.0
    gripper_s: float = 0.0
    gripper_action_s: float = 0.8

    def add(self, result: MotionResult) -> MotionResult:
        self.motion_s += float(result.duration_s)
        return result

    def gripper(self) -> None:
        self.gripper_s += self.gripper_action_s

    @property
    def total_s(self) -> float:
        return self.motion_s + self.gripper_s


@dataclass
class _Run:
    """State of one run: what was measured and done, for the result."""

    context: SkillContext
    node_id: NodeId
    clock: _Clock = field(default_factory=_Clock)
    attempts: int = 0
    measures: dict[str, float] = field(default_factory=dict)
    holding: bool = False
    arm_used: bool = False  # the arm left its stow: release and stow at the end
    door_leaf: Segment2 | None = None  # the door as the pull left it (hinge to free edge)
    drawer_shift_m: float = 0.0  # how far the drawer came out


def _pose(position: NDArray[np.float64], rotation: NDArray[np.float64]) -> Matrix:
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = position
    return out


def _to_odom(context: SkillContext, pose_world: SE2Pose) -> SE2Pose:
    return SE2Pose.from_matrix(context.to_odom(pose_world.matrix()))


def _box_distance(pose: SE2Pose, box: Box2) -> float:
    """Distance from the base centre to a floor box (0 inside)."""
    gap = np.maximum(0.0, np.maximum(box.low - [pose.x, pose.y], [pose.x, pose.y] - box.high))
    return float(np.linalg.norm(gap))


def _horizontal(vector: NDArray[np.float64]) -> NDArray[np.float64]:
    v = np.array([vector[0], vector[1], 0.0])
    return v / max(float(np.linalg.norm(v)), 1e-12)


class OpenSkill:
    """`SkillProgram` for `Skill.OPEN` (see the module docstring)."""

    skill = Skill.OPEN

    def __init__(
        self, config: OpenConfig | None = None, affordances: Affordances | None = None
    ) -> None:
        self.config = config or OpenConfig()
        self.affordances = affordances or Affordances()
        # Points to use instead of a node's (this run only): a named handle whose node the
        # constructor moved elsewhere during the skill's own looks.
        self._points_override: dict[NodeId, NDArray[np.float64]] = {}

    # -- the program ---------------------------------------------------------------------
    def run(self, context: SkillContext, node_id: NodeId) -> SkillResult:
        run = _Run(context, node_id)
        self._points_override = {}
        resolver = PartResolver(context.graph, self.affordances)
        base = context.base_pose_world()
        parts = resolver.resolve(node_id, (base.x, base.y))
        if parts is None:
            return self._fail(run, FailureReason.TARGET_LOST, f"{node_id!r} is not openable")
        aim = self._aim_point(context, parts)
        if aim is None:
            return self._fail(run, FailureReason.TARGET_LOST, f"{node_id!r} has no geometry")

        # Walk to where the camera sees the handle whole, and look from near.
        plane_guess = self._plane(context, parts, aim)
        normal = (
            plane_guess.normal if plane_guess is not None else self._towards_robot(context, aim)
        )
        view = self._view_pose(aim, normal)
        moved = run.clock.add(context.navigator.go_to(view))
        if not self._near(context, view, moved):
            message = f"cannot reach a view of {node_id!r}: {moved.message}"
            return self._fail(run, FailureReason.UNREACHABLE, message)
        centres = {key: self._centre(context, i) for key, i in self._part_items(parts)}
        before = {i: self._points(context, i).copy() for _, i in self._part_items(parts)}
        frames = [context.look() for _ in range(self.config.near_looks)]
        # Near points go to the world through the latest correction, the one the arm's
        # commands go back through: exact in the robot's odometry frame whatever the
        # SLAM error of the frame (the base stood still between the looks).
        world_T_odom = context.world_T_odom()
        views = [(frame, world_T_odom @ frame.world_T_camera_odom) for frame in frames]
        followed = self._follow(context, resolver, parts, centres)
        if followed is not None and followed.handle is None and parts.handle is not None:
            # The named handle's node went elsewhere (or away) in the looks, and nothing
            # stands where it was: keep what the graph knew of it (and its panel) before.
            log.info(
                "open: handle %r moved off in the looks; using its points from before", parts.handle
            )
            panel = followed.panel if followed.panel is not None else parts.panel
            self._points_override = {
                i: before[i] for i in (parts.handle, panel) if i is not None and i in before
            }
            followed = OpenParts(
                followed.named, followed.named_category, parts.handle, panel, followed.unit
            )
        if followed is None or (followed.handle is None and followed.panel is None):
            return self._fail(run, FailureReason.TARGET_LOST, f"no handle found for {node_id!r}")
        parts = followed
        geometry = self._estimate(context, parts, views)
        if geometry is None and parts.handle is None:
            return self._fail(run, FailureReason.TARGET_LOST, f"no handle found for {node_id!r}")
        if geometry is None:
            return self._fail(
                run, FailureReason.TARGET_LOST, f"the handle of {node_id!r} has no usable geometry"
            )
        run.measures["door"] = float(geometry.articulation is Articulation.DOOR)
        log.info(
            "open %r: handle %r, panel %r, unit %r, %s (votes %s), handle at %s axis %s",
            node_id,
            parts.handle,
            parts.panel,
            parts.unit,
            geometry.articulation.value,
            geometry.votes,
            np.round(geometry.handle.centre, 3),
            np.round(geometry.handle.axis, 2),
        )

        # Step in, grasp, pull, let go.
        stand = self._grasp_stand(context, geometry)
        moved = run.clock.add(context.navigator.go_to(stand))
        if not self._near(context, stand, moved):
            return self._fail(
                run, FailureReason.UNREACHABLE, f"cannot stand at the handle: {moved.message}"
            )
        grasped, why = self._grasp(run, geometry)
        if not grasped:
            reason = FailureReason.UNREACHABLE if why == "unreachable" else FailureReason.NO_GRASP
            return self._fail(run, reason, f"no grasp on handle {parts.handle!r} ({why})", geometry)
        ok, message = self._pull(run, geometry)
        if not ok:
            reason = FailureReason.SLIPPED if "slipped" in message else FailureReason.BLOCKED
            return self._fail(run, reason, message, geometry)
        self._release(run, geometry)
        return SkillResult(
            skill=self.skill,
            node_id=node_id,
            success=True,
            message=message,
            moved=tuple(i for i in (parts.panel, parts.handle) if i is not None),
            duration_s=run.clock.total_s,
            attempts=max(1, run.attempts),
            measures=dict(run.measures),
        )

    # -- failure: leave the robot safe ---------------------------------------------------
    def _fail(
        self,
        run: _Run,
        reason: FailureReason,
        message: str,
        geometry: OpenGeometry | None = None,
    ) -> SkillResult:
        log.info("open %r failed (%s): %s", run.node_id, reason.value, message)
        self._release(run, geometry, face=False)
        return SkillResult.failed(
            self.skill,
            run.node_id,
            reason,
            message,
            duration_s=run.clock.total_s,
            attempts=max(1, run.attempts),
            measures=dict(run.measures),
        )

    # -- geometry from the graph ---------------------------------------------------------
    @staticmethod
    def _part_items(parts: OpenParts) -> list[tuple[str, NodeId]]:
        items = [("handle", parts.handle), ("panel", parts.panel), ("unit", parts.unit)]
        return [(key, i) for key, i in items if i is not None]

    @staticmethod
    def _centre(context: SkillContext, node_id: NodeId) -> NDArray[np.float64] | None:
        node = context.graph.node(node_id)
        if node.centroid is not None:
            return np.asarray(node.centroid, dtype=np.float64)
        if node.has_bounds:
            assert node.bounds_min is not None and node.bounds_max is not None
            return (node.bounds_min + node.bounds_max) / 2.0
        return None

    def _points(self, context: SkillContext, node_id: NodeId | None) -> NDArray[np.float64]:
        if node_id is not None and node_id in self._points_override:
            return self._points_override[node_id]
        if node_id is None or node_id not in context.graph:
            return np.zeros((0, 3))
        return np.asarray(context.graph.node(node_id).points, dtype=np.float64)

    def _aim_point(self, context: SkillContext, parts: OpenParts) -> NDArray[np.float64] | None:
        """Where to look: the handle's centre, else the panel's, else the unit's front."""
        for node_id in (parts.handle, parts.panel, parts.unit):
            if node_id is not None:
                centre = self._centre(context, node_id)
                if centre is not None:
                    return centre
        return None

    def _towards_robot(
        self, context: SkillContext, point: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        base = context.base_pose_world()
        return _horizontal(np.array([base.x - point[0], base.y - point[1], 0.0]))

    def _plane(
        self, context: SkillContext, parts: OpenParts, aim: NDArray[np.float64]
    ) -> FrontPlane | None:
        """The front plane: from the panel's points, else the unit's points near the aim
        (its front around the handle), else None."""
        base = context.base_pose_world()
        viewpoint = (base.x, base.y)
        cfg = self.config
        panel = self._points(context, parts.panel)
        plane = fit_front_plane(panel, viewpoint, min_points=cfg.min_panel_points)
        if plane is not None:
            return plane
        unit = self._points(context, parts.unit)
        if len(unit):
            near = unit[np.linalg.norm(unit[:, :2] - aim[:2], axis=1) < 0.35]
            plane = fit_front_plane(near, viewpoint, min_points=cfg.min_panel_points)
        return plane

    def _view_pose(self, aim: NDArray[np.float64], normal: NDArray[np.float64]) -> SE2Pose:
        """A base pose facing `aim` along -normal, far enough that the camera sees it whole
        (also its height: the camera cannot tilt up)."""
        cfg = self.config
        above = max(0.0, float(aim[2]) + 0.1 - cfg.camera_height_m)
        camera_m = max(cfg.view_camera_distance_m, above / math.tan(cfg.camera_up_view_rad))
        base_m = camera_m + cfg.camera_ahead_m
        xy = aim[:2] + base_m * normal[:2]
        return SE2Pose(float(xy[0]), float(xy[1]), math.atan2(-normal[1], -normal[0]))

    def _near(self, context: SkillContext, goal: SE2Pose, result: MotionResult) -> bool:
        if result.success:
            return True
        here = context.base_pose_world()
        return math.hypot(here.x - goal.x, here.y - goal.y) <= self.config.navigation_tolerance_m

    def _follow(
        self,
        context: SkillContext,
        resolver: PartResolver,
        parts: OpenParts,
        centres: dict[str, NDArray[np.float64] | None],
    ) -> OpenParts | None:
        """The parts again after the looks (ids may have merged); a named panel or unit
        that got its handle only now resolves to it."""
        graph = context.graph
        handle = follow_node(
            graph,
            parts.handle,
            centres.get("handle"),
            (cat.HANDLE,),
            self.affordances,
            radius_m=0.08,
            max_jump_m=0.08,
        )
        if handle is None and parts.handle is not None:
            # Lost: resolve again only from a panel that still stands where it was.
            panel = follow_node(
                graph, parts.panel, centres.get("panel"), PANELS, self.affordances, max_jump_m=0.1
            )
            unit = follow_node(
                graph, parts.unit, centres.get("unit"), UNITS, self.affordances, radius_m=0.3
            )
            return OpenParts(parts.named, parts.named_category, None, panel, unit)
        panel = follow_node(graph, parts.panel, centres.get("panel"), PANELS, self.affordances)
        unit = follow_node(
            graph, parts.unit, centres.get("unit"), UNITS, self.affordances, radius_m=0.3
        )
        if handle is None:
            owner = panel if panel is not None else unit
            if owner is None:
                return None
            base = context.base_pose_world()
            again = resolver.resolve(owner, (base.x, base.y))
            if again is None:
                return None
            handle = again.handle
            panel = panel if panel is not None else again.panel
        if handle is not None and panel is None:
            panel = resolver.panel_of(handle)
        if unit is None:
            unit = resolver.unit_of(panel if panel is not None else handle) if handle else None
        return OpenParts(parts.named, parts.named_category, handle, panel, unit)

    def _label_category(self, context: SkillContext, node_id: NodeId | None) -> str | None:
        if node_id is None or node_id not in context.graph:
            return None
        return self.affordances.category(context.graph.node(node_id).label)

    def _estimate(
        self,
        context: SkillContext,
        parts: OpenParts,
        views: list[tuple[Frame, Matrix]] | None = None,
    ) -> OpenGeometry | None:
        """The geometry from the graph's points, the bar refined from the near `views`;
        a panel without a handle node gets its bar from the views alone."""
        if parts.handle is None:
            found = self._handle_on_panel(context, parts, views or [])
            if found is None:
                return None
            plane, handle = found
            refined = None
        else:
            handle_points = self._points(context, parts.handle)
            if len(handle_points) == 0:
                return None
            centre = handle_points.mean(axis=0)
            plane_fit = self._plane(context, parts, centre)
            if plane_fit is None:  # no front to fit: face the robot
                normal = self._towards_robot(context, centre)
                plane_fit = FrontPlane(normal, centre - 0.04 * normal)
            plane = plane_fit
            bar = estimate_handle(
                handle_points, plane, bar_half_thickness_m=self.config.bar_half_thickness_m
            )
            if bar is None:
                return None
            handle = bar
            refined = refine_handle(views, plane, handle) if views else None
        if refined is not None:
            log.debug(
                "open: bar refined from %d near frame(s): %s -> %s",
                len(views or ()),
                np.round(handle.centre, 3),
                np.round(refined[1].centre, 3),
            )
            plane, handle = refined
        votes = self._articulation_votes(context, parts, handle)
        articulation = Articulation.DOOR if sum(votes.values()) > 0 else Articulation.DRAWER
        panel_points = self._points(context, parts.panel)
        panel_centre = panel_points.mean(axis=0) if len(panel_points) else None
        hinge = None
        width = None
        if articulation is Articulation.DOOR:
            hinge = estimate_hinge(panel_points, handle, plane)
            width = self._door_width(panel_points, plane, hinge, handle)
        return OpenGeometry(parts, plane, handle, articulation, hinge, width, panel_centre, votes)

    def _handle_on_panel(
        self, context: SkillContext, parts: OpenParts, views: list[tuple[Frame, Matrix]]
    ) -> tuple[FrontPlane, HandleEstimate] | None:
        """The bar standing proud of a door's or drawer's front, from the near views, when
        perception has no handle node for it (missed, or merged into another)."""
        panel = self._points(context, parts.panel)
        if not views or len(panel) < self.config.min_panel_points:
            return None
        plane = self._plane(context, parts, panel.mean(axis=0))
        if plane is None:
            return None
        along = plane.along_m(panel)
        extent = (
            (float(np.percentile(along, 2)), float(np.percentile(along, 98))),
            (float(np.percentile(panel[:, 2], 2)), float(np.percentile(panel[:, 2], 98))),
        )
        found = find_handle(views, plane, *extent)
        if found is not None:
            log.info(
                "open: no handle node for %r; found its bar at %s", parts.panel, found[1].centre
            )
        return found

    def _articulation_votes(
        self, context: SkillContext, parts: OpenParts, handle: HandleEstimate
    ) -> dict[str, float]:
        """Evidence for a hinged door (> 0) or a drawer (< 0): the handle's axis (a hinge
        runs along its handle; sure when the bar is clearly elongated) outweighs either
        label, which a detector may confuse (door/drawer, cabinet/drawer_unit)."""
        votes: dict[str, float] = {}
        panel = self._label_category(context, parts.panel)
        if panel in PANELS:
            votes["panel"] = 1.0 if panel == cat.DOOR else -1.0
        unit = self._label_category(context, parts.unit)
        if unit in UNITS:
            votes["unit"] = 1.0 if unit == cat.CABINET else -1.0
        if handle.elongation >= 2.0:
            weight = 1.5 if handle.elongation >= 3.0 else 0.75
            votes["handle_axis"] = weight if handle.vertical else -weight
        if not votes or sum(votes.values()) == 0.0:
            votes["default"] = -0.1  # a straight pull is the safer first guess
        return votes

    @staticmethod
    def _door_width(
        panel_points: NDArray[np.float64],
        plane: FrontPlane,
        hinge: HingeEstimate,
        handle: HandleEstimate,
    ) -> float:
        """Hinge to the door's free edge (the far extreme of its points past the handle)."""
        radius = hinge.radius_m
        if len(panel_points) < 20:
            return radius + 0.08
        hinge_along = float(plane.along_m(np.array([*hinge.hinge_xy, 0.0]))[0])
        handle_along = float(plane.along_m(handle.centre)[0])
        direction = 1.0 if handle_along >= hinge_along else -1.0
        along = (plane.along_m(panel_points) - hinge_along) * direction
        return float(max(radius + 0.03, np.percentile(along, 98)))

    # -- approach and grasp --------------------------------------------------------------
    def _grasp_stand(self, context: SkillContext, geometry: OpenGeometry) -> SE2Pose:
        """Where the base stands to grasp: facing the front, `*_standoff_m` out from the
        handle (a door: `door_side_m` past it, away from the hinge); the first of a few
        nearby poses clear of the graph's boxes (the unit and the moved parts left out)."""
        cfg = self.config
        n = geometry.plane.normal
        handle_xy = geometry.handle.centre[:2]
        if geometry.articulation is Articulation.DOOR and geometry.hinge is not None:
            away = _horizontal(np.array([*(handle_xy - geometry.hinge.hinge_xy), 0.0]))[:2]
            standoff, side = cfg.door_standoff_m, cfg.door_side_m
        else:
            away = geometry.plane.tangent[:2]
            standoff, side = cfg.drawer_standoff_m, 0.0
        yaw = math.atan2(-n[1], -n[0])
        boxes = [
            b for node_id, b in self._boxes(context, geometry) if node_id != geometry.parts.unit
        ]
        half = (cfg.body_half_length_m, cfg.body_half_width_m)
        first: SE2Pose | None = None
        for extra_out, extra_side in cfg.stand_offsets_m:
            xy = handle_xy + (standoff + extra_out) * n[:2] + (side + extra_side) * away
            pose = SE2Pose(float(xy[0]), float(xy[1]), yaw)
            first = first or pose
            if pose_clear(pose, *half, boxes, (), cfg.clearance_margin_m):
                return pose
        assert first is not None
        return first

    def _tilt(self, height_m: float, vertical_bar: bool) -> float:
        """How far the approach tilts down for a low handle. Only for a vertical bar: a
        tilted hand closes across a horizontal bar along a tilted line too, which pushes a
        light drawer off before both fingers hold (the base's backing off gives the reach
        a tilt would)."""
        cfg = self.config
        if height_m >= cfg.tilt_start_height_m or not vertical_bar:
            return 0.0
        span = max(cfg.tilt_start_height_m - cfg.tilt_full_height_m, 1e-6)
        share = min(1.0, (cfg.tilt_start_height_m - height_m) / span)
        return share * cfg.max_tilt_rad

    def _grasp_pose(self, geometry: OpenGeometry, variant: GraspVariant) -> Matrix:
        """world_T_gripper at the bar: z approaches into the panel (tilted down for low
        handles), y closes across the bar, x = y cross z points down for a vertical bar
        (the hand camera up) and along the tangent for a horizontal one."""
        handle = geometry.handle
        n = geometry.plane.normal
        tilt = min(1.2, self._tilt(float(handle.centre[2]), handle.vertical) + variant.tilt_rad)
        z = math.cos(tilt) * -n + math.sin(tilt) * -UP
        axis = handle.axis - float(handle.axis @ z) * z
        axis /= max(float(np.linalg.norm(axis)), 1e-9)
        y = np.cross(axis, z)
        y /= max(float(np.linalg.norm(y)), 1e-9)
        preferred_x = -UP if handle.vertical else geometry.plane.tangent
        if float(np.cross(y, z) @ preferred_x) < 0.0:
            y = -y
        if variant.flip_roll:
            y = -y
        x = np.cross(y, z)
        position = (
            handle.centre
            + (self.config.grasp_depth_m + variant.deeper_m) * z
            + variant.along_m * axis
            + variant.across_m * y
        )
        return _pose(position, np.column_stack([x, y, z]))

    def _move_arm_world(self, run: _Run, world_T_gripper: Matrix) -> MotionResult:
        context = run.context
        run.arm_used = True
        return run.clock.add(context.robot.move_arm(context.to_odom(world_T_gripper)))

    def _gripper_world(self, context: SkillContext) -> Matrix:
        return context.to_world(context.robot.gripper_pose())

    def _grasp(self, run: _Run, geometry: OpenGeometry) -> tuple[bool, str]:
        """Try the grasp variants in turn; (held, why not)."""
        robot = run.context.robot
        why = "no variant"
        unreachable = 0
        for variant in self.config.grasp_variants:
            run.attempts += 1
            grasp = self._grasp_pose(geometry, variant)
            pre = grasp.copy()
            pre[:3, 3] -= self.config.pregrasp_m * grasp[:3, 2]
            robot.open_gripper()
            run.clock.gripper()
            first = self._move_arm_world(run, pre)
            if not first.success and first.message.startswith("unreachable"):
                unreachable += 1
                why = "unreachable"
                continue
            final = self._move_arm_world(run, grasp)
            if not final.success and final.message.startswith("unreachable"):
                unreachable += 1
                why = "unreachable"
                self._move_arm_world(run, pre)
                continue
            closed = robot.close_gripper()
            run.clock.gripper()
            if closed.holding:
                run.holding = True
                run.measures["grasp_width_m"] = float(closed.width_m)
                log.info("open: holding after %d attempt(s) (%s)", run.attempts, variant)
                return True, ""
            why = f"closed on nothing ({closed.width_m:.3f} m)"
            log.info("open: grasp attempt %d closed on nothing; retrying", run.attempts)
            robot.open_gripper()
            run.clock.gripper()
            self._move_arm_world(run, pre)
        if unreachable == len(self.config.grasp_variants):
            return False, "unreachable"
        return False, why

    # -- pulling -------------------------------------------------------------------------
    def _base_assist(self, run: _Run, world_T_base_goal: Matrix) -> MotionResult:
        """Move the base while holding (the arm keeps its joints, so the hand moves with it)."""
        context = run.context
        goal = SE2Pose.from_matrix(context.to_odom(world_T_base_goal))
        return run.clock.add(context.robot.move_base(goal, self.config.base_assist_timeout_s))

    @staticmethod
    def _leaf(
        hinge_xy: NDArray[np.float64],
        closed_dir: NDArray[np.float64],
        width_m: float,
        sign: float,
        angle_rad: float,
    ) -> Segment2:
        """The door leaf (hinge to free edge) turned `angle_rad` open from closed."""
        c, s = math.cos(sign * angle_rad), math.sin(sign * angle_rad)
        edge = np.array(
            [c * closed_dir[0] - s * closed_dir[1], s * closed_dir[0] + c * closed_dir[1]]
        )
        return Segment2(hinge_xy.copy(), hinge_xy + width_m * edge)

    def _leaf_hits_body(self, here: SE2Pose, leaf: Segment2) -> bool:
        """Would the leaf reach into the robot's (inflated) footprint?"""
        cfg = self.config
        half = (cfg.body_half_length_m, cfg.body_half_width_m)
        return not pose_clear(here, *half, (), [leaf], cfg.sweep_margin_m)

    def _wraps(self, here: SE2Pose, leaf: Segment2, hand_next: Matrix) -> bool:
        """Would the leaf come between the hand and the ready pose? The arm then wraps
        round the free edge and, let go, folding it would sweep the door shut. Past that
        point the base turns about the hinge instead, which keeps the robot's pose
        relative to the door."""
        cfg = self.config
        retracted = hand_next[:2, 3] - (cfg.retract_m + 0.03) * hand_next[:2, 2]
        ready = self._ready_pose(here)[:2, 3]
        return segment_distance(retracted, ready, leaf.a, leaf.b) < cfg.hand_margin_m

    def _pull(self, run: _Run, geometry: OpenGeometry) -> tuple[bool, str]:
        """Pull as the articulation estimate says; if the handle's track says otherwise
        (a drawer's handle turning about a hinge, a door's refusing to), switch once."""
        articulation, hinge = geometry.articulation, geometry.hinge
        already = 0.0
        allow_switch = True
        while True:
            if articulation is Articulation.DOOR:
                assert hinge is not None
                outcome = self._pull_door(run, geometry, hinge, already, allow_switch)
            else:
                outcome = self._pull_drawer(run, geometry, already, allow_switch)
            if outcome.switch_to is None:
                return outcome.ok, outcome.message
            log.info("open: the handle's track says %s; pulling as one", outcome.switch_to.value)
            run.measures["switched"] = 1.0
            run.measures["door"] = float(outcome.switch_to is Articulation.DOOR)
            articulation, already, allow_switch = outcome.switch_to, outcome.progress, False
            if articulation is Articulation.DOOR:
                hinge = outcome.hinge or estimate_hinge(
                    self._points(run.context, geometry.parts.panel), geometry.handle, geometry.plane
                )

    def _pull_door(
        self,
        run: _Run,
        geometry: OpenGeometry,
        hinge: HingeEstimate,
        already_rad: float,
        allow_switch: bool,
    ) -> _PullOutcome:
        """Turn the held handle about the hinge, step by step, refitting the hinge from the
        gripper's track; the base takes over when the arm should not or cannot go on.
        `already_rad`: how far the door was open when this pull began."""
        cfg = self.config
        context = run.context
        hinge_xy = hinge.hinge_xy.copy()
        sign = hinge.sign
        start = self._gripper_world(context)
        boxes, _ = self._obstacles(run, geometry)
        width = geometry.door_width_m or hinge.radius_m + 0.06
        closed_dir = self._closed_direction(geometry, hinge_xy, start)
        track: list[Matrix] = []
        opened = 0.0  # since this pull began
        commanded = 0.0
        stalls = 0
        assisted = 0
        wrapped = False
        note = ""
        result = MotionResult(False, "not moved")
        for _ in range(cfg.max_steps):
            total = already_rad + opened
            if total >= cfg.door_target_rad:
                break
            now = self._gripper_world(context)
            radius = float(np.linalg.norm(now[:2, 3] - hinge_xy))
            step = min(cfg.door_step_rad, cfg.door_step_arc_m / max(radius, 1e-3))
            step = min(step, cfg.door_target_rad - total + 1e-3)
            hand_next = rotate_about_axis_z(now, hinge_xy, sign * step)
            leaf = self._leaf(hinge_xy, closed_dir, width, sign, total + step)
            here = context.base_pose_world()
            orbit = SE2Pose.from_matrix(rotate_about_axis_z(here.matrix(), hinge_xy, sign * step))
            hits_body = self._leaf_hits_body(here, leaf)
            arm_clean = not hits_body and not self._wraps(here, leaf, hand_next)
            base_ok = self._drive_clear(here, orbit, boxes, [], cfg.orbit_margin_m)
            # Preference: the arm while it stays clean, else the base (the robot keeps its
            # pose relative to the door), else the arm all the same (let go later round the
            # free edge), never the leaf into the body.
            plan = ["arm", "base"] if arm_clean else ["base"] if base_ok else []
            if not plan and not hits_body:
                plan, wrapped = ["arm"], True
            if not plan:
                note = f"door stopped at {total:.2f} rad: no room for the base to follow it"
                break
            moved_by = plan[0]
            for mover in plan:
                moved_by = mover
                if mover == "arm":
                    result = self._move_arm_world(run, hand_next)
                    if result.success or not result.message.startswith("unreachable"):
                        break
                    if not base_ok:
                        break
                else:
                    result = self._base_assist(run, orbit.matrix())
                    assisted += 1
                    break
            commanded += step
            after = self._gripper_world(context)
            track.append(after)
            gained = sign * turn_about_z(now[:3, :3], after[:3, :3])
            opened = sign * turn_about_z(start[:3, :3], after[:3, :3])
            log.debug(
                "door step by %s: %.3f rad (of %.3f), opened %.3f (%s)",
                moved_by,
                gained,
                step,
                already_rad + opened,
                result.message,
            )
            out_m = float((after[:3, 3] - start[:3, 3]) @ geometry.plane.normal)
            if allow_switch and commanded >= 0.15 and opened < 0.4 * commanded and out_m > 0.03:
                # Pulled out but hardly turned: the handle slides, it is a drawer.
                return _PullOutcome(False, "", Articulation.DRAWER, None, out_m)
            if opened >= cfg.hinge_refit_rad:
                refit = hinge_from_track(start, track, min_turn_rad=0.5 * cfg.hinge_refit_rad)
                if refit is not None and self._plausible_hinge(refit, start, geometry):
                    hinge_xy = refit
                    sign = opening_sign(hinge_xy, start[:2, 3], geometry.plane.normal)
                    closed_dir = self._closed_direction(geometry, hinge_xy, start)
            if gained < cfg.stall_fraction * step:
                stalls += 1
                if stalls >= 2:
                    note = f"door stopped at {already_rad + opened:.2f} rad ({result.message})"
                    break
            else:
                stalls = 0
        total = already_rad + opened
        run.door_leaf = self._leaf(hinge_xy, closed_dir, width, sign, total)
        run.measures["opened_rad"] = round(total, 4)
        run.measures["base_assist_steps"] = run.measures.get("base_assist_steps", 0.0) + assisted
        run.measures["arm_wrapped"] = float(wrapped)
        run.measures["hinge_radius_m"] = round(float(np.linalg.norm(start[:2, 3] - hinge_xy)), 4)
        if total >= cfg.door_success_rad:
            return _PullOutcome(True, f"door opened {total:.2f} rad")
        return _PullOutcome(False, note or f"door opened only {total:.2f} rad")

    @staticmethod
    def _closed_direction(
        geometry: OpenGeometry, hinge_xy: NDArray[np.float64], start: Matrix
    ) -> NDArray[np.float64]:
        """Unit (x, y) along the closed door from the hinge towards the handle."""
        tangent = geometry.plane.tangent[:2]
        return tangent if float((start[:2, 3] - hinge_xy) @ tangent) >= 0 else -tangent

    @staticmethod
    def _plausible_hinge(
        hinge_xy: NDArray[np.float64], start: Matrix, geometry: OpenGeometry
    ) -> bool:
        """A refit hinge must lie near the door's plane, 0.1-2.5 m from the handle."""
        radius = float(np.linalg.norm(start[:2, 3] - hinge_xy))
        depth = float(geometry.plane.offsets_m(np.array([*hinge_xy, geometry.plane.point[2]]))[0])
        return 0.1 <= radius <= 2.5 and abs(depth) <= 0.25

    def _pull_drawer(
        self, run: _Run, geometry: OpenGeometry, already_m: float, allow_switch: bool
    ) -> _PullOutcome:
        """Pull the held handle straight out in steps, re-aiming along the track; the base
        steps back when the arm runs out of reach or the drawer nears the body; a drawer
        that stops following has reached the end of its slide. A handle that turns as it
        comes out hangs on a hinge: then the hinge is fit to the track and it is a door.
        `already_m`: how far the handle had come out when this pull began."""
        cfg = self.config
        context = run.context
        direction = geometry.plane.normal.copy()
        start = self._gripper_world(context)
        track: list[Matrix] = []
        pulled = 0.0
        assisted = 0
        end = ""
        result = MotionResult(False, "not moved")
        for _ in range(cfg.max_steps):
            if already_m + pulled >= cfg.drawer_max_m:
                end = "pulled the full length"
                break
            now = self._gripper_world(context)
            step = min(cfg.drawer_step_m, cfg.drawer_max_m - already_m - pulled + 1e-3)
            goal = now.copy()
            goal[:3, 3] += step * direction
            result = self._move_arm_world(run, goal)
            by_base = False
            if not result.success and (
                result.message.startswith("unreachable") or self._near_body(run, now)
            ):
                base = context.base_pose_world().matrix()
                back = base.copy()
                back[:3, 3] += step * direction
                result = self._base_assist(run, back)
                by_base = True
                assisted += 1
            after = self._gripper_world(context)
            track.append(after)
            turned = turn_about_z(start[:3, :3], after[:3, :3])
            log.debug(
                "drawer step: at %s, turned %.3f rad, aside %.4f m (%s)",
                np.round(after[:3, 3] - start[:3, 3], 3),
                turned,
                float((after[:3, 3] - start[:3, 3]) @ geometry.plane.tangent),
                result.message,
            )
            gained = float((after[:3, 3] - now[:3, 3]) @ direction)
            pulled = float((after[:3, 3] - start[:3, 3]) @ direction)
            if allow_switch and abs(turned) >= cfg.drawer_turn_is_door_rad:
                refit = hinge_from_track(start, track, min_turn_rad=0.5 * abs(turned))
                hinge = None
                if refit is not None and self._plausible_hinge(refit, start, geometry):
                    radius = float(np.linalg.norm(start[:2, 3] - refit))
                    sign = opening_sign(refit, start[:2, 3], geometry.plane.normal)
                    hinge = HingeEstimate(refit, radius, sign)
                return _PullOutcome(False, "", Articulation.DOOR, hinge, abs(turned))
            refit_line = line_from_track(start[:3, 3], [t[:3, 3] for t in track], min_travel_m=0.05)
            if refit_line is not None and float(refit_line @ geometry.plane.normal) > math.cos(
                0.35
            ):
                direction = refit_line
            if gained < cfg.stall_fraction * step and (by_base or not result.success):
                end = f"stopped after {already_m + pulled:.2f} m ({result.message})"
                break
        total = already_m + max(0.0, pulled)
        run.drawer_shift_m = total
        run.measures["pulled_m"] = round(total, 4)
        run.measures["base_assist_steps"] = run.measures.get("base_assist_steps", 0.0) + assisted
        if total >= cfg.drawer_success_m:
            return _PullOutcome(True, f"drawer pulled {total:.2f} m ({end or 'step budget'})")
        return _PullOutcome(False, f"drawer pulled only {total:.2f} m ({end or 'step budget'})")

    def _near_body(self, run: _Run, world_T_gripper: Matrix) -> bool:
        """Is the hand within `drawer_clear_m` of the body's front (it drags the drawer in)?"""
        base = run.context.base_pose_world()
        offset = world_T_gripper[:2, 3] - np.array([base.x, base.y])
        ahead = float(offset @ np.array([math.cos(base.yaw), math.sin(base.yaw)]))
        return ahead <= self.config.body_half_length_m + self.config.drawer_clear_m

    # -- release ---------------------------------------------------------------------------
    def _boxes(
        self, context: SkillContext, geometry: OpenGeometry | None
    ) -> list[tuple[NodeId, Box2]]:
        """Floor boxes of the graph's nodes but the handle and panel the skill moves and
        flat things (a blanket, a cloth: the legs step over them)."""
        moved = set(geometry.parts.ids) - {geometry.parts.unit} if geometry is not None else set()
        out: list[tuple[NodeId, Box2]] = []
        for node in context.graph.non_root_nodes():
            if node.id in moved or not node.has_bounds:
                continue
            assert node.bounds_min is not None and node.bounds_max is not None
            if float(node.bounds_max[2]) < self.config.floor_clear_m:
                continue
            low, high = node.bounds_min, node.bounds_max
            box = Box2(low[:2].copy(), high[:2].copy(), float(low[2]), float(high[2]))
            out.append((node.id, box))
        return out

    def _obstacles(
        self, run: _Run, geometry: OpenGeometry | None
    ) -> tuple[list[Box2], list[Segment2]]:
        """Floor boxes of the graph's nodes (the moved panel and handle left out: the door
        as the pull left it stands in as a segment, a pulled drawer as its box moved out)."""
        graph = run.context.graph
        boxes = [b for _, b in self._boxes(run.context, geometry)]
        if geometry is not None and geometry.parts.panel is not None and run.drawer_shift_m:
            panel = graph.node(geometry.parts.panel) if geometry.parts.panel in graph else None
            if panel is not None and panel.has_bounds:
                # The drawer as it stands out of the unit: from its front where it was to
                # where the pull left it (the graph saw the front only).
                assert panel.bounds_min is not None and panel.bounds_max is not None
                shift = run.drawer_shift_m * geometry.plane.normal[:2]
                low, high = panel.bounds_min[:2], panel.bounds_max[:2]
                heights = (float(panel.bounds_min[2]), float(panel.bounds_max[2]))
                boxes.append(
                    Box2(np.minimum(low, low + shift), np.maximum(high, high + shift), *heights)
                )
        segments = [run.door_leaf] if run.door_leaf is not None else []
        return boxes, segments

    def _release(self, run: _Run, geometry: OpenGeometry | None, face: bool = True) -> None:
        """Let go, back off, fold the arm; then face the opening if asked.

        A stow from where the hand let go swings the arm through a swung door (it sweeps
        it shut) or a pulled drawer. So the hand first backs out along its approach, the
        base backs off as little as needed (`_stow_plan`), the hand goes straight in to
        the ready pose in front of the body, and only then the arm stows.
        """
        cfg = self.config
        context = run.context
        robot = context.robot
        robot.open_gripper()
        run.clock.gripper()
        run.holding = False
        if not run.arm_used:
            return
        hand = self._gripper_world(context)
        if cfg.retract_m > 0:
            # Out along the approach, else straight out horizontally (a tilted hand low
            # down may not reach back up along its axis).
            for direction in (-hand[:3, 2], -_horizontal(hand[:3, 2])):
                back = hand.copy()
                back[:3, 3] += cfg.retract_m * direction
                if self._move_arm_world(run, back).success:
                    break
            hand = self._gripper_world(context)
        boxes, segments = self._obstacles(run, geometry)
        here = context.base_pose_world()
        plan = self._stow_plan(here, hand[:3, 3], -hand[:2, 2], boxes, segments)
        if plan is None:
            log.info("open: no clear way to fold the arm from %s; stowing where it is", here)
            log.debug(
                "open: hand %s, boxes %s, door %s",
                np.round(hand[:3, 3], 3).tolist(),
                [(np.round(b.low, 2).tolist(), np.round(b.high, 2).tolist()) for b in boxes],
                segments,
            )
        else:
            goal, route = plan
            if math.hypot(goal.x - here.x, goal.y - here.y) > 1e-3:
                result = robot.move_base(_to_odom(context, goal), cfg.base_assist_timeout_s)
                run.clock.add(result)
                log.debug("open: backed off to %s (%s)", goal, result.message)
            for waypoint in route:
                hand = self._gripper_world(context)
                hand[:3, 3] = waypoint
                result = self._move_arm_world(run, hand)
                log.debug("open: hand round the door's edge (%s)", result.message)
            result = self._move_arm_world(run, self._ready_pose(context.base_pose_world()))
            log.debug("open: hand in to the ready pose (%s)", result.message)
        run.clock.add(robot.stow_arm())
        run.arm_used = False
        if face and geometry is not None:
            self._face_opening(run, geometry, boxes, segments)

    def _ready_pose(self, base: SE2Pose) -> Matrix:
        """world_T_gripper of the ready pose: in front of the body, pointing down."""
        cfg = self.config
        forward = np.array([math.cos(base.yaw), math.sin(base.yaw), 0.0])
        position = np.array([base.x, base.y, cfg.ready_height_m]) + cfg.ready_ahead_m * forward
        z = -UP
        x = -forward
        return _pose(position, np.column_stack([x, np.cross(z, x), z]))

    def _stow_plan(
        self,
        here: SE2Pose,
        hand: NDArray[np.float64],
        away_xy: NDArray[np.float64],
        boxes: list[Box2],
        segments: list[Segment2],
    ) -> tuple[SE2Pose, list[NDArray[np.float64]]] | None:
        """The nearest base pose (same heading; straight back along `away_xy`, the hand's
        way out, or a fan of headings around it, at growing distances) from which the hand
        (at `hand`, x y z) reaches the ready pose clear of the obstacles, directly or round
        a door's free edge (the waypoints), the base having got there clear too."""
        cfg = self.config
        back = math.atan2(away_xy[1], away_xy[0])
        straight_back = here.yaw + math.pi
        if abs(math.remainder(back - straight_back, math.tau)) > 1.2:
            back = straight_back
        for distance in cfg.retreat_steps_m:
            turns = (0.0,) if distance == 0.0 else (0.0, 0.35, -0.35, 0.7, -0.7, 1.05, -1.05)
            for turn in turns:
                heading = back + turn
                if abs(math.remainder(heading - straight_back, math.tau)) > 1.75:
                    continue
                shift = distance * np.array([math.cos(heading), math.sin(heading), 0.0])
                goal = SE2Pose(here.x + shift[0], here.y + shift[1], here.yaw)
                if not self._hand_clear(hand, hand + shift, boxes, segments, 0.05):
                    continue
                route = self._hand_route(hand + shift, goal, boxes, segments)
                if route is None:
                    continue
                if distance == 0.0 or self._drive_clear(here, goal, boxes, segments):
                    return goal, route
        return None

    def _hand_route(
        self,
        hand: NDArray[np.float64],
        base: SE2Pose,
        boxes: list[Box2],
        segments: list[Segment2],
    ) -> list[NDArray[np.float64]] | None:
        """Waypoints (x, y, z) for the hand to the ready pose of `base`: none when the
        straight line is clear, else one round a door's free edge (at the hand's height)."""
        cfg = self.config
        ready = self._ready_pose(base)[:3, 3]
        if self._hand_clear(hand, ready, boxes, segments, cfg.hand_margin_m):
            return []
        for segment in segments:
            along = segment.b - segment.a
            along = along / max(float(np.linalg.norm(along)), 1e-9)
            across = np.array([-along[1], along[0]])
            if float(across @ (hand[:2] - segment.a)) < 0:
                across = -across  # towards the hand's side
            for beyond, out in ((0.15, 0.1), (0.22, 0.05), (0.15, 0.2)):
                waypoint = np.array([*(segment.b + beyond * along + out * across), hand[2]])
                if self._hand_clear(hand, waypoint, boxes, segments, 0.05) and self._hand_clear(
                    waypoint, ready, boxes, segments, cfg.hand_margin_m
                ):
                    return [waypoint]
        return None

    @staticmethod
    def _hand_clear(
        start: NDArray[np.float64],
        end: NDArray[np.float64],
        boxes: list[Box2],
        segments: list[Segment2],
        margin_m: float,
    ) -> bool:
        """Does the hand's straight path (x, y, z) keep `margin_m` from the door (all its
        height) and out of the inflated boxes at their heights (sampled every 2 cm)? The
        wrist rides up to 0.15 m above the fingertips."""
        for segment in segments:
            if segment_distance(start[:2], end[:2], segment.a, segment.b) < margin_m:
                return False
        length = float(np.linalg.norm(end - start))
        count = max(2, math.ceil(length / 0.02) + 1)

        def depth(point: NDArray[np.float64], box: Box2) -> float:
            """How far inside the inflated box the point is (negative: outside)."""
            low = np.array([*(box.low - margin_m), box.z_low - 0.15])
            high = np.array([*(box.high + margin_m), box.z_high + 0.05])
            return float(np.min(np.minimum(point - low, high - point)))

        # The hand starts right at what it let go of: a box it starts in only must not
        # be entered deeper.
        start_depth = {id(b): max(0.0, depth(start, b)) for b in boxes}
        for k in range(count):
            point = start + (end - start) * (k / (count - 1))
            for box in boxes:
                if depth(point, box) > start_depth[id(box)] + 1e-3:
                    return False
        return True

    def _drive_clear(
        self,
        start: SE2Pose,
        goal: SE2Pose,
        boxes: list[Box2],
        segments: list[Segment2],
        margin_m: float | None = None,
    ) -> bool:
        """The goal clear of everything; the drive clear of all but what the start pose
        already touches (the robot stands right at the furniture it acted on)."""
        cfg = self.config
        margin = cfg.clearance_margin_m if margin_m is None else margin_m
        half = (cfg.body_half_length_m, cfg.body_half_width_m)
        boxes = [b for b in boxes if b.z_low < cfg.body_top_m]  # the body passes under
        free_box = [b for b in boxes if pose_clear(start, *half, [b], (), margin)]
        free_seg = [s for s in segments if pose_clear(start, *half, (), [s], margin)]
        for box in boxes:  # touched at the start: the goal may touch it, moving away
            if box not in free_box and _box_distance(goal, box) < _box_distance(start, box):
                return False
        if not pose_clear(goal, *half, free_box, free_seg, margin):
            return False
        return path_clear(start, goal, *half, free_box, free_seg, margin)

    def _face_opening(
        self,
        run: _Run,
        geometry: OpenGeometry,
        boxes: list[Box2],
        segments: list[Segment2],
    ) -> None:
        """Stand where the camera sees into what was opened, for the loop's next look: in
        front of the opening, turned about it until the drive there, the pose and the line
        of sight clear the swung door and the graph's boxes; else turn on the spot."""
        cfg = self.config
        context = run.context
        n = geometry.plane.normal
        inside = geometry.panel_centre
        target = np.array(geometry.handle.centre if inside is None else inside, dtype=np.float64)
        if geometry.articulation is Articulation.DRAWER:
            target = target + run.drawer_shift_m * n[:3]  # the drawer sits out of the unit
            camera_m = cfg.drawer_view_camera_m
        else:
            camera_m = cfg.door_view_camera_m
        target = target - cfg.inside_depth_m * n[:3]
        here = context.base_pose_world()
        base_m = camera_m + cfg.camera_ahead_m
        away = 1.0
        if run.door_leaf is not None:  # prefer turning away from the swung door's side
            leaf_mid = 0.5 * (run.door_leaf.a + run.door_leaf.b)
            rel = leaf_mid - target[:2]
            away = -1.0 if float(n[0] * rel[1] - n[1] * rel[0]) > 0 else 1.0
        for extra in (0.0, 0.3):
            for turn in (0.0, 0.3, -0.3, 0.6, -0.6):
                c, s = math.cos(away * turn), math.sin(away * turn)
                direction = np.array([c * n[0] - s * n[1], s * n[0] + c * n[1]])
                xy = target[:2] + (base_m + extra) * direction
                goal = SE2Pose(float(xy[0]), float(xy[1]), math.atan2(-direction[1], -direction[0]))
                eye = xy - cfg.camera_ahead_m * direction
                if not sight_clear(eye, target[:2], segments):
                    continue
                if self._drive_clear(here, goal, boxes, segments):
                    run.clock.add(context.navigator.go_to(goal))
                    return
        heading = math.atan2(target[1] - here.y, target[0] - here.x)
        turn_only = SE2Pose(here.x, here.y, heading)
        if self._drive_clear(here, turn_only, boxes, segments):
            run.clock.add(context.robot.move_base(_to_odom(context, turn_only)))
