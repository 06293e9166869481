"""Pulling a grasped handle: a door along its arc, a drawer along its slide, re-estimated
from how the handle actually moves (paper, Sec. III-D: "adjust ... according to
manipulation feedback").

The handle is held rigidly, so the gripper's poses are the handle's. A door is turned in
small steps about the estimated hinge, which is refit to the gripper's track as soon as
it has turned far enough (`hinge_from_track`); a drawer is pulled in small steps along the
front's normal, re-aimed along the track (`line_from_track`). The track also tells the
two apart: a handle pulled straight that turns as it comes out hangs on a hinge; one
turned that only slides out is a drawer. Either pull switches once.

Who moves: the arm while it can; for a door, the base turns about the hinge instead
(holding on, arm joints still, so robot and door keep their relative pose) once the arm
would wrap round the door's free edge or the leaf would reach the body, or when the arm
runs out of reach; for a drawer, the base steps back when the arm runs out of reach or
the drawer nears the body. A drawer that stops following is at the end of its slide.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from curiousbot.robots.base import MotionResult, SE2Pose
from curiousbot.skills.handle_geometry import (
    HingeEstimate,
    estimate_hinge,
    hinge_from_track,
    line_from_track,
    opening_sign,
    rotate_about_axis_z,
    turn_about_z,
)
from curiousbot.skills.open_clearance import Segment2, pose_clear, segment_distance
from curiousbot.skills.open_run import Articulation, Matrix, OpenGeometry, OpenRun

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class PullOutcome:
    """How a pull ended; `switch_to` when the track said the articulation is the other
    one (with the hinge fit to it, and the progress so far: rad or m)."""

    ok: bool
    message: str
    switch_to: Articulation | None = None
    hinge: HingeEstimate | None = None
    progress: float = 0.0


def pull(run: OpenRun, geometry: OpenGeometry, panel_points: NDArray[np.float64]) -> PullOutcome:
    """Pull as the articulation estimate says; switch once if the track says otherwise."""
    articulation, hinge = geometry.articulation, geometry.hinge
    already = 0.0
    allow_switch = True
    while True:
        if articulation is Articulation.DOOR:
            assert hinge is not None
            outcome = pull_door(run, geometry, hinge, already, allow_switch)
        else:
            outcome = pull_drawer(run, geometry, already, allow_switch)
        if outcome.switch_to is None:
            return outcome
        log.info("open: the handle's track says %s; pulling as one", outcome.switch_to.value)
        run.measures["switched"] = 1.0
        run.measures["door"] = float(outcome.switch_to is Articulation.DOOR)
        articulation, already, allow_switch = outcome.switch_to, outcome.progress, False
        if articulation is Articulation.DOOR:
            hinge = outcome.hinge or estimate_hinge(panel_points, geometry.handle, geometry.plane)


# -- doors -----------------------------------------------------------------------------------
def door_leaf(
    hinge_xy: NDArray[np.float64],
    closed_dir: NDArray[np.float64],
    width_m: float,
    sign: float,
    angle_rad: float,
    clearance_m: float = 0.0,
) -> Segment2:
    """The door leaf (hinge to free edge, x and y) turned `angle_rad` open from closed."""
    c, s = math.cos(sign * angle_rad), math.sin(sign * angle_rad)
    edge = np.array([c * closed_dir[0] - s * closed_dir[1], s * closed_dir[0] + c * closed_dir[1]])
    return Segment2(hinge_xy.copy(), hinge_xy + width_m * edge, clearance_m)


def _leaf_hits_body(run: OpenRun, here: SE2Pose, leaf: Segment2) -> bool:
    """Would the leaf reach into the robot's (inflated) footprint?"""
    cfg = run.config
    half = (cfg.body_half_length_m, cfg.body_half_width_m)
    return not pose_clear(here, *half, (), [leaf], cfg.sweep_margin_m)


def _wraps(run: OpenRun, here: SE2Pose, leaf: Segment2, hand_next: Matrix) -> bool:
    """Would the leaf come between the hand and the ready pose? The arm then wraps round
    the free edge and, let go, folding it would sweep the door shut."""
    cfg = run.config
    retracted = hand_next[:2, 3] - (cfg.retract_m + 0.03) * hand_next[:2, 2]
    ready = run.ready_pose(here)[:2, 3]
    return segment_distance(retracted, ready, leaf.a, leaf.b) < cfg.hand_margin_m


def _closed_direction(
    geometry: OpenGeometry, hinge_xy: NDArray[np.float64], start: Matrix
) -> NDArray[np.float64]:
    """Unit (x, y) along the closed door from the hinge towards the handle."""
    tangent = geometry.plane.tangent[:2]
    return tangent if float((start[:2, 3] - hinge_xy) @ tangent) >= 0 else -tangent


def _plausible_hinge(hinge_xy: NDArray[np.float64], start: Matrix, geometry: OpenGeometry) -> bool:
    """A refit hinge must lie near the door's plane, 0.1-2.5 m from the handle."""
    radius = float(np.linalg.norm(start[:2, 3] - hinge_xy))
    depth = float(geometry.plane.offsets_m(np.array([*hinge_xy, geometry.plane.point[2]]))[0])
    return 0.1 <= radius <= 2.5 and abs(depth) <= 0.25


def pull_door(
    run: OpenRun,
    geometry: OpenGeometry,
    hinge: HingeEstimate,
    already_rad: float,
    allow_switch: bool,
) -> PullOutcome:
    """Turn the held handle about the hinge to `door_target_rad`, step by step (see the
    module docstring). `already_rad`: how far the door was open when this pull began."""
    cfg = run.config
    hinge_xy = hinge.hinge_xy.copy()
    sign = hinge.sign
    start = run.hand()
    boxes, _ = run.obstacles(geometry)
    width = geometry.door_width_m or hinge.radius_m + 0.06
    closed_dir = _closed_direction(geometry, hinge_xy, start)
    track: list[Matrix] = []
    opened = 0.0  # since this pull began
    commanded = 0.0
    stalls = assisted = 0
    wrapped = base_stuck = False
    note = ""
    result = MotionResult(False, "not moved")
    for _ in range(cfg.max_steps):
        total = already_rad + opened
        if total >= cfg.door_target_rad:
            break
        now = run.hand()
        radius = float(np.linalg.norm(now[:2, 3] - hinge_xy))
        step = min(cfg.door_step_rad, cfg.door_step_arc_m / max(radius, 1e-3))
        step = min(step, cfg.door_target_rad - total + 1e-3)
        hand_next = rotate_about_axis_z(now, hinge_xy, sign * step)
        leaf = door_leaf(hinge_xy, closed_dir, width, sign, total + step)
        here = run.base()
        orbit = SE2Pose.from_matrix(rotate_about_axis_z(here.matrix(), hinge_xy, sign * step))
        hits_body = _leaf_hits_body(run, here, leaf)
        wraps = _wraps(run, here, leaf, hand_next)
        arm_clean = not hits_body and (cfg.door_arm_first or not wraps)
        base_ok = not base_stuck and run.drive_clear(
            here, orbit, boxes, [], cfg.orbit_margin_m, keep_off_touched=True
        )
        # Preference: the arm while it stays clean, else the base, else the arm all the
        # same (let go later round the free edge), never the leaf into the body.
        plan = ["arm", "base"] if arm_clean else ["base"] if base_ok else []
        if not plan and not hits_body:
            plan = ["arm"]
        wrapped = wrapped or (plan[:1] == ["arm"] and wraps)
        if not plan:
            note = f"door stopped at {total:.2f} rad: no room for the base to follow it"
            break
        moved_by = plan[0]
        for mover in plan:
            moved_by = mover
            if mover == "arm":
                result = run.move_arm(hand_next)
                if result.success or not result.message.startswith("unreachable") or not base_ok:
                    break
            else:
                result = run.move_base(orbit)
                assisted += 1
                # Stopped by something the graph does not hold (a wall): no more of that.
                base_stuck = not result.success
                break
        commanded += step
        after = run.hand()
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
            return PullOutcome(False, "", Articulation.DRAWER, None, out_m)  # it slides
        if opened >= cfg.hinge_refit_rad:
            refit = hinge_from_track(start, track, min_turn_rad=0.5 * cfg.hinge_refit_rad)
            if refit is not None and _plausible_hinge(refit, start, geometry):
                hinge_xy = refit
                sign = opening_sign(hinge_xy, start[:2, 3], geometry.plane.normal)
                closed_dir = _closed_direction(geometry, hinge_xy, start)
        stalls = stalls + 1 if gained < cfg.stall_fraction * step else 0
        if stalls >= 2:
            note = f"door stopped at {already_rad + opened:.2f} rad ({result.message})"
            break
    total = already_rad + opened
    # For what follows (letting go, walking off) the leaf errs long: a far edge's points
    # are sparse, and a handle sits a few centimetres in from the free edge.
    radius = float(np.linalg.norm(start[:2, 3] - hinge_xy))
    long_width = max(width, radius + 0.08)
    run.door_leaf = door_leaf(hinge_xy, closed_dir, long_width, sign, total, cfg.leaf_clearance_m)
    run.measures["opened_rad"] = round(total, 4)
    run.measures["base_assist_steps"] = run.measures.get("base_assist_steps", 0.0) + assisted
    run.measures["arm_wrapped"] = float(wrapped)
    run.measures["hinge_radius_m"] = round(float(np.linalg.norm(start[:2, 3] - hinge_xy)), 4)
    if total >= cfg.door_success_rad:
        return PullOutcome(True, f"door opened {total:.2f} rad")
    return PullOutcome(False, note or f"door opened only {total:.2f} rad")


# -- drawers ---------------------------------------------------------------------------------
def _near_body(run: OpenRun, world_T_gripper: Matrix) -> bool:
    """Is the hand within `drawer_clear_m` of the body's front (it drags the drawer in)?"""
    base = run.base()
    offset = world_T_gripper[:2, 3] - np.array([base.x, base.y])
    ahead = float(offset @ np.array([math.cos(base.yaw), math.sin(base.yaw)]))
    return ahead <= run.config.body_half_length_m + run.config.drawer_clear_m


def pull_drawer(
    run: OpenRun, geometry: OpenGeometry, already_m: float, allow_switch: bool
) -> PullOutcome:
    """Pull the held handle straight out to the end of the slide (see the module
    docstring). `already_m`: how far the handle had come out when this pull began."""
    cfg = run.config
    direction = geometry.plane.normal.copy()
    start = run.hand()
    track: list[Matrix] = []
    pulled = 0.0
    assisted = 0
    end = ""
    result = MotionResult(False, "not moved")
    for _ in range(cfg.max_steps):
        if already_m + pulled >= cfg.drawer_max_m:
            end = "pulled the full length"
            break
        now = run.hand()
        step = min(cfg.drawer_step_m, cfg.drawer_max_m - already_m - pulled + 1e-3)
        goal = now.copy()
        goal[:3, 3] += step * direction
        result = run.move_arm(goal)
        by_base = False
        if not result.success and (
            result.message.startswith("unreachable") or _near_body(run, now)
        ):
            here = run.base()
            back = SE2Pose(here.x + step * direction[0], here.y + step * direction[1], here.yaw)
            result = run.move_base(back)
            by_base = True
            assisted += 1
        after = run.hand()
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
        if allow_switch and abs(turned) >= cfg.drawer_turn_is_door_rad:  # it turns: a door
            refit = hinge_from_track(start, track, min_turn_rad=0.5 * abs(turned))
            hinge = None
            if refit is not None and _plausible_hinge(refit, start, geometry):
                radius = float(np.linalg.norm(start[:2, 3] - refit))
                sign = opening_sign(refit, start[:2, 3], geometry.plane.normal)
                hinge = HingeEstimate(refit, radius, sign)
            return PullOutcome(False, "", Articulation.DOOR, hinge, abs(turned))
        line = line_from_track(start[:3, 3], [t[:3, 3] for t in track], min_travel_m=0.05)
        if line is not None and float(line @ geometry.plane.normal) > math.cos(0.35):
            direction = line
        if gained < cfg.stall_fraction * step and (by_base or not result.success):
            end = f"stopped after {already_m + pulled:.2f} m ({result.message})"
            break
    total = already_m + max(0.0, pulled)
    run.drawer_shift_m = total
    run.measures["pulled_m"] = round(total, 4)
    run.measures["base_assist_steps"] = run.measures.get("base_assist_steps", 0.0) + assisted
    if total >= cfg.drawer_success_m:
        return PullOutcome(True, f"drawer pulled {total:.2f} m ({end or 'step budget'})")
    return PullOutcome(False, f"drawer pulled only {total:.2f} m ({end or 'step budget'})")
