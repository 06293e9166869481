"""Letting go after `open`, folding the arm without undoing the work, and standing where
the next look sees inside.

A stow from where the hand let go swings the arm through a swung door (it sweeps it
shut: measured 1.3 -> 0.7 rad) or into a pulled drawer (1.0 -> 0.4 of its travel). So the
hand first backs out along its approach; the base backs off as little as needed (`stow_plan`:
the nearest pose, straight back or fanned round it, from which the hand reaches the arm's
ready pose on a clear line, or round a door's free edge); the hand goes to the ready pose
in front of the body; only then the arm stows. All checks are against the graph's boxes
(at their heights, for the hand), the pulled drawer and the door as the pull left them.

Then the robot walks to face the opening (`face_opening`) so that the loop's look after
`notify_action` sees inside, preferring a place where that look can turn the robot about
(`turn_room`); the skill itself does not look after acting.
"""

from __future__ import annotations

import logging
import math

import numpy as np
from numpy.typing import NDArray

from curiousbot.robots.base import SE2Pose
from curiousbot.skills.open_approach import leg_clear
from curiousbot.skills.open_clearance import Box2, Segment2, segment_distance, sight_clear
from curiousbot.skills.open_run import Articulation, OpenGeometry, OpenRun, horizontal

log = logging.getLogger(__name__)


def release(run: OpenRun, geometry: OpenGeometry | None, face: bool = True) -> None:
    """Let go, back off, fold the arm (see the module docstring); face the opening if asked."""
    cfg = run.config
    run.open_gripper()
    if not run.arm_used:
        return
    hand = run.hand()
    if cfg.retract_m > 0:
        # Out along the approach, else straight out horizontally (a tilted hand low down
        # may not reach back up along its axis).
        for direction in (-hand[:3, 2], -horizontal(hand[:3, 2])):
            back = hand.copy()
            back[:3, 3] += cfg.retract_m * direction
            if run.move_arm(back).success:
                break
        hand = run.hand()
    boxes, segments = run.obstacles(geometry)
    here = run.base()
    plan = stow_plan(run, here, hand[:3, 3], -hand[:2, 2], boxes, segments)
    if plan is None:
        log.info("open: no clear way to fold the arm from %s; stowing where it is", here)
    else:
        goal, route = plan
        if math.hypot(goal.x - here.x, goal.y - here.y) > 1e-3:
            result = run.move_base(goal)
            log.debug("open: backed off to %s (%s)", goal, result.message)
        for waypoint in route:
            through = run.hand()
            through[:3, 3] = waypoint
            log.debug("open: hand round the door's edge (%s)", run.move_arm(through).message)
        result = run.move_arm(run.ready_pose(run.base()))
        log.debug("open: hand in to the ready pose (%s)", result.message)
    run.timed(run.context.robot.stow_arm())
    run.arm_used = False
    if face and geometry is not None:
        face_opening(run, geometry, boxes, segments)


def stow_plan(
    run: OpenRun,
    here: SE2Pose,
    hand: NDArray[np.float64],
    away_xy: NDArray[np.float64],
    boxes: list[Box2],
    segments: list[Segment2],
) -> tuple[SE2Pose, list[NDArray[np.float64]]] | None:
    """The nearest base pose (same heading; straight back along `away_xy`, the hand's way
    out, or a fan of headings round it, at the growing `retreat_steps_m`) from which the
    hand (at `hand`, x y z) reaches the ready pose clear of the obstacles, directly or round
    a door's free edge (the waypoints), the base and hand having got there clear too."""
    cfg = run.config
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
            if not hand_clear(hand, hand + shift, boxes, segments, 0.05):
                continue
            route = _hand_route(run, hand + shift, goal, boxes, segments)
            if route is None:
                continue
            if distance == 0.0 or run.drive_clear(
                here, goal, boxes, segments, keep_off_touched=True
            ):
                return goal, route
    return None


def _hand_route(
    run: OpenRun,
    hand: NDArray[np.float64],
    base: SE2Pose,
    boxes: list[Box2],
    segments: list[Segment2],
) -> list[NDArray[np.float64]] | None:
    """Waypoints (x, y, z) for the hand to the ready pose of `base`: none when the straight
    line is clear, else one round a door's free edge (at the hand's height)."""
    margin = run.config.hand_margin_m
    ready = run.ready_pose(base)[:3, 3]
    if hand_clear(hand, ready, boxes, segments, margin):
        return []
    for segment in segments:
        along = segment.b - segment.a
        along = along / max(float(np.linalg.norm(along)), 1e-9)
        across = np.array([-along[1], along[0]])
        if float(across @ (hand[:2] - segment.a)) < 0:
            across = -across  # towards the hand's side
        for beyond, out in ((0.15, 0.1), (0.22, 0.05), (0.15, 0.2)):
            waypoint = np.array([*(segment.b + beyond * along + out * across), hand[2]])
            if hand_clear(hand, waypoint, boxes, segments, 0.05) and hand_clear(
                waypoint, ready, boxes, segments, margin
            ):
                return [waypoint]
    return None


def hand_clear(
    start: NDArray[np.float64],
    end: NDArray[np.float64],
    boxes: list[Box2],
    segments: list[Segment2],
    margin_m: float,
) -> bool:
    """Does the hand's straight path (x, y, z) keep `margin_m` from the door (all its
    height) and out of the inflated boxes at their heights (sampled every 2 cm)? The wrist
    rides up to 0.15 m above the fingertips. A box the hand starts in (it let go of it)
    it may only leave, never enter deeper."""
    for segment in segments:
        if segment_distance(start[:2], end[:2], segment.a, segment.b) < margin_m:
            return False
    count = max(2, math.ceil(float(np.linalg.norm(end - start)) / 0.02) + 1)

    def depth(point: NDArray[np.float64], box: Box2) -> float:
        """How far inside the inflated box the point is (negative: outside)."""
        low = np.array([*(box.low - margin_m), box.z_low - 0.15])
        high = np.array([*(box.high + margin_m), box.z_high + 0.05])
        return float(np.min(np.minimum(point - low, high - point)))

    start_depth = {id(b): max(0.0, depth(start, b)) for b in boxes}
    for k in range(count):
        point = start + (end - start) * (k / (count - 1))
        for box in boxes:
            if depth(point, box) > start_depth[id(box)] + 1e-3:
                return False
    return True


def face_opening(
    run: OpenRun, geometry: OpenGeometry, boxes: list[Box2], segments: list[Segment2]
) -> None:
    """Stand where the camera sees into what was opened, for the loop's next look: in
    front of the opening, turned about it until the drive there, the pose and the line of
    sight clear the swung door and the graph's boxes; else turn on the spot."""
    cfg = run.config
    n = geometry.plane.normal
    inside = geometry.panel_center
    target = np.array(geometry.handle.center if inside is None else inside, dtype=np.float64)
    if geometry.articulation is Articulation.DRAWER:
        target = target + run.drawer_shift_m * n[:3]  # the drawer sits out of the unit
        camera_m = cfg.drawer_view_camera_m
    else:
        camera_m = cfg.door_view_camera_m
    target = target - cfg.inside_depth_m * n[:3]
    here = run.base()
    base_m = camera_m + cfg.camera_ahead_m
    away = 1.0
    if run.door_leaf is not None:  # prefer turning away from the swung door's side
        rel = 0.5 * (run.door_leaf.a + run.door_leaf.b) - target[:2]
        away = -1.0 if float(n[0] * rel[1] - n[1] * rel[0]) > 0 else 1.0
    views = []
    for extra in (0.0, 0.3, 0.6):
        for turn in (0.0, 0.3, -0.3, 0.6, -0.6, 0.9, -0.9):
            c, s = math.cos(away * turn), math.sin(away * turn)
            direction = np.array([c * n[0] - s * n[1], s * n[0] + c * n[1]])
            xy = target[:2] + (base_m + extra) * direction
            goal = SE2Pose(float(xy[0]), float(xy[1]), math.atan2(-direction[1], -direction[0]))
            eye = xy - cfg.camera_ahead_m * direction
            if sight_clear(eye, target[:2], segments):
                views.append(goal)
    # Where the loop's look can turn the robot about (beside a wall, turning in place
    # sweeps the body's corners into it) first.
    roomy = [goal for goal in views if turn_room(run, geometry, goal)]
    views = roomy + [goal for goal in views if goal not in roomy]
    # Routes, simplest first: straight there; turn on the spot, then straight there; out
    # of the swung door's way first (away from the hinge, past the free edge, ...), turn,
    # then there. Every leg's drive must be clear.
    routes: list[list[SE2Pose]] = [[goal] for goal in views]
    routes += [[SE2Pose(here.x, here.y, goal.yaw), goal] for goal in views]
    front_yaw = math.atan2(-n[1], -n[0])
    headings = (here.yaw, front_yaw, front_yaw + math.pi / 2, front_yaw - math.pi / 2)
    for goal in views[:4]:
        for heading in headings:  # turn on the spot, step aside, turn, go there
            for waypoint in _waypoints(here, run.door_leaf):
                first = SE2Pose(here.x, here.y, heading)
                aside = SE2Pose(waypoint.x, waypoint.y, heading)
                turned = SE2Pose(waypoint.x, waypoint.y, goal.yaw)
                routes.append([first, aside, turned, goal])
    for route in routes:
        legs = zip([here, *route[:-1]], route, strict=True)
        if all(run.drive_clear(a, b, boxes, segments, keep_off_touched=True) for a, b in legs):
            log.debug("open: to face the opening: %s", route)
            for a, b in zip([here, *route[:-1]], route, strict=True):
                distance = math.hypot(b.x - a.x, b.y - a.y)
                turn = abs(math.remainder(b.yaw - a.yaw, math.tau))
                if distance > 1e-3 or turn > 1e-3:
                    # Straight, as checked: the navigator does not know the swung door
                    # (the graph still has it closed) and may plan round into it.
                    run.move_base(b, timeout_s=2.0 * (distance / 0.5 + turn / 0.8) + 2.0)
            return
    log.info("open: no clear way to face the opening; turning towards it where it stands")
    heading = math.atan2(target[1] - here.y, target[0] - here.x)
    turn_only = SE2Pose(here.x, here.y, heading)
    if run.drive_clear(here, turn_only, boxes, segments, keep_off_touched=True):
        run.move_base(turn_only, timeout_s=20.0)


def turn_room(run: OpenRun, geometry: OpenGeometry, pose: SE2Pose) -> bool:
    """Can the robot turn in place at `pose` by `look_turn_room_rad` either way, clear of
    the graph's boxes and the voxel map's walls (`leg_clear`)?"""
    turn = run.config.look_turn_room_rad
    return all(
        leg_clear(run, geometry, pose, SE2Pose(pose.x, pose.y, pose.yaw + sign * turn))
        for sign in (1.0, -1.0)
    )


def _waypoints(here: SE2Pose, leaf: Segment2 | None) -> list[SE2Pose]:
    """Places to step to first when the swung door stands between the robot and where it
    wants to look from: away from the hinge and out past the free edge, at two reaches."""
    out = []
    directions = []
    if leaf is not None:
        radial = np.array([here.x, here.y]) - leaf.a
        directions.append(radial / max(float(np.linalg.norm(radial)), 1e-9))
        beyond = leaf.b + 0.5 * (leaf.b - leaf.a) / max(
            float(np.linalg.norm(leaf.b - leaf.a)), 1e-9
        )
        to_beyond = beyond - [here.x, here.y]
        directions.append(to_beyond / max(float(np.linalg.norm(to_beyond)), 1e-9))
    directions.append(np.array([-math.cos(here.yaw), -math.sin(here.yaw)]))
    directions += [np.array([math.cos(a), math.sin(a)]) for a in np.linspace(0, math.tau, 8, False)]
    for reach in (0.5, 0.9):
        for direction in directions:
            xy = np.array([here.x, here.y]) + reach * direction
            out.append(SE2Pose(float(xy[0]), float(xy[1]), here.yaw))
    return out
