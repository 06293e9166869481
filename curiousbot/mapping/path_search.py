"""Base paths on the floor grid: A* with a clearance cost, then a few straight segments.

1. Search. `pyastar2d` (A* on an 8-connected grid) runs over the cells whose clearance
   lets the body's center pass (`radius_m`: half its width plus the margin), with a cost
   per cell of 1 plus `clearance_weight` times the shortfall below the preferred clearance
   (the turn radius by default), so paths keep to the middle of gaps, away from furniture.
2. Simplification. From each vertex the farthest path point in line of sight becomes the
   next vertex, where line of sight means the body driven along the segment (heading
   along it: a rectangle as long as the segment plus the body) stays clear, and turning
   in place at the vertex towards the segment is clear too. Vertices where the robot can
   turn all the way round are preferred. A depth-first search backtracks to nearer
   points (`branching` per vertex) when the robot cannot go on from a vertex or turn to
   the goal heading at the end, within `max_checks` footprint tests per query. A segment
   up to `reverse_max_m` long may be driven backwards when turning to face it is blocked
   but turning to face away is not (backing out of a niche). Where neither turn fits,
   a segment up to `sideways_max_m` may be driven holding the heading (a holonomic base
   slides sideways or at a slant) to a point where the body can turn, or to the goal.
3. Ends. A start where the body does not fit (the robot stands close to a cabinet it
   just opened) first backs off or moves forward along its heading, whichever frees it
   first. A goal in an obstacle or unknown space moves to the nearest cell within
   `goal_tolerance_m` where the body fits at the goal's heading and that the start
   reaches. When the robot cannot turn to the goal heading where it arrives, the last
   segment becomes a straight approach along the goal heading, or failing that, a slide
   into the goal from a nearby spot where the body turns to the goal heading.

`cost_to_go` gives the path cost from one cell to every other one (Dijkstra, same cost),
for ranking many candidate goals (viewpoints) in one pass.
"""

from __future__ import annotations

import functools
import logging
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
import pyastar2d
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from curiousbot.mapping.floor_grid import FloorGrid
from curiousbot.robots.base import SE2Pose

log = logging.getLogger(__name__)


class PathConfig(BaseModel):
    """Path search and simplification settings (metres, radians)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    clearance_weight: float = Field(8.0, ge=0.0)  # cost per cell at zero clearance slack
    preferred_clearance_m: float | None = Field(None, gt=0.0)  # None: the turn radius
    goal_tolerance_m: float = Field(0.25, ge=0.0)  # how far a blocked goal may move
    yaw_step_rad: float = Field(0.08, gt=0.0)  # resolution of turn-in-place checks
    reverse_max_m: float = Field(1.0, ge=0.0)  # longest segment driven backwards
    sideways_max_m: float = Field(1.5, ge=0.0)  # longest segment driven holding the heading
    slide_approaches: int = Field(6, ge=0)  # turn spots tried to slide into a cramped goal
    max_turn_escape_rad: float = Field(1.0, ge=0.0)  # turn tried to free a wedged start
    escape_max_m: float = Field(1.2, ge=0.0)  # longest straight move to free the start
    approach_m: tuple[float, ...] = (0.4, 0.7, 1.0)  # straight final approaches tried
    branching: int = Field(2, ge=1)  # segment options tried per vertex before backtracking
    max_checks: int = Field(600, ge=1)  # footprint checks per query (bounds a failure)


@dataclass(frozen=True)
class PlannedPath:
    """Waypoints to drive through from `start`: turn in place to each one's yaw, then
    drive to its x, y.

    The yaw is the segment's direction, or its opposite for a segment driven backwards.
    `goal` is where the path ends (the requested goal, or the nearest reachable pose);
    after the last waypoint the robot turns to `goal.yaw`.
    """

    start: SE2Pose
    waypoints: tuple[SE2Pose, ...]
    goal: SE2Pose
    goal_moved_m: float = 0.0

    @property
    def length_m(self) -> float:
        """Length of the polyline from the start through the waypoints (m)."""
        xy = np.array([[self.start.x, self.start.y]] + [[w.x, w.y] for w in self.waypoints])
        return float(np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1)))


@dataclass(frozen=True)
class PathFailure:
    """Why no path was found: `reason` is `start_blocked`, `goal_blocked` or `unreachable`."""

    reason: str
    message: str


# -- footprint tests ----------------------------------------------------------------------
@functools.lru_cache(maxsize=512)
def _body_points(
    length_mm: int, width_mm: int, cell_mm: int, margin_mm: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Points of a rectangle centered at the origin, length along x (metres), and the
    clearance each needs: its outline every half cell needs the margin; a lattice inside
    (spacing s) needs s / sqrt(2), so no obstacle cell hides between the points."""
    length, width, cell = length_mm / 1000.0, width_mm / 1000.0, cell_mm / 1000.0
    step = cell / 2.0
    nx = max(2, math.ceil(length / step) + 1)
    ny = max(2, math.ceil(width / step) + 1)
    xs = np.linspace(-length / 2, length / 2, nx)
    ys = np.linspace(-width / 2, width / 2, ny)
    outline = np.concatenate(
        [
            np.column_stack([xs, np.full(nx, -width / 2)]),
            np.column_stack([xs, np.full(nx, width / 2)]),
            np.column_stack([np.full(ny, -length / 2), ys]),
            np.column_stack([np.full(ny, length / 2), ys]),
        ]
    )
    inner_step = max(2.0 * cell, 0.1)
    ix = np.arange(-length / 2 + inner_step / 2, length / 2, inner_step)
    iy = np.arange(-width / 2 + inner_step / 2, width / 2, inner_step)
    inner = np.stack(np.meshgrid(ix, iy, indexing="ij"), axis=-1).reshape(-1, 2)
    points = np.concatenate([outline, inner])
    need = np.concatenate(
        [np.full(len(outline), margin_mm / 1000.0), np.full(len(inner), inner_step / math.sqrt(2))]
    )
    return points, need


def rectangles_free(
    grid: FloorGrid, poses: NDArray[np.float64], length_m: float, width_m: float
) -> NDArray[np.bool_]:
    """Whether a rectangle (length along the yaw) centered at each pose (N x 3: x, y, yaw)
    keeps the footprint's margin from every obstacle."""
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    if len(poses) == 0:
        return np.zeros(0, dtype=bool)
    # Lengths round up to whole cells, so that segments share cached point sets.
    cell_mm = round(grid.cell_size_m * 1000)
    length_mm = math.ceil(round(length_m * 1000, 3) / cell_mm) * cell_mm
    points, need = _body_points(
        length_mm, round(width_m * 1000), cell_mm, round(grid.footprint.margin_m * 1000)
    )
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    xs = poses[:, 0][:, None] + c * points[None, :, 0] - s * points[None, :, 1]
    ys = poses[:, 1][:, None] + s * points[None, :, 0] + c * points[None, :, 1]
    clearance = grid.clearance_at(np.stack([xs.ravel(), ys.ravel()], axis=1)).reshape(xs.shape)
    result: NDArray[np.bool_] = np.all(clearance >= need[None, :], axis=1)
    return result


def poses_free(grid: FloorGrid, poses: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Whether the body fits (with its margin) at each pose (N x 3)."""
    foot = grid.footprint
    return rectangles_free(grid, poses, foot.length_m, foot.width_m)


def pose_free(grid: FloorGrid, x: float, y: float, yaw: float) -> bool:
    """Whether the body fits (with its margin) at (x, y, yaw)."""
    return bool(poses_free(grid, np.array([[x, y, yaw]]))[0])


def segment_free(grid: FloorGrid, a_xy: NDArray[np.float64], b_xy: NDArray[np.float64]) -> bool:
    """Whether driving from a to b with the heading along the segment (either way) is
    clear: the swept area is a rectangle as long as the segment plus the body."""
    foot = grid.footprint
    delta = b_xy - a_xy
    length = float(np.linalg.norm(delta))
    yaw = math.atan2(float(delta[1]), float(delta[0])) if length > 1e-9 else 0.0
    mid = (a_xy + b_xy) / 2.0
    pose = np.array([[mid[0], mid[1], yaw]])
    return bool(rectangles_free(grid, pose, foot.length_m + length, foot.width_m)[0])


def turn_free(
    grid: FloorGrid, x: float, y: float, yaw_from: float, yaw_to: float, step: float
) -> bool:
    """Whether turning in place at (x, y) from `yaw_from` to `yaw_to` (shortest way) is clear."""
    foot = grid.footprint
    if grid.clearance_at([[x, y]])[0] >= foot.turn_radius_m:
        return True
    delta = _wrap(yaw_to - yaw_from)
    count = max(2, math.ceil(abs(delta) / step) + 1)
    yaws = yaw_from + np.linspace(0.0, delta, count)
    poses = np.column_stack([np.full(count, x), np.full(count, y), yaws])
    return bool(np.all(poses_free(grid, poses)))


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


# -- costs --------------------------------------------------------------------------------
def cell_weights(grid: FloorGrid, config: PathConfig) -> NDArray[np.float32]:
    """A* cost of entering each cell (>= 1; inf where the body's center cannot pass)."""
    foot = grid.footprint
    preferred = config.preferred_clearance_m or foot.turn_radius_m
    clearance = grid.clearance_m
    shortfall = np.clip((preferred - clearance) / preferred, 0.0, 1.0)
    weights = (1.0 + config.clearance_weight * shortfall).astype(np.float32)
    weights[clearance < foot.radius_m] = np.inf
    return weights


def reachable_from(grid: FloorGrid, cell: tuple[int, int]) -> NDArray[np.bool_]:
    """Cells the body's center reaches from `cell` (8-connected, clearance >= radius)."""
    usable = grid.clearance_m >= grid.footprint.radius_m
    if not usable[cell]:
        return np.zeros(grid.shape, dtype=bool)
    labels, _ = ndimage.label(usable, structure=np.ones((3, 3), dtype=bool))
    result: NDArray[np.bool_] = labels == labels[cell]
    return result


def cost_to_go(grid: FloorGrid, start_xy: tuple[float, float], config: PathConfig) -> NDArray:
    """Path cost (metres, weighted by the clearance cost) from the start to every cell;
    inf where unreachable. Dijkstra over the same 8-connected cells as `plan_path`."""
    weights = cell_weights(grid, config).astype(np.float64)
    nx, ny = grid.shape
    ids = np.arange(nx * ny).reshape(nx, ny)
    finite = np.isfinite(weights)
    rows, cols, costs = [], [], []
    for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
        a = (slice(0, nx - dx), slice(max(0, -dy), ny - max(0, dy)))
        b = (slice(dx, nx), slice(max(0, dy), ny - max(0, -dy)))
        ok = finite[a] & finite[b]
        step = math.hypot(dx, dy) * grid.cell_size_m
        rows.append(ids[a][ok])
        cols.append(ids[b][ok])
        costs.append(step * 0.5 * (weights[a][ok] + weights[b][ok]))
    matrix = coo_matrix(
        (np.concatenate(costs), (np.concatenate(rows), np.concatenate(cols))),
        shape=(nx * ny, nx * ny),
    ).tocsr()
    start = grid.cell_of(start_xy)[0]
    out = np.full(nx * ny, np.inf)
    if not (grid.on_grid(start[None, :])[0] and finite[start[0], start[1]]):
        return out.reshape(nx, ny)
    out = dijkstra(matrix, directed=False, indices=int(ids[start[0], start[1]]))
    return np.asarray(out).reshape(nx, ny)


# -- planning -----------------------------------------------------------------------------
def plan_path(
    grid: FloorGrid, start: SE2Pose, goal: SE2Pose, config: PathConfig | None = None
) -> PlannedPath | PathFailure:
    """A path from `start` (the robot's pose now) to `goal`, or why there is none."""
    config = config or PathConfig()
    foot = grid.footprint
    weights = cell_weights(grid, config)
    start_xy = np.array([start.x, start.y])
    free = _usable(grid, start_xy) and pose_free(grid, start.x, start.y, start.yaw)
    # Where to set off from: here, or after a straight move along the heading (to where
    # the body can turn all the way round, or failing that, just fits).
    options: list[Callable[[], SE2Pose | None]] = [
        lambda: start if free else None,
        lambda: _escape(grid, start, config, require_turn=True),
        lambda: None if free else _escape(grid, start, config, sideways=True),
        lambda: None if free else _turn_escape(grid, start, config),
    ]
    tried, goal_fits = 0, 0
    last = start
    budget = _Budget(config.max_checks)
    for option in options:
        origin = option()
        if origin is None:
            continue
        tried += 1
        last = origin
        reach = reachable_from(grid, _cell(grid, np.array([origin.x, origin.y])))
        goal_fit = _fit_goal(grid, goal, reach, config)
        if goal_fit is None:
            continue
        goal_fits += 1
        waypoints = _plan_to(grid, weights, origin, goal_fit, config, budget, approach=True)
        if waypoints is not None:
            prefix = [] if origin is start else [origin]
            moved = math.hypot(goal_fit.x - goal.x, goal_fit.y - goal.y)
            return PlannedPath(start, tuple(prefix + waypoints), goal_fit, moved)
    if tried == 0:
        return PathFailure(
            "start_blocked",
            f"the robot at ({start.x:.2f}, {start.y:.2f}) has "
            f"{grid.clearance_at([start_xy])[0]:.2f} m clearance (needs "
            f"{foot.radius_m:.2f} m) and no straight move within {config.escape_max_m} m "
            f"along or across its heading, nor a turn within {config.max_turn_escape_rad} "
            "rad, frees it",
        )
    if goal_fits == 0:
        return PathFailure(
            "goal_blocked",
            f"no pose within {config.goal_tolerance_m} m of the goal ({goal.x:.2f}, "
            f"{goal.y:.2f}) fits the footprint and is reachable from the robot",
        )
    return PathFailure(
        "unreachable",
        f"no path for the {foot.length_m:.2f} x {foot.width_m:.2f} m footprint from "
        f"({last.x:.2f}, {last.y:.2f}) to ({goal.x:.2f}, {goal.y:.2f})",
    )


def first_plannable(
    grid: FloorGrid,
    start: SE2Pose,
    goals: list[SE2Pose],
    config: PathConfig | None = None,
    max_checks: int = 8,
) -> tuple[int, PlannedPath] | None:
    """The first of `goals` (in the given order, at most `max_checks` tried) that
    `plan_path` reaches without moving it, with its path."""
    strict = (config or PathConfig()).model_copy(update={"goal_tolerance_m": 0.0})
    for index, goal in enumerate(goals[:max_checks]):
        path = plan_path(grid, start, goal, strict)
        if isinstance(path, PlannedPath):
            return index, path
    return None


def _cell(grid: FloorGrid, xy: NDArray[np.float64]) -> tuple[int, int]:
    cell = grid.cell_of(xy)[0]
    nx, ny = grid.shape
    return (int(np.clip(cell[0], 0, nx - 1)), int(np.clip(cell[1], 0, ny - 1)))


def _usable(grid: FloorGrid, xy: NDArray[np.float64]) -> bool:
    return bool(grid.clearance_at([xy])[0] >= grid.footprint.radius_m)


def _fit_goal(
    grid: FloorGrid, goal: SE2Pose, reach: NDArray[np.bool_], config: PathConfig
) -> SE2Pose | None:
    """The goal, or the nearest reachable cell center within tolerance where it fits."""
    goal_cell = _cell(grid, np.array([goal.x, goal.y]))
    if reach[goal_cell] and pose_free(grid, goal.x, goal.y, goal.yaw):
        return goal
    if config.goal_tolerance_m <= 0:
        return None
    window = grid.disc(goal.x, goal.y, config.goal_tolerance_m) & reach
    cells = np.argwhere(window)
    if len(cells) == 0:
        return None
    centers = grid.center_of(cells)
    order = np.argsort(np.hypot(centers[:, 0] - goal.x, centers[:, 1] - goal.y), kind="stable")
    for index in order:
        x, y = (float(v) for v in centers[index])
        if pose_free(grid, x, y, goal.yaw):
            return SE2Pose(x, y, goal.yaw)
    return None


class _Budget:
    """Footprint checks one `plan_path` call may still spend (bounds a failing search)."""

    def __init__(self, checks: int) -> None:
        self.left = checks

    def spend(self) -> bool:
        self.left -= 1
        return self.left >= 0


def _plan_to(
    grid: FloorGrid,
    weights: NDArray[np.float32],
    start: SE2Pose,
    goal: SE2Pose,
    config: PathConfig,
    budget: _Budget,
    *,
    approach: bool,
) -> list[SE2Pose] | None:
    """Waypoints from a usable start to a fitting goal, ending turnable to goal.yaw."""
    start_xy, goal_xy = np.array([start.x, start.y]), np.array([goal.x, goal.y])
    if float(np.linalg.norm(goal_xy - start_xy)) < grid.cell_size_m:
        if turn_free(grid, start.x, start.y, start.yaw, goal.yaw, config.yaw_step_rad):
            return []
        cells = np.array([_cell(grid, start_xy)])
    else:
        path = pyastar2d.astar_path(
            weights, _cell(grid, start_xy), _cell(grid, goal_xy), allow_diagonal=True
        )
        if path is None:
            return None
        cells = np.asarray(path, dtype=np.int64)
    waypoints = _simplify(grid, cells, start, goal, config, budget)
    if waypoints is not None or not approach:
        return waypoints
    # Arrive along the goal heading instead: from behind the goal driving forwards, or
    # from in front of it backing in; either way holding the goal's yaw.
    ahead = np.array([math.cos(goal.yaw), math.sin(goal.yaw)])
    for distance in config.approach_m:
        for sign in (1.0, -1.0):
            if budget.left <= 0:
                return None
            if sign < 0 and distance > config.reverse_max_m:
                continue
            pre_xy = goal_xy - sign * distance * ahead
            if not (_usable(grid, pre_xy) and segment_free(grid, pre_xy, goal_xy)):
                continue
            pre = SE2Pose(float(pre_xy[0]), float(pre_xy[1]), goal.yaw)
            head = _plan_to(grid, weights, start, pre, config, budget, approach=False)
            if head is not None:
                return [*head, SE2Pose(goal.x, goal.y, goal.yaw)]
    # Or turn to the goal heading where the body can turn all the way round, nearby, and
    # slide into the goal holding it (a holonomic base).
    for pre_xy in _turn_spots(grid, goal_xy, config)[: config.slide_approaches]:
        if budget.left <= 0:
            return None
        if not slide_free(grid, pre_xy, goal_xy, goal.yaw):
            continue
        pre = SE2Pose(float(pre_xy[0]), float(pre_xy[1]), goal.yaw)
        head = _plan_to(grid, weights, start, pre, config, budget, approach=False)
        if head is not None:
            return [*head, SE2Pose(goal.x, goal.y, goal.yaw)]
    return None


def _turn_spots(
    grid: FloorGrid, xy: NDArray[np.float64], config: PathConfig
) -> NDArray[np.float64]:
    """Cell centers within `sideways_max_m` of `xy` where the body can turn all the way
    round, nearest first (at most one per 0.1 m ring step: neighbors add nothing)."""
    if config.sideways_max_m <= 0:
        return np.zeros((0, 2))
    window = grid.disc(float(xy[0]), float(xy[1]), config.sideways_max_m)
    window &= grid.clearance_m >= grid.footprint.turn_radius_m
    cells = np.argwhere(window)
    if len(cells) == 0:
        return np.zeros((0, 2))
    centers = grid.center_of(cells)
    distance = np.hypot(centers[:, 0] - xy[0], centers[:, 1] - xy[1])
    order = np.argsort(distance, kind="stable")
    centers, distance = centers[order], distance[order]
    _, first = np.unique(np.floor(distance / 0.1), return_index=True)
    result: NDArray[np.float64] = centers[np.sort(first)]
    return result


def _simplify(
    grid: FloorGrid,
    cells: NDArray[np.int64],
    start: SE2Pose,
    goal: SE2Pose,
    config: PathConfig,
    budget: _Budget,
) -> list[SE2Pose] | None:
    """Line-of-sight waypoints along an A* cell path, ending turnable to the goal's yaw.

    A depth-first search over the vertices: from each one, the farthest clear segments
    (to points where the body can turn all the way round, or the goal) first, then the
    farthest clear one to anywhere; at most `branching` options per vertex, and the
    footprint checks bounded by the budget.
    """
    foot = grid.footprint
    goal_xy = np.array([goal.x, goal.y])
    points = grid.center_of(cells)
    points[0] = [start.x, start.y]
    if len(points) == 1:
        points = np.vstack([points, goal_xy[None, :]])
    else:
        points[-1] = goal_xy
    turnable = grid.clearance_at(points) >= foot.turn_radius_m
    last = len(points) - 1

    def options(i: int, heading: float) -> Iterator[tuple[int, float]]:
        given, fallback = 0, None
        for j in range(last, i, -1):
            preferred = j == last or bool(turnable[j])
            if not preferred and fallback is not None:
                continue
            if not budget.spend():
                return
            yaw = _drive_yaw(grid, points[i], points[j], heading, config)
            if yaw is None:
                continue
            if not preferred:
                fallback = (j, yaw)
                continue
            yield j, yaw
            given += 1
            if given >= config.branching:
                return
        if fallback is not None:
            yield fallback
        # Last, a slide holding the heading, to the farthest point where the body can turn
        # (or the goal): out of a spot where the turns above do not fit.
        for j in range(last, i, -1) if config.sideways_max_m > 0 else ():
            if not (j == last or turnable[j]):
                continue
            if not budget.spend():
                return
            if _slide(grid, points[i], points[j], heading, config):
                yield j, heading
                return

    def search(i: int, heading: float) -> list[SE2Pose] | None:
        if i == last:
            ok = turn_free(grid, goal.x, goal.y, heading, goal.yaw, config.yaw_step_rad)
            return [] if ok else None
        for j, yaw in options(i, heading):
            rest = search(j, yaw)
            if rest is not None:
                return [SE2Pose(float(points[j][0]), float(points[j][1]), yaw), *rest]
        return None

    result = search(0, start.yaw)
    if result is None:
        log.debug("no drivable segments along the %d-cell path", len(points))
    return result


def _drive_yaw(
    grid: FloorGrid,
    a_xy: NDArray[np.float64],
    b_xy: NDArray[np.float64],
    heading: float,
    config: PathConfig,
) -> float | None:
    """The heading to drive a -> b with (forwards if the turn is clear, else backwards if
    short enough), or None when the segment or both turns are blocked."""
    if not segment_free(grid, a_xy, b_xy):
        return None
    delta = b_xy - a_xy
    forward = math.atan2(float(delta[1]), float(delta[0]))
    x, y = float(a_xy[0]), float(a_xy[1])
    if turn_free(grid, x, y, heading, forward, config.yaw_step_rad):
        return forward
    backward = _wrap(forward + math.pi)
    length = float(np.linalg.norm(delta))
    if length <= config.reverse_max_m and turn_free(
        grid, x, y, heading, backward, config.yaw_step_rad
    ):
        return backward
    return None


def _slide(
    grid: FloorGrid,
    a_xy: NDArray[np.float64],
    b_xy: NDArray[np.float64],
    heading: float,
    config: PathConfig,
) -> bool:
    """Whether a -> b may be driven holding `heading` (a holonomic base, as Spot's and the
    sim's: sideways or at a slant), within `sideways_max_m`."""
    length = float(np.linalg.norm(b_xy - a_xy))
    return length <= config.sideways_max_m and slide_free(grid, a_xy, b_xy, heading)


def slide_free(
    grid: FloorGrid, a_xy: NDArray[np.float64], b_xy: NDArray[np.float64], yaw: float
) -> bool:
    """Whether the body, holding `yaw`, can translate straight from a to b: its footprint
    at poses along the segment at most two cells apart keeps the margin (an obstacle
    between two of them would lie within the margin of one)."""
    length = float(np.linalg.norm(b_xy - a_xy))
    count = max(2, math.ceil(length / (2.0 * grid.cell_size_m)) + 1)
    t = np.linspace(0.0, 1.0, count)[:, None]
    xy = a_xy[None, :] + t * (b_xy - a_xy)[None, :]
    poses = np.column_stack([xy, np.full(count, yaw)])
    return bool(np.all(poses_free(grid, poses)))


def _turn_escape(grid: FloorGrid, start: SE2Pose, config: PathConfig) -> SE2Pose | None:
    """The smallest turn in place (up to `max_turn_escape_rad` either way) after which the
    body fits: a robot turned askew in a doorway, its corners against the jambs, turns
    back into line with the gap before it can move."""
    if not _usable(grid, np.array([start.x, start.y])):
        return None
    step = config.yaw_step_rad
    for delta in np.arange(step, config.max_turn_escape_rad + 1e-9, step):
        for sign in (1.0, -1.0):
            yaw = _wrap(start.yaw + sign * float(delta))
            if pose_free(grid, start.x, start.y, yaw):
                return SE2Pose(start.x, start.y, yaw)
    return None


def _escape(
    grid: FloorGrid,
    start: SE2Pose,
    config: PathConfig,
    *,
    require_turn: bool = False,
    sideways: bool = False,
) -> SE2Pose | None:
    """The nearest pose straight back or ahead along the heading (or, with `sideways`,
    across it too) where the body fits (and, with `require_turn`, can turn all the way
    round), reached through clear space. Sideways, for a start where the body does not
    fit: a robot left between furniture ahead and a box it had just flipped behind it (in
    the loop) had neither way along its heading; the bases (Spot's, the sim's) drive
    sideways.

    Only the space the robot moves into is tested: the region it stands in now is free.
    """
    foot = grid.footprint
    u = np.array([math.cos(start.yaw), math.sin(start.yaw)])
    left = np.array([-u[1], u[0]])
    center = np.array([start.x, start.y])
    step = grid.cell_size_m
    for distance in np.arange(step, config.escape_max_m + 1e-9, step):
        d = float(distance)
        # backwards first (skills face what they acted on), then ahead, then either side;
        # the space entered: a rectangle (along the heading x across it) beyond the body
        moves = [
            (u, -1.0, foot.length_m, (d, foot.width_m)),
            (u, 1.0, foot.length_m, (d, foot.width_m)),
        ]
        if sideways:  # its ends stand within the margin of what it is wedged between
            along_m = max(foot.length_m - 2.0 * foot.margin_m, step)
            moves += [
                (left, 1.0, foot.width_m, (along_m, d)),
                (left, -1.0, foot.width_m, (along_m, d)),
            ]
        for axis, sign, body_m, entered_m in moves:
            target = center + sign * d * axis
            x, y = float(target[0]), float(target[1])
            entered = center + sign * (body_m + d) / 2.0 * axis
            swept = np.array([[entered[0], entered[1], start.yaw]])
            if not rectangles_free(grid, swept, *entered_m)[0]:
                continue
            if not (_usable(grid, target) and pose_free(grid, x, y, start.yaw)):
                continue
            if require_turn and grid.clearance_at([target])[0] < foot.turn_radius_m:
                continue
            return SE2Pose(x, y, start.yaw)
    return None
