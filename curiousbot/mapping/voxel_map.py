"""The 4-label voxel map: a fixed grid over the workspace, updated by depth testing.

Only voxels inside the camera frustum, cut at the farthest valid depth, change; the
kernels visit the grid's voxels in the frustum's bounding box (clipped to the grid) and
skip whole blocks off the image or beyond the cut. The cost of an update therefore grows
with the grid's voxels *in view*, not with the map's total size; a grid larger than the
room still costs more per frame, because its frustum is no longer clipped at the room's
walls and ceiling height and the occluded space behind the walls is labeled too (figures
in docs/mapping.md).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.geometry import finite_pose, unproject
from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.mapping.depth_labeling import (
    IndexBox,
    depth_test_numba,
    depth_test_numpy,
    fill_dropouts,
)
from curiousbot.mapping.errors import VoxelMapError
from curiousbot.mapping.grid import VoxelGrid
from curiousbot.mapping.labels import VoxelLabel
from curiousbot.mapping.obstruction import (
    ObstructionConfig,
    ObstructionResult,
    apply_result,
    score_node,
)
from curiousbot.robots.base import CameraIntrinsics

log = logging.getLogger(__name__)

Vector3 = tuple[float, float, float]


class VoxelMapConfig(BaseModel):
    """Grid, room and depth-test settings. Defaults: the 3 x 4 x 2 m room at 2 cm."""

    model_config = ConfigDict(extra="forbid")

    voxel_size_m: float = Field(0.02, gt=0.0)
    workspace_min_m: Vector3 = (0.0, 0.0, 0.0)
    workspace_max_m: Vector3 = (3.0, 4.0, 2.0)
    room_min_m: Vector3 | None = None  # voxels outside the room box are OUTSIDE; None: grid
    room_max_m: Vector3 | None = None
    max_depth_m: float = Field(6.0, gt=0.0)  # depth beyond this is treated as invalid
    surface_band_m: float | None = Field(None, ge=0.0)  # None: one voxel
    # How far behind a measured surface voxels may be called unknown (None: as far as the
    # frustum reaches). A limit leaves far-occluded space unexplored, so the room behind a
    # partition wall stays open to frontier exploration (docs/mapping.md); 1 m still holds
    # what hides inside, behind or under furniture. It saves no time.
    unknown_depth_m: float | None = Field(1.0, gt=0.0)
    fill_dropouts: bool = True  # isolated invalid pixels take their neighbors' nearest depth
    backend: Literal["numba", "numpy"] = "numba"
    obstruction: ObstructionConfig = Field(default_factory=ObstructionConfig)


def _room_box(config: VoxelMapConfig) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """The room box (min and max corner; a missing corner is the workspace's), or None."""
    if config.room_min_m is None and config.room_max_m is None:
        return None
    room_min, room_max = config.room_min_m, config.room_max_m
    lo = np.asarray(config.workspace_min_m if room_min is None else room_min, dtype=np.float64)
    hi = np.asarray(config.workspace_max_m if room_max is None else room_max, dtype=np.float64)
    if not np.all(hi > lo):  # NaN included
        raise VoxelMapError(f"room box must have max > min on every axis, got {lo}..{hi}")
    return lo, hi


def check_voxel_map_config(config: VoxelMapConfig) -> None:
    """Raise `VoxelMapError` for what `VoxelMap(config)` would refuse (the workspace box and
    its voxel count, the room box), without allocating the grid: for configuration files,
    whose errors should name the field before anything is built."""
    VoxelGrid.from_bounds(config.workspace_min_m, config.workspace_max_m, config.voxel_size_m)
    _room_box(config)


@dataclass(frozen=True)
class IntegrationResult:
    """What one depth image changed: the index box tested (None: nothing in view)."""

    box: IndexBox | None
    valid_pixels: int


class VoxelMap:
    """Labels (uint8 `VoxelLabel`) of every voxel of a fixed grid, in world coordinates."""

    def __init__(self, config: VoxelMapConfig | None = None) -> None:
        self.config = config if config is not None else VoxelMapConfig()
        cfg = self.config
        self.grid = VoxelGrid.from_bounds(
            cfg.workspace_min_m, cfg.workspace_max_m, cfg.voxel_size_m
        )
        self.labels: NDArray[np.uint8] = np.zeros(self.grid.shape, dtype=np.uint8)
        self._band_m = cfg.voxel_size_m if cfg.surface_band_m is None else cfg.surface_band_m
        self._last_box: IndexBox | None = None
        self._mark_outside(_room_box(cfg))

    def _mark_outside(self, room: tuple[NDArray[np.float64], NDArray[np.float64]] | None) -> None:
        if room is None:
            return
        lo, hi = room
        inside = np.ones(self.grid.shape, dtype=bool)
        size, origin = self.grid.voxel_size_m, self.grid.origin
        for axis in range(3):
            centers = origin[axis] + (np.arange(self.grid.shape[axis]) + 0.5) * size
            keep = (centers >= lo[axis]) & (centers <= hi[axis])
            shape = [1, 1, 1]
            shape[axis] = -1
            inside &= keep.reshape(shape)
        self.labels[~inside] = VoxelLabel.OUTSIDE

    # -- update --------------------------------------------------------------------------
    def frustum_box(
        self, depth_m: NDArray[np.float32], intrinsics: CameraIntrinsics, world_T_camera: ArrayLike
    ) -> tuple[IndexBox | None, int]:
        """Index box of the frustum cut at the farthest valid depth, and the valid pixel count."""
        far, count = self._far_cut(depth_m)
        if far is None:
            return None, 0
        w, h = intrinsics.width, intrinsics.height
        us = np.array([-0.5, w - 0.5, -0.5, w - 0.5])
        vs = np.array([-0.5, -0.5, h - 0.5, h - 0.5])
        far_z = np.full(4, far)
        corners_camera = np.vstack(
            [np.zeros(3), np.stack([*unproject(intrinsics.pinhole, us, vs, far_z), far_z], axis=1)]
        )
        pose = np.asarray(world_T_camera, dtype=np.float64)
        corners_world = corners_camera @ pose[:3, :3].T + pose[:3, 3]
        pad = self.grid.voxel_size_m
        box = self.grid.index_box(corners_world.min(axis=0) - pad, corners_world.max(axis=0) + pad)
        return box, count

    def _far_cut(self, depth_m: NDArray[np.float32]) -> tuple[float | None, int]:
        """The frustum's far cut (farthest valid depth plus one band, metres; None: no valid
        depth) and the valid pixel count. No voxel beyond the cut changes."""
        with np.errstate(invalid="ignore"):
            valid = (depth_m > 0) & (depth_m <= self.config.max_depth_m)
        count = int(np.count_nonzero(valid))
        if count == 0:
            return None, 0
        return float(depth_m[valid].max()) + self._band_m, count

    def integrate(
        self,
        depth_m: NDArray[np.float32],
        intrinsics: CameraIntrinsics,
        world_T_camera: ArrayLike,
    ) -> IntegrationResult:
        """Depth-test the frustum's voxels against one depth image (metres, 0 = invalid).

        NaN, inf, negative and zero depths are invalid and leave their voxels unchanged.
        """
        depth = np.asarray(depth_m, dtype=np.float32)
        if depth.shape != (intrinsics.height, intrinsics.width):
            raise VoxelMapError(
                f"depth image is {depth.shape}, "
                f"intrinsics say {intrinsics.height}x{intrinsics.width}"
            )
        pose = finite_pose(world_T_camera, "world_T_camera", VoxelMapError)
        box, count = self.frustum_box(depth, intrinsics, pose)
        far, _ = self._far_cut(depth)
        self._last_box = box
        if box is None:
            log.debug("no valid depth in view; voxel map unchanged")
            return IntegrationResult(None, count)
        if self.config.fill_dropouts:
            depth = fill_dropouts(depth, self.config.max_depth_m)
        cfg_unknown = self.config.unknown_depth_m
        camera_T_world = np.linalg.inv(pose).astype(np.float64)
        kernel = depth_test_numba if self.config.backend == "numba" else depth_test_numpy
        kernel(
            self.labels,
            self.grid.origin,
            self.grid.voxel_size_m,
            box,
            camera_T_world,
            intrinsics.pinhole,
            depth,
            self.config.max_depth_m,
            self._band_m,
            math.inf if cfg_unknown is None else max(cfg_unknown, self._band_m),
            math.inf if far is None else far,
        )
        return IntegrationResult(box, count)

    # -- queries -------------------------------------------------------------------------
    def count(self, label: VoxelLabel) -> int:
        return int(np.count_nonzero(self.labels == label))

    def volume_m3(self, label: VoxelLabel) -> float:
        return self.count(label) * self.grid.voxel_volume_m3

    def labels_at(self, points_world: ArrayLike) -> NDArray[np.uint8]:
        """Label at each point; points off the grid read OUTSIDE."""
        index = self.grid.index_of(points_world)
        inside = self.grid.contains(index)
        out = np.full(len(index), VoxelLabel.OUTSIDE, dtype=np.uint8)
        good = index[inside]
        out[inside] = self.labels[good[:, 0], good[:, 1], good[:, 2]]
        return out

    def box_touched(self, lo_m: ArrayLike, hi_m: ArrayLike, pad_m: float = 1.0) -> bool:
        """Whether the last update's index box intersects the box [lo - pad, hi + pad]."""
        if self._last_box is None:
            return False
        box = self.grid.index_box(np.asarray(lo_m) - pad_m, np.asarray(hi_m) + pad_m)
        if box is None:
            return False
        (a0, a1), (b0, b1) = self._last_box, box
        return all(a0[d] < b1[d] and b0[d] < a1[d] for d in range(3))

    # -- obstruction ---------------------------------------------------------------------
    def score(
        self, graph: ObjectGraph, node_id: NodeId, camera_position_world: ArrayLike
    ) -> ObstructionResult:
        """Score one node without changing it."""
        return score_node(
            graph.node(node_id),
            self.labels,
            self.grid,
            np.asarray(camera_position_world, dtype=np.float64),
            self.config.obstruction,
        )

    def update_obstructions(
        self,
        graph: ObjectGraph,
        camera_position_world: ArrayLike,
        node_ids: Iterable[NodeId] | None = None,
        only_in_view: bool = True,
    ) -> dict[NodeId, ObstructionResult]:
        """Recompute obstruction fields of the given nodes (all non-root nodes by default).

        With `only_in_view`, nodes whose regions cannot have changed in the last update
        (far from its frustum box) are skipped and keep their values.
        """
        camera = np.asarray(camera_position_world, dtype=np.float64).reshape(3)
        ids = [n.id for n in graph.non_root_nodes()] if node_ids is None else list(node_ids)
        reach = max(
            [
                self.config.obstruction.behind_depth_m,
                self.config.obstruction.under_depth_m,
                *self.config.obstruction.behind_depth_by_label_m.values(),
            ]
        )
        results: dict[NodeId, ObstructionResult] = {}
        for node_id in ids:
            if node_id not in graph or node_id == graph.root_id:
                continue
            node = graph.node(node_id)
            if node.bounds_min is None or node.bounds_max is None:
                continue
            if only_in_view and not self.box_touched(node.bounds_min, node.bounds_max, reach):
                continue
            result = score_node(node, self.labels, self.grid, camera, self.config.obstruction)
            apply_result(node, result)
            results[node_id] = result
        return results
