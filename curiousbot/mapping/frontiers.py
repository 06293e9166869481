"""Frontier exploration on the floor grid: frontiers, coverage, the next viewpoint.

Frontiers. A frontier cell is a `FREE` cell next to an `UNEXPLORED` one (8-neighbors) on
the reachable floor; frontier cells are clustered (8-connected) and clusters smaller than
`min_cluster_cells` dropped.

Coverage. The reachable floor is every cell within `radius_m` (half the body's width plus
the margin) of a cell the robot's center could reach if unexplored floor were free
(blocked cells, the room's outside and the grid's edge kept out by the footprint), less
the outside. Its covered part
is what the map has seen there, free or blocked; coverage is the covered fraction. It
rises as unexplored floor is seen, and reaches 1 when nothing reachable is unexplored.

Next viewpoint. For each cluster a few target cells are taken (the medians of equal
chunks along the cluster's longer extent); candidate base poses are the reachable cells
on a lattice of `view_lattice_m` within `view_distance_m` of a target, facing it (or
turned `view_yaw_offsets_rad` off it: the target stays in view, and a smaller turn may
fit where the full one does not), where the footprint fits; the
`max_candidates_per_target` cheapest to reach are kept. Each candidate's information
gain is the unexplored floor area its camera would see: rays over `view_fov_rad` from
the camera (`camera_forward_m` ahead of the base) stop at the first blocked cell and
count the unexplored area they cross from `min_range_m` to `view_range_m` (each sample
weighs range x angle step x range step). `strategy="gain"` (default) takes the candidate
with the largest gain * exp(-path cost / `cost_scale_m`) (González-Baños and Latombe's
next-best-view utility); `strategy="nearest"` the cheapest candidate whose gain reaches
`min_gain_m2`. Stops where the body cannot turn all the way round (the loop looks around
at each stop) count `cramped_factor` of their gain (`nearest`: come after the roomy
ones), and one that cannot turn `look_turn_rad` either way (the loop's look-around) is
not a candidate while any other is. None when the coverage reaches `coverage_target` or
no frontier has a useful reachable viewpoint. The best `max_plan_checks` candidates are
tried with the path planner in order, and the first it reaches (turning to face the
frontier included) wins.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field
from scipy import ndimage

from curiousbot.mapping.floor_grid import FloorCell, FloorGrid
from curiousbot.mapping.path_search import PathConfig, cost_to_go, first_plannable, poses_free
from curiousbot.mapping.viewpoints import fitting
from curiousbot.robots.base import SE2Pose


class FrontierConfig(BaseModel):
    """Frontier clustering, viewpoint sampling and the stopping rule."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    min_cluster_cells: int = Field(5, ge=1)
    cells_per_target: int = Field(25, ge=1)  # one target cell per this many frontier cells
    max_targets_per_cluster: int = Field(4, ge=1)
    view_distance_m: tuple[float, float] = (1.0, 2.5)  # base center to the target cell
    view_lattice_m: float = Field(0.2, gt=0.0)  # spacing of candidate base positions
    view_yaw_offsets_rad: tuple[float, ...] = (0.0, -0.35, 0.35)  # off facing the target
    view_fov_rad: float = Field(math.radians(80.0), gt=0.0, le=2 * math.pi)
    view_rays: int = Field(16, ge=2)
    view_step_m: float = Field(0.06, gt=0.0)  # along each ray (thinner than any wall)
    max_candidates_per_target: int = Field(60, ge=1)  # the cheapest to reach
    view_range_m: float = Field(2.5, gt=0.0)  # beyond, grazing rays rarely clear a column
    min_range_m: float = Field(0.4, ge=0.0)
    camera_forward_m: float = Field(0.57, ge=0.0)  # camera ahead of the base center
    strategy: Literal["gain", "nearest"] = "gain"
    cost_scale_m: float = Field(3.0, gt=0.0)
    min_gain_m2: float = Field(0.1, ge=0.0)
    coverage_target: float = Field(0.95, gt=0.0, le=1.0)
    avoid_radius_m: float = Field(0.4, ge=0.0)  # near a pose to avoid (it looked already)
    avoid_angle_rad: float = Field(0.6, ge=0.0)  # ... and facing within this of its yaw
    max_plan_checks: int = Field(8, ge=1)  # best candidates tried with the path planner
    # A stop where the body cannot turn all the way round counts this share of its gain:
    # the loop looks around there (turning in place), and a robot left where it cannot
    # turn makes every later route and skill harder.
    cramped_factor: float = Field(0.25, ge=0.0, le=1.0)
    # ... and must leave room to turn this far either way (the loop's look-around at a
    # stop, `ExplorationConfig.viewpoint_step_rad`; a doorway stop whose look-around
    # turned the body into the jambs left it wedged there), unless no stop does.
    look_turn_rad: float = Field(0.5, ge=0.0, le=math.pi)


@dataclass(frozen=True)
class Frontier:
    """One cluster of frontier cells (N x 2 indices) and its centroid (world xy, m)."""

    cells: NDArray[np.int64]
    centroid_xy: tuple[float, float]

    @property
    def size(self) -> int:
        return len(self.cells)


@dataclass(frozen=True)
class Coverage:
    """Covered and reachable floor area (m^2) and their ratio."""

    covered_m2: float
    reachable_m2: float

    @property
    def fraction(self) -> float:
        return 1.0 if self.reachable_m2 <= 0 else self.covered_m2 / self.reachable_m2


@dataclass(frozen=True)
class Viewpoint:
    """The chosen pose, the unexplored area (m^2) it should see and its path cost (m)."""

    pose: SE2Pose
    gain_m2: float
    cost_m: float
    frontier: Frontier


def reachable_floor(grid: FloorGrid, robot_xy: tuple[float, float]) -> NDArray[np.bool_]:
    """Cells the footprint can cover if unexplored floor were free (see the docstring)."""
    radius = grid.footprint.radius_m
    usable = grid.optimistic_clearance() >= radius
    labels, _ = ndimage.label(usable, structure=np.ones((3, 3), dtype=bool))
    cell = grid.cell_of(robot_xy)[0]
    if not grid.on_grid(cell[None, :])[0]:
        return np.zeros(grid.shape, dtype=bool)
    label = labels[cell[0], cell[1]]
    if label == 0:  # the robot stands in a tight spot: take the nearest usable cell
        window = grid.disc(robot_xy[0], robot_xy[1], 1.0) & usable
        near = np.argwhere(window)
        if len(near) == 0:
            return np.zeros(grid.shape, dtype=bool)
        distance = np.hypot(*(grid.center_of(near) - np.asarray(robot_xy)).T)
        i, j = near[int(np.argmin(distance))]
        label = labels[i, j]
    centers = labels == label
    distance_m = ndimage.distance_transform_edt(~centers) * grid.cell_size_m
    result: NDArray[np.bool_] = (distance_m <= radius) & (grid.state != FloorCell.OUTSIDE)
    return result


def coverage(grid: FloorGrid, robot_xy: tuple[float, float]) -> Coverage:
    """Covered fraction of the reachable floor (see the module docstring)."""
    floor = reachable_floor(grid, robot_xy)
    seen = (grid.state == FloorCell.FREE) | (grid.state == FloorCell.BLOCKED)
    return Coverage(grid.area_m2(floor & seen), grid.area_m2(floor))


def find_frontiers(
    grid: FloorGrid,
    floor: NDArray[np.bool_] | None = None,
    config: FrontierConfig | None = None,
) -> list[Frontier]:
    """Clusters of free cells next to unexplored ones, on `floor` (all cells if None),
    largest first."""
    config = config or FrontierConfig()
    unexplored = grid.state == FloorCell.UNEXPLORED
    near = ndimage.binary_dilation(unexplored, structure=np.ones((3, 3), dtype=bool))
    cells = (grid.state == FloorCell.FREE) & near
    if floor is not None:
        cells &= floor
    labels, count = ndimage.label(cells, structure=np.ones((3, 3), dtype=bool))
    frontiers = []
    for index in range(1, count + 1):
        members = np.argwhere(labels == index)
        if len(members) < config.min_cluster_cells:
            continue
        centroid = grid.center_of(members).mean(axis=0)
        frontiers.append(Frontier(members, (float(centroid[0]), float(centroid[1]))))
    frontiers.sort(key=lambda f: -f.size)
    return frontiers


def _fresh(
    poses: NDArray[np.float64], avoided: NDArray[np.float64], config: FrontierConfig
) -> NDArray[np.bool_]:
    """Which poses (N x 3) are not near an avoided pose facing about the same way."""
    if len(avoided) == 0:
        return np.ones(len(poses), dtype=bool)
    gap = np.hypot(poses[:, None, 0] - avoided[None, :, 0], poses[:, None, 1] - avoided[None, :, 1])
    turn = np.abs((poses[:, None, 2] - avoided[None, :, 2] + np.pi) % (2 * np.pi) - np.pi)
    same = (gap <= config.avoid_radius_m) & (turn <= config.avoid_angle_rad)
    result: NDArray[np.bool_] = ~np.any(same, axis=1)
    return result


def _lattice_sites(grid: FloorGrid, costs: NDArray, step_m: float) -> NDArray[np.float64]:
    """Centers (N x 2) of reachable cells on a lattice of about `step_m`."""
    stride = max(1, round(step_m / grid.cell_size_m))
    reachable = np.isfinite(costs)
    lattice = np.zeros(grid.shape, dtype=bool)
    lattice[stride // 2 :: stride, stride // 2 :: stride] = True
    return grid.center_of(np.argwhere(reachable & lattice))


def _targets(grid: FloorGrid, frontier: Frontier, config: FrontierConfig) -> NDArray[np.float64]:
    """World xy of a few target cells along the cluster (medians of equal chunks)."""
    centers = grid.center_of(frontier.cells)
    count = min(config.max_targets_per_cluster, max(1, frontier.size // config.cells_per_target))
    spread = centers.max(axis=0) - centers.min(axis=0)
    order = np.argsort(centers[:, int(np.argmax(spread))], kind="stable")
    chunks = np.array_split(order, count)
    return np.array([centers[chunk[len(chunk) // 2]] for chunk in chunks])


def view_gain(grid: FloorGrid, poses: NDArray[np.float64], config: FrontierConfig) -> NDArray:
    """Unexplored floor area (m^2) each pose's camera would see (see the docstring)."""
    if len(poses) == 0:
        return np.zeros(0)
    step = config.view_step_m
    ranges = np.arange(step / 2, config.view_range_m, step)
    angles = np.linspace(-config.view_fov_rad / 2, config.view_fov_rad / 2, config.view_rays)
    d_angle = config.view_fov_rad / max(1, config.view_rays - 1)
    yaw = poses[:, 2][:, None] + angles[None, :]  # M x R
    cam_x = poses[:, 0] + config.camera_forward_m * np.cos(poses[:, 2])
    cam_y = poses[:, 1] + config.camera_forward_m * np.sin(poses[:, 2])
    xs = cam_x[:, None, None] + np.cos(yaw)[:, :, None] * ranges[None, None, :]
    ys = cam_y[:, None, None] + np.sin(yaw)[:, :, None] * ranges[None, None, :]
    state = grid.lookup(grid.state, np.stack([xs.ravel(), ys.ravel()], axis=1), FloorCell.OUTSIDE)
    state = state.reshape(xs.shape)
    stops = (state == FloorCell.BLOCKED) | (state == FloorCell.OUTSIDE)
    visible = np.cumsum(stops, axis=2) == 0
    area = np.where(ranges >= config.min_range_m, ranges * d_angle * step, 0.0)  # per sample
    gain = ((state == FloorCell.UNEXPLORED) & visible) * area[None, None, :]
    result: NDArray = gain.sum(axis=(1, 2))
    return result


def _look_turns_free(
    grid: FloorGrid, poses: NDArray[np.float64], turn_rad: float, step_rad: float = 0.08
) -> NDArray[np.bool_]:
    """Whether the body at each pose (N x 3) can turn `turn_rad` either way in place."""
    if turn_rad <= 0 or len(poses) == 0:
        return np.ones(len(poses), dtype=bool)
    offsets = np.linspace(-turn_rad, turn_rad, 2 * math.ceil(turn_rad / step_rad) + 1)
    swept = np.repeat(poses, len(offsets), axis=0)
    swept[:, 2] += np.tile(offsets, len(poses))
    free = poses_free(grid, swept).reshape(len(poses), -1)
    result: NDArray[np.bool_] = np.all(free, axis=1)
    return result


def next_viewpoint(
    grid: FloorGrid,
    robot: SE2Pose,
    config: FrontierConfig | None = None,
    path_config: PathConfig | None = None,
    *,
    avoid: Sequence[SE2Pose] = (),
) -> Viewpoint | None:
    """Where to look next (see the module docstring); None when the room is covered or no
    frontier has a useful reachable viewpoint. `avoid` are poses that looked already (or
    could not be reached): candidates within `avoid_radius_m` of one and facing within
    `avoid_angle_rad` of its yaw are skipped."""
    config = config or FrontierConfig()
    robot_xy = (robot.x, robot.y)
    floor = reachable_floor(grid, robot_xy)
    seen = (grid.state == FloorCell.FREE) | (grid.state == FloorCell.BLOCKED)
    if grid.area_m2(floor & seen) >= config.coverage_target * grid.area_m2(floor):
        return None
    frontiers = find_frontiers(grid, floor, config)
    if not frontiers:
        return None
    costs = cost_to_go(grid, robot_xy, path_config or PathConfig())
    sites = _lattice_sites(grid, costs, config.view_lattice_m)
    avoided = np.array([[p.x, p.y, p.yaw] for p in avoid], dtype=np.float64).reshape(-1, 3)
    low, high = config.view_distance_m
    candidates, owners = [], []
    for index, frontier in enumerate(frontiers):
        for target in _targets(grid, frontier, config):
            offset = target[None, :] - sites
            distance = np.hypot(offset[:, 0], offset[:, 1])
            near = (distance >= low) & (distance <= high)
            if not np.any(near):
                continue
            bearing = np.arctan2(offset[near, 1], offset[near, 0])
            turns = np.asarray(config.view_yaw_offsets_rad, dtype=np.float64)
            yaw = (bearing[:, None] + turns[None, :]).ravel()
            poses = np.column_stack([np.repeat(sites[near], len(turns), axis=0), yaw])
            poses = poses[fitting(grid, poses, costs) & _fresh(poses, avoided, config)]
            if len(poses) > config.max_candidates_per_target:
                cells = grid.cell_of(poses[:, :2])
                cheap = np.argsort(costs[cells[:, 0], cells[:, 1]], kind="stable")
                poses = poses[cheap[: config.max_candidates_per_target]]
            candidates.append(poses)
            owners.extend([index] * len(poses))
    if not owners:
        return None
    poses = np.concatenate(candidates)
    gains = view_gain(grid, poses, config)
    cells = grid.cell_of(poses[:, :2])
    cost = costs[cells[:, 0], cells[:, 1]]
    useful = gains >= config.min_gain_m2
    if not np.any(useful):
        return None
    roomy = grid.clearance_at(poses[:, :2]) >= grid.footprint.turn_radius_m
    lookable = roomy.copy()
    check = ~roomy & useful
    lookable[check] = _look_turns_free(grid, poses[check], config.look_turn_rad)
    if np.any(useful & lookable):  # else, a doorway into unseen space: the cramped ones
        useful &= lookable
    room = np.where(roomy, 1.0, config.cramped_factor)
    if config.strategy == "gain":
        utility = gains * room * np.exp(-cost / config.cost_scale_m)
        order = np.argsort(-utility, kind="stable")
    else:
        order = np.lexsort((cost, ~roomy))
    order = order[useful[order]]
    goals = [SE2Pose(*(float(v) for v in poses[index])) for index in order]
    found = first_plannable(grid, robot, goals, path_config, config.max_plan_checks)
    if found is None:
        return None
    best = int(order[found[0]])
    return Viewpoint(
        goals[found[0]], float(gains[best]), float(cost[best]), frontiers[owners[best]]
    )
