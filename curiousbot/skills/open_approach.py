"""Getting the base to the handle for `open`: a view the navigator reaches, then the stand.

The poses `open` wants are exact: the camera square to the handle for the near look, the
base at a measured standoff straight in front of it for the grasp. A path navigator plans
for the whole footprint with a margin, drives its segments along its heading and needs room
to turn, so in front of a low unit beside a wall (a nightstand at the end of a corridor)
the exact pose may have no path into it at all, and a small thing on the floor (a shoe)
may stand on it. So:

- **the view** is the first pose the navigator reaches of: the one square to the handle,
  then (a navigator that can search for poses, `PoseFinder`, is asked) the best reachable
  pose facing the handle from about as far and not far off its normal, then a fan of
  poses round the normal at a few distances;
- **the stand** is each candidate in turn (the caller's, clear of the graph's boxes first):
  from near enough, the robot drives the last stretch itself, straight (the base turns on
  the way), when the graph's boxes and the voxel map's walls and seen surfaces leave it
  clear (`leg_clear`); otherwise, or when that stops short, through the navigator.

Short straight moves near furniture are how the pull and the release move the base too
(`OpenRun.move_base`).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from curiousbot.graph.node import NodeId
from curiousbot.mapping.labels import VoxelLabel
from curiousbot.robots.base import MotionResult, SE2Pose
from curiousbot.skills.base import SpaceQuery
from curiousbot.skills.open_run import OpenGeometry, OpenRun

log = logging.getLogger(__name__)


@runtime_checkable
class PoseFinder(Protocol):
    """A navigator that can name a reachable base pose facing a point
    (`curiousbot.skills.navigation.PathNavigator.facing_pose`)."""

    def facing_pose(
        self,
        target_xy: tuple[float, float],
        distance_m: tuple[float, float],
        *,
        direction_rad: float | None = None,
        max_angle_rad: float = math.pi,
        ignore: Sequence[NodeId] = (),
    ) -> SE2Pose | None: ...


def near(run: OpenRun, goal: SE2Pose, result: MotionResult) -> bool:
    """Did a motion towards `goal` end there, or within the navigation tolerance?"""
    if result.success:
        return True
    here = run.base()
    return math.hypot(here.x - goal.x, here.y - goal.y) <= run.config.navigation_tolerance_m


def facing(xy: NDArray[np.float64], target: NDArray[np.float64]) -> SE2Pose:
    """The base pose at `xy` facing `target` (x, y)."""
    yaw = math.atan2(float(target[1] - xy[1]), float(target[0] - xy[0]))
    return SE2Pose(float(xy[0]), float(xy[1]), yaw)


def view_fan(
    aim: NDArray[np.float64],
    normal: NDArray[np.float64],
    base_m: Sequence[float],
    turns_rad: Sequence[float],
) -> list[SE2Pose]:
    """Poses facing `aim` from each base distance, turned about it off the normal by each
    angle (the square one first when 0 comes first)."""
    poses = []
    for turn in turns_rad:
        c, s = math.cos(turn), math.sin(turn)
        direction = np.array([c * normal[0] - s * normal[1], s * normal[0] + c * normal[1]])
        for distance in base_m:
            poses.append(facing(aim[:2] + distance * direction, aim[:2]))
    return poses


def walk_to_view(
    run: OpenRun, aim: NDArray[np.float64], normal: NDArray[np.float64], square: list[SE2Pose]
) -> tuple[SE2Pose | None, MotionResult]:
    """Walk to where the camera sees `aim` from in front (see the module docstring);
    `square` are the poses square to it, preferred first. Returns the view reached (None
    if none) and the last motion.

    When no view is reachable, the robot turns to face `aim` where it stands, looks, and
    tries once more: the navigator does not drive through floor never seen free (the
    shadow a pushed chair left, a corner the survey saw only from afar), and the way to
    the handle lies in that direction."""
    view, moved = _walk_to_view(run, aim, normal, square)
    if view is not None or not look_towards(run, aim):
        return view, moved
    log.info("open: no view of the handle reachable; looked towards it, trying again")
    return _walk_to_view(run, aim, normal, square)


def look_towards(run: OpenRun, aim: NDArray[np.float64]) -> bool:
    """Turn in place to face `aim` (through the navigator) and look once; False if the
    robot could not turn."""
    here = run.base()
    yaw = math.atan2(float(aim[1]) - here.y, float(aim[0]) - here.x)
    if abs(math.remainder(yaw - here.yaw, math.tau)) > 0.1:
        turned = run.go_to(SE2Pose(here.x, here.y, yaw))
        if not turned.success:
            log.info("open: cannot turn towards %s (%s)", np.round(aim[:2], 2), turned.message)
            return False
    run.context.look()
    return True


def _walk_to_view(
    run: OpenRun, aim: NDArray[np.float64], normal: NDArray[np.float64], square: list[SE2Pose]
) -> tuple[SE2Pose | None, MotionResult]:
    cfg = run.config
    tried: list[SE2Pose] = []
    moved = MotionResult(False, "no view pose")

    def attempt(pose: SE2Pose) -> bool:
        nonlocal moved
        if any(math.hypot(pose.x - t.x, pose.y - t.y) < 0.1 for t in tried):
            return False
        tried.append(pose)
        moved = run.go_to(pose)
        if near(run, pose, moved):
            return True
        # The navigator may not get the robot out of a tight spot it stands in (a
        # corridor's corner after the last open) where a short straight leg does.
        moved = straight_leg(run, None, pose) or moved
        return near(run, pose, moved)

    for pose in square[:1]:
        if attempt(pose):
            return pose, moved
    base_m = [math.hypot(p.x - float(aim[0]), p.y - float(aim[1])) for p in square]
    navigator = run.context.navigator
    if isinstance(navigator, PoseFinder):
        found = navigator.facing_pose(
            (float(aim[0]), float(aim[1])),
            (min(base_m) - cfg.view_range_m, max(base_m) + cfg.view_range_m),
            direction_rad=math.atan2(float(normal[1]), float(normal[0])),
            max_angle_rad=cfg.view_max_angle_rad,
        )
        if found is not None:
            log.info("open: the square view is out of reach; viewing from %s", found)
            if attempt(found):
                return found, moved
    turns = [0.0]
    for k in range(1, 4):
        angle = k * cfg.view_max_angle_rad / 3.0
        turns += [angle, -angle]
    farther = [max(base_m) + cfg.view_range_m]
    for pose in [*square[1:], *view_fan(aim, normal, [*base_m, *farther], turns)]:
        if attempt(pose):
            return pose, moved
    return None, moved


def walk_to_stand(
    run: OpenRun, geometry: OpenGeometry, stands: Sequence[SE2Pose]
) -> tuple[SE2Pose | None, MotionResult]:
    """Get the base to the first reachable stand of `stands` (see the module docstring):
    the stand reached (None if none) and the last motion."""
    moved = MotionResult(False, "no stand pose")
    for stand in stands:
        leg = straight_leg(run, geometry, stand)
        if leg is not None:
            moved = leg
            if near(run, stand, moved):
                return stand, moved
            log.info("open: the straight leg to %s stopped (%s)", stand, moved.message)
        moved = run.go_to(stand)
        if near(run, stand, moved):
            return stand, moved
        log.info("open: cannot stand at %s (%s); trying the next stand", stand, moved.message)
    return None, moved


def straight_leg(run: OpenRun, geometry: OpenGeometry | None, goal: SE2Pose) -> MotionResult | None:
    """Drive straight to `goal` (the base turning on the way) if it is within
    `straight_leg_max_m` and the way is clear (`leg_clear`); None if not tried."""
    cfg = run.config
    here = run.base()
    distance = math.hypot(goal.x - here.x, goal.y - here.y)
    if distance > cfg.straight_leg_max_m or not leg_clear(run, geometry, here, goal):
        return None
    turn = abs(math.remainder(goal.yaw - here.yaw, math.tau))
    return run.move_base(goal, timeout_s=2.0 * (distance / 0.5 + turn / 0.8) + 2.0)


def leg_clear(run: OpenRun, geometry: OpenGeometry | None, start: SE2Pose, goal: SE2Pose) -> bool:
    """Is a straight drive from `start` to `goal` clear of the graph's boxes (`drive_clear`)
    and of the walls and measured surfaces of the voxel map (`space_clear`: below the
    body's underside by the legs, above it by the body)?"""
    boxes, segments = run.obstacles(geometry)
    if not run.drive_clear(start, goal, boxes, segments):
        log.debug("open: a straight leg to %s meets the graph's boxes", goal)
        return False
    clear = walls_clear(run, start, goal)
    if not clear:
        log.debug("open: a straight leg to %s meets a wall or a seen surface", goal)
    return clear


def walls_clear(
    run: OpenRun,
    start: SE2Pose,
    goal: SE2Pose,
    margin_m: float | None = None,
    *,
    exempt_start: bool = True,
) -> bool:
    """The voxel map's part of `leg_clear`: below the body's underside by the legs, above
    it by the body (`space_clear`, `margin_m` default `clearance_margin_m`); True without
    a voxel map. `walls_clear(run, pose, pose, exempt_start=False)`: does the body fit at
    `pose`?"""
    space = run.context.space_map
    if space is None:
        return True
    cfg = run.config
    low = [h for h in cfg.leg_check_heights_m if h < cfg.body_bottom_m]
    high = [h for h in cfg.leg_check_heights_m if h >= cfg.body_bottom_m]
    legs = min(cfg.leg_half_length_m, cfg.body_half_length_m)
    width = cfg.body_half_width_m
    margin = cfg.clearance_margin_m if margin_m is None else margin_m
    return space_clear(
        space, start, goal, legs, width, margin, heights_m=low, exempt_start=exempt_start
    ) and space_clear(
        space,
        start,
        goal,
        cfg.body_half_length_m,
        width,
        margin,
        heights_m=high,
        exempt_start=exempt_start,
    )


def space_clear(
    space: SpaceQuery,
    start: SE2Pose,
    goal: SE2Pose,
    half_length_m: float,
    half_width_m: float,
    margin_m: float,
    *,
    heights_m: Sequence[float] = (0.1, 0.2, 0.3, 0.4, 0.5),
    spacing_m: float = 0.05,
    min_unknown: int = 2,
    exempt_start: bool = True,
) -> bool:
    """Does the body (a rectangle grown by `margin_m`), driven straight from `start` to
    `goal` and turning on the way, stay inside the room (no `OUTSIDE` voxel) and off
    measured surfaces (no floor column with `min_unknown` or more `UNKNOWN` voxels at
    `heights_m`: single noisy voxels do not count)? The body's place at `start` (with
    the margin) is exempt unless `exempt_start` is False: the robot stands there, and its
    own camera never sees it.
    Unexplored space passes: the graph's boxes answer for objects the robot has seen."""
    distance = math.hypot(goal.x - start.x, goal.y - start.y)
    turn = math.remainder(goal.yaw - start.yaw, math.tau)
    count = max(2, math.ceil(max(distance / 0.1, abs(turn) / 0.2)) + 1)
    along = np.arange(-half_length_m - margin_m, half_length_m + margin_m + 1e-9, spacing_m)
    across = np.arange(-half_width_m - margin_m, half_width_m + margin_m + 1e-9, spacing_m)
    local = np.stack(np.meshgrid(along, across, indexing="ij"), axis=-1).reshape(-1, 2)
    columns = []
    for s in np.linspace(0.0, 1.0, count):
        x, y = start.x + s * (goal.x - start.x), start.y + s * (goal.y - start.y)
        yaw = start.yaw + s * turn
        c, si = math.cos(yaw), math.sin(yaw)
        columns.append(
            np.column_stack(
                [x + c * local[:, 0] - si * local[:, 1], y + si * local[:, 0] + c * local[:, 1]]
            )
        )
    xy = np.concatenate(columns)
    if not exempt_start:
        return _columns_clear(space, xy, heights_m, min_unknown)
    c, si = math.cos(start.yaw), math.sin(start.yaw)
    rel = xy - [start.x, start.y]
    own = (np.abs(c * rel[:, 0] + si * rel[:, 1]) <= half_length_m + margin_m + 1e-6) & (
        np.abs(-si * rel[:, 0] + c * rel[:, 1]) <= half_width_m + margin_m + 1e-6
    )
    return _columns_clear(space, xy[~own], heights_m, min_unknown)


def _columns_clear(
    space: SpaceQuery, xy: NDArray[np.float64], heights_m: Sequence[float], min_unknown: int
) -> bool:
    """No floor column at `xy` is outside the room or has `min_unknown` `UNKNOWN` voxels
    at `heights_m`."""
    if len(xy) == 0 or len(heights_m) == 0:
        return True
    heights = np.asarray(heights_m, dtype=np.float64)
    points = np.column_stack([np.repeat(xy, len(heights), axis=0), np.tile(heights, len(xy))])
    labels = np.asarray(space.labels_at(points)).reshape(len(xy), len(heights))
    if np.any(labels == VoxelLabel.OUTSIDE):
        return False
    return not bool(np.any((labels == VoxelLabel.UNKNOWN).sum(axis=1) >= min_unknown))
