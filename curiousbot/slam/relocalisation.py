"""Relocalisation: align a keyframe to the point map of older keyframes (Open3D ICP).

After a stretch of odometry-only frames (turning blind in front of an obstacle nearer than
the depth camera's minimum range) the estimate carries the odometry's heading error, and
keyframe-to-keyframe loop closure can only remove it once the robot looks again at a place
from nearly the same viewpoint: RGB-D odometry associates pixels by projection, which fails
beyond a few tens of degrees. Geometry does not depend on the viewpoint: point-to-plane
ICP of the new keyframe's points against the fused points of the keyframes from before
the stretch finds the correction as soon as the robot sees any part of the room it saw
before, from wherever.

A result is kept only if most of the keyframe's points land on the map, tightly, and two
more ICP runs started a few degrees to either side of the first guess converge to the same
pose (a wide basin: a wall or a floor alone lets ICP slide and the restarts scatter).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import open3d as o3d
from numpy.typing import NDArray

from curiousbot.slam import se3
from curiousbot.slam.config import RelocalisationConfig
from curiousbot.slam.registration import PreparedFrame

_registration = o3d.pipelines.registration


def camera_points(frame: PreparedFrame, voxel_m: float, stride: int = 2) -> NDArray[np.float64]:
    """The frame's depth as 3D points in its camera axes, one per `voxel_m` voxel."""
    depth = frame.depth_m[::stride, ::stride].astype(np.float64)
    k = frame.k_matrix
    h, w = depth.shape
    u, v = np.meshgrid(np.arange(w) * stride, np.arange(h) * stride)
    valid = depth > 0
    z = depth[valid]
    points = np.stack(
        [(u[valid] - k[0, 2]) / k[0, 0] * z, (v[valid] - k[1, 2]) / k[1, 1] * z, z], axis=1
    )
    return voxel_downsample(points, voxel_m)[0]


def voxel_downsample(
    points: NDArray[np.float64], voxel_m: float
) -> tuple[NDArray[np.float64], NDArray[np.intp]]:
    """One point per occupied voxel (the first one met) and the indices of those kept."""
    if len(points) == 0:
        return points.reshape(0, 3), np.zeros(0, dtype=np.intp)
    keys = np.floor(points / voxel_m).astype(np.int64)
    keys -= keys.min(axis=0)
    span = keys.max(axis=0) + 1
    flat = (keys[:, 0] * span[1] + keys[:, 1]) * span[2] + keys[:, 2]
    _, first = np.unique(flat, return_index=True)
    return points[first], first


@dataclass(frozen=True)
class PointMap:
    """Fused world points of some keyframes, with normals, and which keyframe gave each."""

    cloud: o3d.geometry.PointCloud
    owner: NDArray[np.intp]  # keyframe index (the caller's) of each point
    size: int


def build_map(
    clouds: list[tuple[int, NDArray[np.float64], NDArray[np.float64]]],
    config: RelocalisationConfig,
) -> PointMap | None:
    """Fuse (owner, world_T_camera, camera points) into one voxelised map with normals."""
    if not clouds:
        return None
    world = [points @ pose[:3, :3].T + pose[:3, 3] for _, pose, points in clouds]
    owners = [np.full(len(points), owner, dtype=np.intp) for owner, _, points in clouds]
    points, kept = voxel_downsample(np.concatenate(world), config.voxel_m)
    if len(points) < config.min_points:
        return None
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    cloud.estimate_normals(
        o3d.geometry.KDTreeSearchParamHybrid(radius=4.0 * config.voxel_m, max_nn=20)
    )
    return PointMap(cloud, np.concatenate(owners)[kept], len(points))


@dataclass(frozen=True)
class RelocalisationResult:
    """The corrected `world_T_camera`, the map keyframe that supports it most, and grades."""

    world_T_camera: NDArray[np.float64]
    anchor: int  # the caller's keyframe index owning most matched map points
    fitness: float
    inlier_rmse_m: float
    reliable: bool
    reason: str = ""


def _icp(
    source: o3d.geometry.PointCloud,
    point_map: PointMap,
    init: NDArray[np.float64],
    config: RelocalisationConfig,
) -> Any:
    """Coarse-to-fine point-to-plane ICP (correspondence distances shrink)."""
    estimation = _registration.TransformationEstimationPointToPlane()
    result = None
    pose = init
    for distance in config.max_correspondence_m:
        result = _registration.registration_icp(
            source,
            point_map.cloud,
            distance,
            pose,
            estimation,
            _registration.ICPConvergenceCriteria(max_iteration=config.iterations),
        )
        pose = np.asarray(result.transformation)
    assert result is not None
    return result


def constraint_ratio(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    centre: NDArray[np.float64],
    planar: bool,
) -> float:
    """How well matched points pin the pose: min/max eigenvalue of the point-to-plane Hessian.

    Rows are the residual's derivatives for motions about `centre` (the camera), rotations
    scaled by the points' median distance so all are in metres. With `planar`, only x, y and
    yaw count: the floor, seen in every view, pins none of them, and a single wall leaves
    the slide along it free (ratio near 0).
    """
    if len(points) < 10:
        return 0.0
    lever = points - centre
    scale = float(np.median(np.linalg.norm(lever, axis=1))) or 1.0
    if planar:
        yaw = lever[:, 0] * normals[:, 1] - lever[:, 1] * normals[:, 0]  # n . (z x lever)
        jacobian = np.column_stack([normals[:, 0], normals[:, 1], yaw / scale])
    else:
        jacobian = np.hstack([np.cross(lever, normals) / scale, normals])
    eigenvalues = np.linalg.eigvalsh(jacobian.T @ jacobian)
    return float(max(eigenvalues[0], 0.0) / max(eigenvalues[-1], 1e-12))


def _yawed(world_T_camera: NDArray[np.float64], angle_rad: float) -> NDArray[np.float64]:
    """The pose turned about the vertical axis through its own camera centre."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    turn = np.eye(4)
    turn[:2, :2] = [[c, -s], [s, c]]
    out = np.array(world_T_camera)
    out[:3, :3] = turn[:3, :3] @ out[:3, :3]
    return out


def relocalise(
    points: NDArray[np.float64],
    point_map: PointMap,
    init_world_T_camera: NDArray[np.float64],
    config: RelocalisationConfig,
    planar: bool = True,
) -> RelocalisationResult:
    """Align camera-frame `points` to the map from `init`; grade as the module says.

    `planar`: the motion is x, y, yaw only (see planar.py); the degeneracy test then looks
    at those three directions.
    """
    init = np.asarray(init_world_T_camera, dtype=np.float64)

    def rejected(reason: str, fitness: float = 0.0, rmse: float = math.inf) -> RelocalisationResult:
        return RelocalisationResult(init, -1, fitness, rmse, False, reason)

    if len(points) < config.min_points:
        return rejected(f"{len(points)} points (< {config.min_points})")
    source = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    result = _icp(source, point_map, init, config)
    pose = se3.orthonormalize(np.asarray(result.transformation))
    fitness, rmse = float(result.fitness), float(result.inlier_rmse)
    if fitness < config.min_fitness:
        return rejected(f"fitness {fitness:.2f} (min {config.min_fitness:.2f})", fitness, rmse)
    if rmse > config.max_inlier_rmse_m:
        return rejected(f"inlier rmse {100 * rmse:.1f} cm too large", fitness, rmse)
    matches = np.asarray(result.correspondence_set)
    world = points[matches[:, 0]] @ pose[:3, :3].T + pose[:3, 3]
    normals = np.asarray(point_map.cloud.normals)[matches[:, 1]]
    ratio = constraint_ratio(world, normals, pose[:3, 3], planar)
    if ratio < config.min_constraint_ratio:
        return rejected(
            f"degenerate match (constraint ratio {ratio:.3f} < {config.min_constraint_ratio})",
            fitness,
            rmse,
        )
    correction = se3.relative(init, pose)
    if (
        se3.translation_m(correction) > config.max_correction_m
        or se3.rotation_rad(correction) > config.max_correction_rad
    ):
        return rejected(
            f"corrects {100 * se3.translation_m(correction):.1f} cm / "
            f"{math.degrees(se3.rotation_rad(correction)):.1f} deg",
            fitness,
            rmse,
        )
    for side in (-1.0, 1.0):
        restart = _icp(source, point_map, _yawed(init, side * config.verify_offset_rad), config)
        difference = se3.relative(pose, np.asarray(restart.transformation))
        if (
            se3.translation_m(difference) > config.verify_tolerance_m
            or se3.rotation_rad(difference) > config.verify_tolerance_rad
        ):
            return rejected("restarts do not converge to the same pose", fitness, rmse)
    anchor = int(np.bincount(point_map.owner[matches[:, 1]]).argmax())
    return RelocalisationResult(pose, anchor, fitness, rmse, True)
