"""Obstruction scoring: does a node hide a large `unknown` region (paper, Sec. III-B)?

Three regions are tested per node, chosen by its label (`regions_by_label`):

- `inside`: the node's axis-aligned box shrunk by `inside_margin_m` (a closed cabinet or
  box seen from several sides);
- `behind`: as seen from the camera, a box that starts at the node's near face and reaches
  `behind_depth_m` (or the label's override) away from the camera along the horizontal
  viewing direction, as wide and as tall as the node (a chair, a closed door: only the
  front face is seen, the interior lies "behind" it);
- `under`: the node's footprint from its top surface down by `under_depth_m` (a table, a
  cloth lying over something).

A region passes when its unknown volume and its unknown fraction (of the voxels inside the
room) both reach the thresholds; the node is an obstruction when one region passes, and
stores that region's (else the largest region's) volume and fraction. Exploring the region
turns its voxels free, which clears the obstruction.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.graph.node import ObjectNode
from curiousbot.mapping.grid import VoxelGrid
from curiousbot.mapping.labels import VoxelLabel

Region = Literal["inside", "behind", "under"]

_DEFAULT_REGIONS: dict[str, tuple[Region, ...]] = {
    "cabinet": ("inside", "behind"),
    "drawer_unit": ("inside", "behind"),
    "drawer": ("inside", "behind"),  # a closed drawer shows its front only
    "door": ("behind",),
    "box": ("inside", "under"),
    "cloth": ("under",),
    "table": ("under",),
    "chair": ("behind", "under"),
    "large_box": ("behind",),
    "handle": (),
    "blanket": (),
    "sofa": (),  # furniture the robot does not act on
    "shelf": (),
}


class ObstructionConfig(BaseModel):
    """Thresholds and regions of the obstruction test (our values; the paper gives none)."""

    model_config = ConfigDict(extra="forbid")

    min_unknown_volume_m3: float = Field(0.01, ge=0.0)
    min_unknown_fraction: float = Field(0.25, ge=0.0, le=1.0)
    inside_margin_m: float = Field(0.03, ge=0.0)
    behind_depth_m: float = Field(0.45, gt=0.0)
    behind_depth_by_label_m: dict[str, float] = Field(
        default_factory=lambda: {"chair": 0.9, "large_box": 0.9}
    )
    under_depth_m: float = Field(1.0, gt=0.0)
    under_top_margin_m: float = Field(0.04, ge=0.0)
    regions_by_label: dict[str, tuple[Region, ...]] = Field(
        default_factory=lambda: dict(_DEFAULT_REGIONS)
    )
    default_regions: tuple[Region, ...] = ("inside",)


@dataclass(frozen=True)
class ObstructionResult:
    """The largest unknown region a node hides."""

    obstruction: bool
    score: float  # unknown fraction of that region, 0..1
    unknown_volume_m3: float
    region: str  # which region ("" when none was tested)


def _count_box(
    labels: NDArray[np.uint8], grid: VoxelGrid, lo_m: NDArray[np.float64], hi_m: NDArray[np.float64]
) -> tuple[int, int]:
    box = grid.index_box(lo_m, hi_m)
    if box is None:
        return 0, 0
    (i0, j0, k0), (i1, j1, k1) = box
    block = labels[i0:i1, j0:j1, k0:k1]
    unknown = int(np.count_nonzero(block == VoxelLabel.UNKNOWN))
    inside_room = int(block.size - np.count_nonzero(block == VoxelLabel.OUTSIDE))
    return unknown, inside_room


def _count_behind(
    labels: NDArray[np.uint8],
    grid: VoxelGrid,
    node_min: NDArray[np.float64],
    node_max: NDArray[np.float64],
    camera_position_world: NDArray[np.float64],
    depth_m: float,
) -> tuple[int, int]:
    center = 0.5 * (node_min + node_max)
    view = center[:2] - camera_position_world[:2]
    norm = float(np.linalg.norm(view))
    if norm < 1e-6:
        return 0, 0
    forward = view / norm
    side = np.array([-forward[1], forward[0]])
    corners = np.array(
        [
            [node_min[0], node_min[1]],
            [node_min[0], node_max[1]],
            [node_max[0], node_min[1]],
            [node_max[0], node_max[1]],
        ]
    )
    along = (corners - center[:2]) @ forward
    across = (corners - center[:2]) @ side
    near, far = float(along.min()), float(along.min()) + depth_m
    half_width = float(np.abs(across).max())
    # Axis-aligned bounds of the oriented region, then an exact mask per voxel column.
    region_corners = np.array(
        [center[:2] + a * forward + s * half_width * side for a in (near, far) for s in (-1, 1)]
    )
    box = grid.index_box(
        np.array([*region_corners.min(axis=0), node_min[2]]),
        np.array([*region_corners.max(axis=0), node_max[2]]),
    )
    if box is None:
        return 0, 0
    (i0, j0, k0), (i1, j1, k1) = box
    size = grid.voxel_size_m
    xs = grid.origin_m[0] + (np.arange(i0, i1) + 0.5) * size
    ys = grid.origin_m[1] + (np.arange(j0, j1) + 0.5) * size
    dx = xs[:, None] - center[0]
    dy = ys[None, :] - center[1]
    a = dx * forward[0] + dy * forward[1]
    s = dx * side[0] + dy * side[1]
    columns = (a >= near) & (a <= far) & (np.abs(s) <= half_width)
    if not columns.any():
        return 0, 0
    block = labels[i0:i1, j0:j1, k0:k1][columns]
    unknown = int(np.count_nonzero(block == VoxelLabel.UNKNOWN))
    inside_room = int(block.size - np.count_nonzero(block == VoxelLabel.OUTSIDE))
    return unknown, inside_room


def score_node(
    node: ObjectNode,
    labels: NDArray[np.uint8],
    grid: VoxelGrid,
    camera_position_world: NDArray[np.float64],
    config: ObstructionConfig,
) -> ObstructionResult:
    """Score one node against the current labels (does not modify the node)."""
    if not node.has_bounds:
        return ObstructionResult(False, 0.0, 0.0, "")
    assert node.bounds_min is not None and node.bounds_max is not None
    lo, hi = node.bounds_min, node.bounds_max
    regions = config.regions_by_label.get(node.label, config.default_regions)
    best = ObstructionResult(False, 0.0, 0.0, "")
    for region in regions:
        if region == "inside":
            margin = config.inside_margin_m
            unknown, total = _count_box(labels, grid, lo + margin, hi - margin)
        elif region == "behind":
            depth = config.behind_depth_by_label_m.get(node.label, config.behind_depth_m)
            unknown, total = _count_behind(labels, grid, lo, hi, camera_position_world, depth)
        else:  # under
            top = hi[2] - config.under_top_margin_m
            unknown, total = _count_box(
                labels,
                grid,
                np.array([lo[0], lo[1], top - config.under_depth_m]),
                np.array([hi[0], hi[1], top]),
            )
        volume = unknown * grid.voxel_volume_m3
        fraction = unknown / total if total else 0.0
        flag = volume >= config.min_unknown_volume_m3 and fraction >= config.min_unknown_fraction
        if (flag, volume) > (best.obstruction, best.unknown_volume_m3):
            best = ObstructionResult(flag, fraction, volume, region)
    return best


def apply_result(node: ObjectNode, result: ObstructionResult) -> None:
    """Write a result on the node (`obstruction`, `obstruction_score`, `unknown_volume_m3`)."""
    node.obstruction = result.obstruction
    node.obstruction_score = float(result.score)
    node.unknown_volume_m3 = float(result.unknown_volume_m3)
    node.attributes["obstruction_region"] = result.region
