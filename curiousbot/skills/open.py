"""The `open` skill: a cabinet door about its hinge or a drawer along its slide, by the handle.

Paper, Sec. III-D: find the handle node and its door or drawer; PCA of the handle's points
gives its axis, the panel's points the front normal; approach, grasp, pull with
compliance and adjust the motion by feedback; retry a missed grasp with other parameters.
The program, step by step (all geometry from the graph, `handle_geometry.py`; the pull
in `open_pull.py`, the release in `open_release.py`):

1. Resolve the named node (handle, door, drawer or unit) to one handle, its panel and
   unit (`open_target.py`). Nothing openable or no geometry: `TARGET_LOST`.
2. Walk to a viewing pose in front of the handle (far enough for the camera to see it
   whole) and look `near_looks` times: points from afar are sparse and noisy.
3. Estimate the front plane (normal out), the handle bar (center, axis, standoff; refit
   from the near frames, `handle_depth.py`, or found in them when perception has no
   handle node) and the articulation: a hinged door or a sliding drawer, from the bar's
   axis (a door's hinge runs along its handle) and the panel's and unit's labels. A
   door's hinge is on the panel edge far from the handle.
4. Step in to the grasp pose and grasp: approach along the normal (tilted down for a low
   vertical bar), close; a grasp that closes on nothing is retried with the next variant
   of `grasp_variants` (deeper, tilted, shifted along the bar, rolled), then `NO_GRASP`.
5. Pull in small steps along the estimated arc (door, about the hinge) or line (drawer),
   re-estimating the hinge or the slide direction from where the gripper actually went
   and switching door for drawer if the track says so (`open_pull.py`). The base takes
   over when the arm should not or cannot: about the hinge for a door (robot and door
   keep their relative pose), straight back for a drawer.
6. Let go, back off as little as needed, fold the arm clear of the door or drawer, and
   stand facing what was opened (`open_release.py`), so that the next look (the loop's,
   after `notify_action`) sees inside. The program does not look after acting: objects
   seen before `notify_action` would not be attached `inside`.

Success is the skill's own measure (`opened_rad`, `pulled_m`), never simulator state.
"""

from __future__ import annotations

import logging
import math

import numpy as np
from numpy.typing import NDArray

from curiousbot import categories as cat
from curiousbot.graph.node import NodeId
from curiousbot.graph.skill import Skill
from curiousbot.planning.affordances import Affordances
from curiousbot.robots.base import Frame, SE2Pose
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
)
from curiousbot.skills.open_approach import (
    facing,
    look_towards,
    walk_to_stand,
    walk_to_view,
    walls_clear,
)
from curiousbot.skills.open_config import GraspVariant, OpenConfig
from curiousbot.skills.open_pull import pull
from curiousbot.skills.open_release import release
from curiousbot.skills.open_run import (
    Articulation,
    Matrix,
    OpenGeometry,
    OpenRun,
    horizontal,
    pose_matrix,
)
from curiousbot.skills.open_target import (
    PANELS,
    UNITS,
    OpenParts,
    PartResolver,
    follow_node,
)

__all__ = ["Articulation", "GraspVariant", "OpenConfig", "OpenGeometry", "OpenSkill"]

log = logging.getLogger(__name__)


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
        run = OpenRun(context, node_id, self.config)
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
        view, moved = walk_to_view(run, aim, normal, self._view_poses(aim, normal))
        if view is None:
            message = f"cannot reach a view of {node_id!r}: {moved.message}"
            return self._fail(run, FailureReason.UNREACHABLE, message)
        centers = {key: self._center(context, i) for key, i in self._part_items(parts)}
        before = {i: self._points(context, i).copy() for _, i in self._part_items(parts)}
        frames = [context.look() for _ in range(self.config.near_looks)]
        # Near points go to the world through the latest correction, the one the arm's
        # commands go back through: exact in the robot's odometry frame whatever the
        # SLAM error of the frame (the base stood still between the looks).
        world_T_odom = context.world_T_odom()
        views = [(frame, world_T_odom @ frame.world_T_camera_odom) for frame in frames]
        followed = self._follow(context, resolver, parts, centers)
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
            np.round(geometry.handle.center, 3),
            np.round(geometry.handle.axis, 2),
        )

        # Step in, grasp, pull, let go.
        unseen: list[SE2Pose] = []
        stands = self._grasp_stands(run, geometry, unseen)
        if len(stands) == 1 and unseen:
            # Only the square stand, and it is taken: a turned one may stand on floor the
            # map has not seen free yet (where a chair stood before it was pushed): look.
            aim = np.array([unseen[0].x, unseen[0].y, 0.0])
            if look_towards(run, aim):
                stands = self._grasp_stands(run, geometry)
        stand, moved = walk_to_stand(run, geometry, stands)
        if stand is None:
            blockers, where = self._stand_blockers(run, geometry)
            message = f"cannot stand at the handle: {where}{moved.message}"
            return self._fail(run, FailureReason.UNREACHABLE, message, blocked_by=blockers)
        grasped, why = self._grasp(run, geometry)
        if not grasped:
            reason = FailureReason.UNREACHABLE if why == "unreachable" else FailureReason.NO_GRASP
            return self._fail(run, reason, f"no grasp on handle {parts.handle!r} ({why})", geometry)
        outcome = pull(run, geometry, self._points(context, parts.panel))
        if not outcome.ok:
            slipped = "slipped" in outcome.message
            reason = FailureReason.SLIPPED if slipped else FailureReason.BLOCKED
            return self._fail(run, reason, outcome.message, geometry)
        release(run, geometry)
        message = outcome.message
        return SkillResult(
            skill=self.skill,
            node_id=node_id,
            success=True,
            message=message,
            moved=tuple(i for i in (parts.panel, parts.handle) if i is not None),
            duration_s=run.duration_s,
            attempts=max(1, run.attempts),
            measures=dict(run.measures),
        )

    # -- failure: leave the robot safe ---------------------------------------------------
    def _fail(
        self,
        run: OpenRun,
        reason: FailureReason,
        message: str,
        geometry: OpenGeometry | None = None,
        blocked_by: tuple[NodeId, ...] = (),
    ) -> SkillResult:
        log.info("open %r failed (%s): %s", run.node_id, reason.value, message)
        release(run, geometry, face=False)
        return SkillResult.failed(
            self.skill,
            run.node_id,
            reason,
            message,
            duration_s=run.duration_s,
            attempts=max(1, run.attempts),
            measures=dict(run.measures),
            blocked_by=blocked_by,
        )

    # -- geometry from the graph ---------------------------------------------------------
    @staticmethod
    def _part_items(parts: OpenParts) -> list[tuple[str, NodeId]]:
        items = [("handle", parts.handle), ("panel", parts.panel), ("unit", parts.unit)]
        return [(key, i) for key, i in items if i is not None]

    @staticmethod
    def _center(context: SkillContext, node_id: NodeId) -> NDArray[np.float64] | None:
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
        """Where to look: the handle's center, else the panel's, else the unit's front."""
        for node_id in (parts.handle, parts.panel, parts.unit):
            if node_id is not None:
                center = self._center(context, node_id)
                if center is not None:
                    return center
        return None

    def _towards_robot(
        self, context: SkillContext, point: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        base = context.base_pose_world()
        return horizontal(np.array([base.x - point[0], base.y - point[1], 0.0]))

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

    def _view_poses(self, aim: NDArray[np.float64], normal: NDArray[np.float64]) -> list[SE2Pose]:
        """Base poses facing `aim` along -normal: far enough that the camera sees it whole
        (the camera cannot tilt up: a high handle wants distance), then, should that one be
        out of the room or blocked, the nearest view."""
        cfg = self.config
        above = max(0.0, float(aim[2]) + 0.1 - cfg.camera_height_m)
        wanted = max(cfg.view_camera_distance_m, above / math.tan(cfg.camera_up_view_rad))
        poses = []
        for camera_m in dict.fromkeys((wanted, cfg.view_camera_distance_m)):
            xy = aim[:2] + (camera_m + cfg.camera_ahead_m) * normal[:2]
            poses.append(SE2Pose(float(xy[0]), float(xy[1]), math.atan2(-normal[1], -normal[0])))
        return poses

    def _follow(
        self,
        context: SkillContext,
        resolver: PartResolver,
        parts: OpenParts,
        centers: dict[str, NDArray[np.float64] | None],
    ) -> OpenParts | None:
        """The parts again after the looks (ids may have merged); a named panel or unit
        that got its handle only now resolves to it."""
        graph = context.graph
        handle = follow_node(
            graph,
            parts.handle,
            centers.get("handle"),
            (cat.HANDLE,),
            self.affordances,
            radius_m=0.08,
            max_jump_m=0.08,
        )
        if handle is None and parts.handle is not None:
            # Lost: resolve again only from a panel that still stands where it was.
            panel = follow_node(
                graph, parts.panel, centers.get("panel"), PANELS, self.affordances, max_jump_m=0.1
            )
            unit = follow_node(
                graph, parts.unit, centers.get("unit"), UNITS, self.affordances, radius_m=0.3
            )
            return OpenParts(parts.named, parts.named_category, None, panel, unit)
        panel = follow_node(graph, parts.panel, centers.get("panel"), PANELS, self.affordances)
        unit = follow_node(
            graph, parts.unit, centers.get("unit"), UNITS, self.affordances, radius_m=0.3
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
            center = handle_points.mean(axis=0)
            plane_fit = self._plane(context, parts, center)
            if plane_fit is None:  # no front to fit: face the robot
                normal = self._towards_robot(context, center)
                plane_fit = FrontPlane(normal, center - 0.04 * normal)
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
                np.round(handle.center, 3),
                np.round(refined[1].center, 3),
            )
            plane, handle = refined
        votes = self._articulation_votes(context, parts, handle)
        articulation = Articulation.DOOR if sum(votes.values()) > 0 else Articulation.DRAWER
        panel_points = self._points(context, parts.panel)
        panel_center = panel_points.mean(axis=0) if len(panel_points) else None
        hinge = None
        width = None
        if articulation is Articulation.DOOR:
            hinge = estimate_hinge(panel_points, handle, plane)
            width = self._door_width(panel_points, plane, hinge, handle)
        return OpenGeometry(parts, plane, handle, articulation, hinge, width, panel_center, votes)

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
                "open: no handle node for %r; found its bar at %s", parts.panel, found[1].center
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
        """Hinge to the door's free edge: the far extreme of its points past the handle,
        and at least 3 cm past the handle."""
        radius = hinge.radius_m
        if len(panel_points) < 20:
            return radius + 0.08
        hinge_along = float(plane.along_m(np.array([*hinge.hinge_xy, 0.0]))[0])
        handle_along = float(plane.along_m(handle.center)[0])
        direction = 1.0 if handle_along >= hinge_along else -1.0
        along = (plane.along_m(panel_points) - hinge_along) * direction
        return float(max(radius + 0.03, np.percentile(along, 98)))

    # -- approach and grasp --------------------------------------------------------------
    def _grasp_stands(
        self,
        run: OpenRun,
        geometry: OpenGeometry,
        unseen: list[SE2Pose] | None = None,
        *,
        square_only: bool = False,
    ) -> list[SE2Pose]:
        """Where the base may stand to grasp, best first: facing the front, `*_standoff_m`
        out from the handle (a door: `door_side_m` past it, away from the hinge), shifted
        by each of `stand_offsets_m`; those clear of the graph's boxes (the unit and the
        moved parts left out). If none is: the square one, then those facing the handle
        turned off the normal by `stand_turns_rad` that clear the boxes and the voxel map's
        walls and surfaces (those clear of the boxes only go to `unseen`: the voxel map may
        keep the shadow of where a pushed chair stood). `square_only`: the square one alone."""
        cfg = self.config
        n = geometry.plane.normal
        handle_xy = geometry.handle.center[:2]
        if geometry.articulation is Articulation.DOOR and geometry.hinge is not None:
            away = horizontal(np.array([*(handle_xy - geometry.hinge.hinge_xy), 0.0]))[:2]
            standoff, side = cfg.door_standoff_m, cfg.door_side_m
        else:
            away = geometry.plane.tangent[:2]
            standoff, side = cfg.drawer_standoff_m, 0.0
        yaw = math.atan2(-n[1], -n[0])
        if square_only:
            xy = handle_xy + standoff * n[:2] + side * away
            return [SE2Pose(float(xy[0]), float(xy[1]), yaw)]
        boxes = [b for node_id, b in run.boxes(geometry) if node_id != geometry.parts.unit]
        clear: list[SE2Pose] = []
        for extra_out, extra_side in cfg.stand_offsets_m:
            xy = handle_xy + (standoff + extra_out) * n[:2] + (side + extra_side) * away
            pose = SE2Pose(float(xy[0]), float(xy[1]), yaw)
            if run.body_clear(pose, boxes, []):
                clear.append(pose)
        if clear:
            return clear
        # None clear: the square stand itself (the navigator may still fit the body there),
        # then, for when something stands on it (a shoe at the stand's rear legs, a pushed
        # chair), stands facing the handle from as far, turned off the normal.
        xy = handle_xy + standoff * n[:2] + side * away
        stands = [SE2Pose(float(xy[0]), float(xy[1]), yaw)]
        grasp_xy = handle_xy + side * away
        for turn in cfg.stand_turns_rad:
            c, s = math.cos(turn), math.sin(turn)
            out = np.array([c * n[0] - s * n[1], s * n[0] + c * n[1]])
            pose = facing(grasp_xy + standoff * out, grasp_xy)
            if not run.body_clear(pose, boxes, []):
                log.debug("open: a stand turned %.2f rad meets the graph's boxes", turn)
            elif not walls_clear(run, pose, pose, exempt_start=False):
                log.debug("open: a stand turned %.2f rad meets a wall or a seen surface", turn)
                if unseen is not None:
                    unseen.append(pose)
            else:
                stands.append(pose)
        return stands

    def _stand_blockers(
        self, run: OpenRun, geometry: OpenGeometry
    ) -> tuple[tuple[NodeId, ...], str]:
        """The nodes standing where the robot must stand to grasp (the square stand), and
        the words for the failure message: what a planner would move first."""
        pose = self._grasp_stands(run, geometry, square_only=True)[0]
        graph = run.context.graph
        ids = tuple(
            node_id
            for node_id, box in run.boxes(geometry)
            if node_id != geometry.parts.unit and not run.body_clear(pose, [box], [])
        )
        if not ids:
            return (), ""
        names = ", ".join(f"{graph.node(i).label} {i!r}" for i in ids)
        return ids, f"{names} stand(s) where the robot must stand ({pose.x:.2f}, {pose.y:.2f}); "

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
        tilt = min(1.2, self._tilt(float(handle.center[2]), handle.vertical) + variant.tilt_rad)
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
            handle.center
            + (self.config.grasp_depth_m + variant.deeper_m) * z
            + variant.along_m * axis
            + variant.across_m * y
        )
        return pose_matrix(position, np.column_stack([x, y, z]))

    def _grasp(self, run: OpenRun, geometry: OpenGeometry) -> tuple[bool, str]:
        """Try the grasp variants in turn (the paper's grasp feedback); (held, why not)."""
        why = "no variant"
        unreachable = 0
        for variant in self.config.grasp_variants:
            run.attempts += 1
            grasp = self._grasp_pose(geometry, variant)
            pre = grasp.copy()
            pre[:3, 3] -= self.config.pregrasp_m * grasp[:3, 2]
            run.open_gripper()
            first = run.move_arm(pre)
            if not first.success and first.message.startswith("unreachable"):
                unreachable += 1
                why = "unreachable"
                continue
            final = run.move_arm(grasp)
            if not final.success and final.message.startswith("unreachable"):
                unreachable += 1
                why = "unreachable"
                run.move_arm(pre)
                continue
            holding, width_m = run.close_gripper()
            if holding:
                run.measures["grasp_width_m"] = width_m
                log.info("open: holding after %d attempt(s) (%s)", run.attempts, variant)
                return True, ""
            why = f"closed on nothing ({width_m:.3f} m)"
            log.info("open: grasp attempt %d closed on nothing; retrying", run.attempts)
            run.open_gripper()
            run.move_arm(pre)
        if unreachable == len(self.config.grasp_variants):
            return False, "unreachable"
        return False, why
