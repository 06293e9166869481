"""The 2D free-space map the base plans on, built from the voxel map and the graph's nodes.

Each floor cell stands over a few voxel columns (a cell is a whole number of voxels wide).
Only voxels whose centers lie in the robot's height band count: from `band_min_m` (what is
lower passes under the legs, and the floor's own surface voxels lie below it) up to the
footprint's height. A column is

- `BLOCKED` when at least `min_unknown_voxels` of its band voxels are `UNKNOWN`: a surface
  was measured there, or the space lies behind one and was never seen free (the voxel map
  does not tell the two apart, so neither is driven through);
- `FREE` when it is not blocked and at least `min_free_m` of its band was seen free (any
  part: far from the camera only the band's lower part is crossed by rays that end on a
  surface, and near it only the upper part; what blocks the robot shows as a surface or a
  shadow behind one, both `UNKNOWN`);
- `OUTSIDE` when every band voxel is `OUTSIDE` (beyond the room box), else `UNEXPLORED`.

A cell is blocked when any of its columns is, outside when all are, free when most of the
rest are free. Node boxes are obstacles on top of that: every non-root node that reaches
into the band (furniture, parts such as an open door, small objects on the floor) blocks
the cells under the convex hull of its points (or its box when it has too few points),
unless it is in `ignore` (the object a push acts on: its cells are freed, voxel surfaces
included) or its label is in `traversable_labels`.

`state` keeps what the map says, except that unexplored cells under the robot's body, where
it stands now or has stood (`visited`), are free: its own body showed them, though the
front camera, pitched down, never sees the floor under and right around it. `traversable`
is what the planner may use: `FREE` cells, the cells under the robot's body now (it stands
there, so they are free whatever rounding and noisy node boxes say) and `UNEXPLORED` cells
within `near_field_m` of the robot (a robot with body cameras would see them).
`clearance_m` is each cell's distance to the nearest non-traversable cell or the grid's
edge, the input of every footprint test (see `footprint.py`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from enum import IntEnum
from typing import Literal

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import BaseModel, ConfigDict, Field
from scipy import ndimage
from scipy.spatial import ConvexHull, QhullError

from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.mapping.errors import VoxelMapError
from curiousbot.mapping.footprint import Footprint
from curiousbot.mapping.labels import VoxelLabel
from curiousbot.mapping.voxel_map import VoxelMap
from curiousbot.robots.base import SE2Pose


class FloorCell(IntEnum):
    """What the floor map knows about one cell."""

    UNEXPLORED = 0  # never seen in the height band
    FREE = 1  # seen free in the height band
    BLOCKED = 2  # a surface, space behind one, or a node's footprint
    OUTSIDE = 3  # beyond the room box


class FloorGridConfig(BaseModel):
    """How voxel columns and node boxes become floor cells."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    cell_size_m: float = Field(0.04, gt=0.0)  # rounded to a whole number of voxels
    band_min_m: float = Field(0.04, ge=0.0)  # lower voxels (floor, a cloth's hem) do not count
    min_unknown_voxels: int = Field(2, ge=1)  # single noisy voxels do not block a column
    min_free_m: float = Field(0.12, gt=0.0)  # seen-free height a free column needs
    node_shape: Literal["hull", "box"] = "hull"
    min_hull_points: int = Field(8, ge=3)  # fewer points: the node's box
    traversable_labels: tuple[str, ...] = ()  # labels never treated as obstacles
    ignore_pad_m: float = Field(0.10, ge=0.0)  # freed around an ignored node's footprint
    near_field_m: float = Field(1.0, ge=0.0)  # unexplored cells this close to the robot: free


@dataclass
class FloorGrid:
    """A 2D grid over the voxel map's floor (world frame; index [ix, iy], x first).

    Cell (i, j) covers [origin + (i, j) * size, origin + (i + 1, j + 1) * size).
    """

    origin_m: tuple[float, float]
    cell_size_m: float
    state: NDArray[np.uint8]  # FloorCell per cell
    traversable: NDArray[np.bool_]
    clearance_m: NDArray[np.float32]
    footprint: Footprint

    # -- construction ----------------------------------------------------------------
    @classmethod
    def build(
        cls,
        voxel_map: VoxelMap,
        graph: ObjectGraph | None = None,
        *,
        footprint: Footprint | None = None,
        config: FloorGridConfig | None = None,
        robot_pose: SE2Pose | None = None,
        ignore: Iterable[NodeId] = (),
        obstacles_xy_r: Iterable[tuple[float, float, float]] = (),
        visited: Iterable[SE2Pose] = (),
    ) -> FloorGrid:
        """The floor map of `voxel_map` and `graph`'s nodes for a robot at `robot_pose`.

        `obstacles_xy_r` adds discs (x, y, radius in metres) the map does not know, such as
        where a motion stopped short. `visited` are poses the robot stood at or drove
        through: the unexplored floor under its body there is free (its own body showed
        it), though its camera never saw it.
        """
        footprint = footprint or Footprint()
        config = config or FloorGridConfig()
        vgrid = voxel_map.grid
        voxel = vgrid.voxel_size_m
        k = max(1, round(config.cell_size_m / voxel))
        state = _column_states(voxel_map, config, footprint.height_m)
        state = _coarsen(state, k)
        grid = cls(
            origin_m=(float(vgrid.origin[0]), float(vgrid.origin[1])),
            cell_size_m=k * voxel,
            state=state,
            traversable=np.zeros(state.shape, dtype=bool),
            clearance_m=np.zeros(state.shape, dtype=np.float32),
            footprint=footprint,
        )
        body = np.zeros(state.shape, dtype=bool)
        for pose in [*visited, *([robot_pose] if robot_pose is not None else [])]:
            body |= grid.rectangle(pose, footprint.length_m, footprint.width_m)
        grid.state[body & (grid.state == FloorCell.UNEXPLORED)] = FloorCell.FREE
        ignored = set(ignore)
        freed = np.zeros(state.shape, dtype=bool)
        if graph is not None:
            for node in graph.non_root_nodes():
                if node.label in config.traversable_labels:
                    continue
                cells = grid._node_cells(node, config, footprint.height_m)
                if cells is None:
                    continue
                if node.id in ignored:
                    freed |= ndimage.binary_dilation(
                        cells, iterations=max(1, round(config.ignore_pad_m / grid.cell_size_m))
                    )
                else:
                    grid.state[cells] = FloorCell.BLOCKED
        for x, y, radius in obstacles_xy_r:
            grid.state[grid.disc(x, y, radius)] = FloorCell.BLOCKED
        traversable = grid.state == FloorCell.FREE
        traversable |= freed & (grid.state != FloorCell.OUTSIDE)
        if graph is not None and ignored:
            # An ignored node frees its own cells only, not another node's.
            for node in graph.non_root_nodes():
                if node.id in ignored or node.label in config.traversable_labels:
                    continue
                cells = grid._node_cells(node, config, footprint.height_m)
                if cells is not None:
                    traversable &= ~cells
        if robot_pose is not None:
            if config.near_field_m > 0:
                near = grid.disc(robot_pose.x, robot_pose.y, config.near_field_m)
                traversable |= near & (grid.state == FloorCell.UNEXPLORED)
            traversable |= grid.rectangle(robot_pose, footprint.length_m, footprint.width_m)
        grid.traversable = traversable
        grid.clearance_m = grid._clearance(traversable)
        return grid

    def _node_cells(
        self, node: ObjectNode, config: FloorGridConfig, top_m: float
    ) -> NDArray[np.bool_] | None:
        """Cells under a node's footprint in the band, or None when it is not in the band."""
        if not node.has_bounds:
            return None
        assert node.bounds_min is not None and node.bounds_max is not None
        if node.bounds_min[2] > top_m:
            return None
        points = node.points
        if len(points):
            points = points[points[:, 2] <= top_m]
        if config.node_shape == "hull" and len(points) >= config.min_hull_points:
            cells = self.hull(points[:, :2])
            if cells is not None:
                return cells
        if len(points):
            low, high = points[:, :2].min(axis=0), points[:, :2].max(axis=0)
        else:
            low, high = node.bounds_min[:2], node.bounds_max[:2]
        return self.box(low, high)

    # -- geometry ----------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.state.shape[0]), int(self.state.shape[1]))

    @property
    def origin(self) -> NDArray[np.float64]:
        return np.asarray(self.origin_m, dtype=np.float64)

    def cell_of(self, xy: ArrayLike) -> NDArray[np.int64]:
        """Cell index (N x 2) of each point; may lie off the grid (see `on_grid`)."""
        points = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        return np.floor((points - self.origin) / self.cell_size_m).astype(np.int64)

    def center_of(self, cells: ArrayLike) -> NDArray[np.float64]:
        """World xy (N x 2) of cell centers."""
        index = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
        return self.origin + (index + 0.5) * self.cell_size_m

    def on_grid(self, cells: NDArray[np.int64]) -> NDArray[np.bool_]:
        shape = np.asarray(self.shape, dtype=np.int64)
        return np.all((cells >= 0) & (cells < shape), axis=1)

    def lookup(self, values: NDArray[np.generic], xy: ArrayLike, off_grid: float) -> NDArray:
        """`values` (a per-cell array) at each point; `off_grid` where a point is off it."""
        cells = self.cell_of(xy)
        inside = self.on_grid(cells)
        out = np.full(len(cells), off_grid, dtype=values.dtype)
        good = cells[inside]
        out[inside] = values[good[:, 0], good[:, 1]]
        return out

    def clearance_at(self, xy: ArrayLike) -> NDArray[np.float32]:
        """Clearance (m) at each point; 0 off the grid."""
        return self.lookup(self.clearance_m, xy, 0.0)

    def _centers_axes(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        nx, ny = self.shape
        xs = self.origin[0] + (np.arange(nx) + 0.5) * self.cell_size_m
        ys = self.origin[1] + (np.arange(ny) + 0.5) * self.cell_size_m
        return xs, ys

    def disc(self, x: float, y: float, radius_m: float) -> NDArray[np.bool_]:
        """Cells whose centers lie within `radius_m` of (x, y)."""
        xs, ys = self._centers_axes()
        return (xs[:, None] - x) ** 2 + (ys[None, :] - y) ** 2 <= radius_m**2

    def box(self, low_xy: ArrayLike, high_xy: ArrayLike) -> NDArray[np.bool_]:
        """Cells that overlap the axis-aligned box [low, high]."""
        low = np.asarray(low_xy, dtype=np.float64)
        high = np.asarray(high_xy, dtype=np.float64)
        xs, ys = self._centers_axes()
        half = self.cell_size_m / 2.0
        in_x = (xs + half > low[0]) & (xs - half < high[0])
        in_y = (ys + half > low[1]) & (ys - half < high[1])
        return in_x[:, None] & in_y[None, :]

    def rectangle(self, pose: SE2Pose, length_m: float, width_m: float) -> NDArray[np.bool_]:
        """Cells whose centers lie in a rectangle centered on `pose`, length along its yaw."""
        xs, ys = self._centers_axes()
        dx, dy = xs[:, None] - pose.x, ys[None, :] - pose.y
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        half = self.cell_size_m / 2.0
        along = np.abs(c * dx + s * dy) <= length_m / 2.0 + half
        across = np.abs(-s * dx + c * dy) <= width_m / 2.0 + half
        return along & across

    def hull(self, points_xy: NDArray[np.floating]) -> NDArray[np.bool_] | None:
        """Cells that overlap the convex hull of the points (None: degenerate hull)."""
        points = np.asarray(points_xy, dtype=np.float64)
        try:
            hull = ConvexHull(points)
        except (QhullError, ValueError):
            return None
        low, high = points.min(axis=0), points.max(axis=0)
        window = self.box(low, high)
        idx = np.argwhere(window)
        centers = self.center_of(idx)
        # Inside (or within half a cell of) every edge: a*x + b*y + c <= tol, |(a, b)| = 1.
        tol = self.cell_size_m / 2.0
        inside = np.all(centers @ hull.equations[:, :2].T + hull.equations[:, 2] <= tol, axis=1)
        cells = np.zeros(self.shape, dtype=bool)
        cells[idx[inside, 0], idx[inside, 1]] = True
        return cells

    def _clearance(self, traversable: NDArray[np.bool_]) -> NDArray[np.float32]:
        """Distance (m) from each cell to the nearest non-traversable cell or the edge."""
        padded = np.pad(traversable, 1, constant_values=False)
        distance = ndimage.distance_transform_edt(padded)[1:-1, 1:-1]
        clearance = distance * self.cell_size_m - self.cell_size_m / 2.0
        return np.maximum(clearance, 0.0).astype(np.float32)

    def optimistic_clearance(self) -> NDArray[np.float32]:
        """Clearance if every unexplored cell were free (blocked, outside and edge count)."""
        open_cells = (self.state == FloorCell.FREE) | (self.state == FloorCell.UNEXPLORED)
        return self._clearance(open_cells | self.traversable)

    def area_m2(self, cells: NDArray[np.bool_]) -> float:
        return float(np.count_nonzero(cells)) * self.cell_size_m**2


def _column_states(voxel_map: VoxelMap, config: FloorGridConfig, top_m: float) -> NDArray[np.uint8]:
    """FloorCell of every voxel column of the map (see the module docstring)."""
    vgrid = voxel_map.grid
    size = vgrid.voxel_size_m
    z = vgrid.origin[2] + (np.arange(vgrid.shape[2]) + 0.5) * size
    band = np.flatnonzero((z >= config.band_min_m - 1e-9) & (z <= top_m + 1e-9))
    if len(band) == 0:
        raise VoxelMapError(
            f"no voxel layer lies in the height band {config.band_min_m}..{top_m} m "
            f"(grid z {vgrid.origin[2]:.2f}..{vgrid.max_m[2]:.2f} m at {size} m)"
        )
    unknown, free, outside = _band_counts(voxel_map.labels, int(band[0]), int(band[-1]) + 1)
    inside = len(band) - outside
    state = np.full(unknown.shape, FloorCell.UNEXPLORED, dtype=np.uint8)
    min_free = min(max(1, round(config.min_free_m / size)), len(band))
    state[(free >= min_free) & (inside > 0)] = FloorCell.FREE
    state[inside == 0] = FloorCell.OUTSIDE
    state[unknown >= config.min_unknown_voxels] = FloorCell.BLOCKED
    return state


_UNKNOWN, _FREE, _OUTSIDE = int(VoxelLabel.UNKNOWN), int(VoxelLabel.FREE), int(VoxelLabel.OUTSIDE)


@numba.njit(cache=True, nogil=True)
def _band_counts(
    labels: NDArray[np.uint8], z0: int, z1: int
) -> tuple[NDArray[np.int32], NDArray[np.int32], NDArray[np.int32]]:
    """Per column: UNKNOWN, FREE and OUTSIDE voxels among layers [z0, z1), in one pass."""
    nx, ny = labels.shape[0], labels.shape[1]
    unknown = np.zeros((nx, ny), dtype=np.int32)
    free = np.zeros((nx, ny), dtype=np.int32)
    outside = np.zeros((nx, ny), dtype=np.int32)
    for i in range(nx):
        for j in range(ny):
            u = f = o = 0
            for k in range(z0, z1):
                label = labels[i, j, k]
                if label == _UNKNOWN:
                    u += 1
                elif label == _FREE:
                    f += 1
                elif label == _OUTSIDE:
                    o += 1
            unknown[i, j], free[i, j], outside[i, j] = u, f, o
    return unknown, free, outside


def _coarsen(columns: NDArray[np.uint8], k: int) -> NDArray[np.uint8]:
    """Cells of k x k columns: blocked if any is, outside if all are, free if most of the
    others are, else unexplored. Partial cells at the far edges take what they cover."""
    if k == 1:
        return columns.copy()
    nx, ny = columns.shape
    cx, cy = -(-nx // k), -(-ny // k)
    padded = np.full((cx * k, cy * k), FloorCell.OUTSIDE, dtype=np.uint8)
    padded[:nx, :ny] = columns
    blocks = padded.reshape(cx, k, cy, k).transpose(0, 2, 1, 3).reshape(cx, cy, k * k)
    blocked = np.any(blocks == FloorCell.BLOCKED, axis=2)
    outside = np.count_nonzero(blocks == FloorCell.OUTSIDE, axis=2)
    free = np.count_nonzero(blocks == FloorCell.FREE, axis=2)
    state = np.full((cx, cy), FloorCell.UNEXPLORED, dtype=np.uint8)
    state[2 * free >= (k * k - outside)] = FloorCell.FREE
    state[outside == k * k] = FloorCell.OUTSIDE
    state[blocked] = FloorCell.BLOCKED
    return state
