"""Masks + depth + camera pose -> per-object world points (voxel-downsampled, outliers cut).

Outliers come mostly from mask boundaries that bleed onto the background: those pixels
sit across a depth jump. We cut them by splitting the mask's depths at gaps (a 1-D
clustering, O(n log n)) and keeping the largest cluster; an Open3D statistical filter gave
the same on our frames at many times the cost.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field
from scipy import ndimage

from curiousbot.geometry import unproject, voxel_downsample
from curiousbot.perception.detection import BoxXYXY
from curiousbot.robots.base import CameraIntrinsics

Points = NDArray[np.float32]


class BackprojectionConfig(BaseModel):
    """How mask pixels become points."""

    model_config = ConfigDict(extra="forbid")

    voxel_size_m: float = Field(0.02, gt=0.0)  # points are kept one per voxel (mean)
    min_depth_m: float = Field(0.1, ge=0.0)
    max_depth_m: float = Field(6.0, gt=0.0)
    erode_px: int = Field(1, ge=0)  # shave mask borders (mixed pixels) before use
    depth_gap_m: float = Field(0.08, gt=0.0)  # a depth jump above this splits the mask
    depth_gap_fraction: float = Field(0.04, ge=0.0)  # ... or above this fraction of depth
    min_cluster_fraction: float = Field(0.15, ge=0.0, le=1.0)  # other clusters kept if bigger
    max_pixel_stride: int = Field(4, ge=1)  # sample ~2 pixels per voxel, at most this stride
    min_points: int = Field(3, ge=1)


def _largest_depth_clusters(
    depth: NDArray[np.float64], config: BackprojectionConfig
) -> NDArray[np.bool_]:
    order = np.argsort(depth, kind="stable")
    sorted_depth = depth[order]
    gaps = np.diff(sorted_depth)
    limit = np.maximum(config.depth_gap_m, config.depth_gap_fraction * sorted_depth[1:])
    cluster = np.concatenate([[0], np.cumsum(gaps > limit)])
    sizes = np.bincount(cluster)
    keep_cluster = (sizes == sizes.max()) | (sizes >= config.min_cluster_fraction * len(depth))
    keep = np.zeros(len(depth), dtype=bool)
    keep[order] = keep_cluster[cluster]
    return keep


def mask_pixels(
    mask: NDArray[np.bool_],
    box_xyxy: BoxXYXY,
    depth_m: NDArray[np.float32],
    intrinsics: CameraIntrinsics,
    config: BackprojectionConfig,
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]:
    """Rows, columns and depths of the usable mask pixels (eroded, valid, sub-sampled)."""
    x0, y0, x1, y1 = box_xyxy
    crop = mask[y0:y1, x0:x1]
    if config.erode_px and min(crop.shape) > 2 * config.erode_px + 2:
        # Thin structures (a cabinet's panel edges, a handle) would vanish: erode only
        # masks that keep most of their pixels.
        eroded = ndimage.binary_erosion(crop, iterations=config.erode_px)
        if np.count_nonzero(eroded) >= 0.5 * np.count_nonzero(crop):
            crop = eroded
    depth = depth_m[y0:y1, x0:x1]
    with np.errstate(invalid="ignore"):
        usable = crop & (depth > config.min_depth_m) & (depth <= config.max_depth_m)
    # Sub-sample so that about two pixels fall on each voxel side at the median depth
    # (estimated on every fourth pixel): fewer points, the same voxels.
    coarse = depth[::4, ::4][usable[::4, ::4]]
    if coarse.size:
        pixel_m = float(np.median(coarse)) / intrinsics.fx
        stride = int(
            np.clip(np.floor(config.voxel_size_m / (2.0 * pixel_m)), 1, config.max_pixel_stride)
        )
        if stride > 1 and np.count_nonzero(usable[::stride, ::stride]) >= config.min_points:
            rows, cols = np.nonzero(usable[::stride, ::stride])
            rows *= stride
            cols *= stride
            return rows + y0, cols + x0, depth[rows, cols].astype(np.float64)
    rows, cols = np.nonzero(usable)
    return rows + y0, cols + x0, depth[rows, cols].astype(np.float64)


def backproject(
    mask: NDArray[np.bool_],
    box_xyxy: BoxXYXY,
    depth_m: NDArray[np.float32],
    intrinsics: CameraIntrinsics,
    world_T_camera: NDArray[np.float64],
    config: BackprojectionConfig,
) -> Points:
    """World points (float32 N x 3, one per voxel) of one mask; empty when too few."""
    rows, cols, z = mask_pixels(mask, box_xyxy, depth_m, intrinsics, config)
    if len(z) < config.min_points:
        return np.zeros((0, 3), dtype=np.float32)
    keep = _largest_depth_clusters(z, config)
    rows, cols, z = rows[keep], cols[keep], z[keep]
    x, y = unproject(intrinsics.pinhole, cols, rows, z)
    camera_points = np.stack([x, y, z], axis=1)
    world = camera_points @ world_T_camera[:3, :3].T + world_T_camera[:3, 3]
    points = voxel_downsample(world, config.voxel_size_m)
    if len(points) < config.min_points:
        return np.zeros((0, 3), dtype=np.float32)
    return points
