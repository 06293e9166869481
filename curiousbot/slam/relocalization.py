"""Relocalization: align a keyframe to the point map of older keyframes (Open3D ICP).

After a stretch of odometry-only frames (turning blind in front of an obstacle nearer than
the depth camera's minimum range) the estimate carries the odometry's heading error, and
keyframe-to-keyframe loop closure can only remove it once the robot looks again at a place
from nearly the same viewpoint: RGB-D odometry associates pixels by projection, which fails
beyond a few tens of degrees. Geometry does not depend on the viewpoint: point-to-plane
ICP of the new keyframe's points against the fused points of the keyframes from before
the stretch finds the correction as soon as the robot sees any part of the room it saw
before, from wherever.

A result is kept only if enough of the keyframe's points land on the map, tightly, the
matched points pin every motion direction (their point-to-plane Hessian is well
conditioned), and four more ICP runs converge to the same pose: started a few degrees to
either side of the first guess, and a few centimetres both ways along the least
constrained direction (a corridor-like view lets ICP slide along it: a restart there stays
where it started).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import open3d as o3d
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from curiousbot.geometry import project, unproject, voxel_first_points
from curiousbot.slam import planar as planar_motion
from curiousbot.slam import se3
from curiousbot.slam.config import RelocalizationConfig
from curiousbot.slam.registration import PreparedFrame

_registration = o3d.pipelines.registration


def camera_points(
    frame: PreparedFrame, voxel_m: float, max_depth_m: float, stride: int = 2
) -> NDArray[np.float64]:
    """The frame's depth up to `max_depth_m` as camera-axes points, one per `voxel_m` voxel."""
    depth = frame.depth_m[::stride, ::stride].astype(np.float64)
    depth = np.where(depth <= max_depth_m, depth, 0.0)
    h, w = depth.shape
    u, v = np.meshgrid(np.arange(w) * stride, np.arange(h) * stride)
    valid = depth > 0
    z = depth[valid]
    x, y = unproject(frame.pinhole, u[valid], v[valid], z)
    return voxel_first_points(np.stack([x, y, z], axis=1), voxel_m)[0]


@dataclass(frozen=True)
class PointMap:
    """Fused world points of some keyframes, with normals, and which keyframe gave each."""

    cloud: o3d.geometry.PointCloud
    points: NDArray[np.float64]  # the cloud's points (N x 3, world)
    owner: NDArray[np.intp]  # keyframe index (the caller's) of each point
    size: int

    def seen_fraction(
        self,
        frame: PreparedFrame,
        world_T_camera: NDArray[np.float64],
        n_frame_points: int,
        tolerance_m: float,
        max_depth_m: float,
    ) -> float:
        """Map points the frame sees at their place, per frame point (cheap: no ICP).

        A map point counts when it is at most `max_depth_m` ahead (as the frame's own
        points are) and projects onto a pixel whose depth is within `tolerance_m` of its
        own: it is on a surface this view shows, not behind it. Tells whether ICP can find
        anything before paying for it.
        """
        camera = (self.points - world_T_camera[:3, 3]) @ world_T_camera[:3, :3]
        z = camera[:, 2]
        ahead = (z > 0.05) & (z <= max_depth_m)
        camera, z = camera[ahead], z[ahead]
        u_px, v_px = project(frame.pinhole, camera[:, 0], camera[:, 1], z)
        u, v = np.rint(u_px).astype(np.intp), np.rint(v_px).astype(np.intp)
        h, w = frame.depth_m.shape
        inside = (u >= 0) & (u < w) & (v >= 0) & (v < h)
        depth = frame.depth_m[v[inside], u[inside]]
        seen = (depth > 0) & (np.abs(depth - z[inside]) < tolerance_m)
        return float(np.count_nonzero(seen)) / max(n_frame_points, 1)

    def near(self, center: NDArray[np.float64], radius_m: float) -> PointMap:
        """The part of the map within `radius_m` of a point (what one view can match).

        ICP builds a KD-tree of its target on every call: cropping first keeps a
        relocalization attempt at the cost of one room, however large the map grew.
        """
        index = np.flatnonzero(np.linalg.norm(self.points - center, axis=1) <= radius_m)
        cloud = self.cloud.select_by_index(index)
        return PointMap(cloud, self.points[index], self.owner[index], len(index))


def build_map(
    clouds: list[tuple[int, NDArray[np.float64], NDArray[np.float64]]],
    config: RelocalizationConfig,
) -> PointMap | None:
    """Fuse (owner, world_T_camera, camera points) into one voxelized map with normals.

    Give the clouds oldest first: a voxel seen by several keyframes goes to the newest
    one (voxel_first_points keeps the first point met, so they are fused newest first),
    which anchors a relocalization on the keyframe nearest in time, not on the oldest.
    """
    if not clouds:
        return None
    clouds = clouds[::-1]
    world = [points @ pose[:3, :3].T + pose[:3, 3] for _, pose, points in clouds]
    owners = [np.full(len(points), owner, dtype=np.intp) for owner, _, points in clouds]
    points, kept = voxel_first_points(np.concatenate(world), config.voxel_m)
    if len(points) < config.min_points:
        return None
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    cloud.estimate_normals(
        o3d.geometry.KDTreeSearchParamHybrid(radius=4.0 * config.voxel_m, max_nn=20)
    )
    return PointMap(cloud, points, np.concatenate(owners)[kept], len(points))


@dataclass(frozen=True)
class RelocalizationResult:
    """The corrected `world_T_camera`, the map keyframe that supports it most, and grades."""

    world_T_camera: NDArray[np.float64]
    anchor: int  # the caller's keyframe index owning most matched map points
    fitness: float
    inlier_rmse_m: float
    reliable: bool
    reason: str = ""
    # 6x6 point-to-plane Hessian of the matched points (rotation first, camera axes, about
    # the camera center: the pose-graph edge information); zeros when not reliable
    information: NDArray[np.float64] = field(default_factory=lambda: np.zeros((6, 6)))


def _icp(
    source: o3d.geometry.PointCloud,
    point_map: PointMap,
    init: NDArray[np.float64],
    config: RelocalizationConfig,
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


def point_to_plane_hessian(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    center: NDArray[np.float64],
    planar: bool,
) -> tuple[NDArray[np.float64], float]:
    """J^T J of matched points for motions about `center` (the camera), and the lever scale.

    Rotations are scaled by the points' median distance (the returned scale) so that all
    directions are in metres. With `planar`, the parameters are x, y and yaw only.
    """
    lever = points - center
    scale = float(np.median(np.linalg.norm(lever, axis=1))) if len(points) else 1.0
    scale = scale or 1.0
    if planar:
        yaw = lever[:, 0] * normals[:, 1] - lever[:, 1] * normals[:, 0]  # n . (z x lever)
        jacobian = np.column_stack([normals[:, 0], normals[:, 1], yaw / scale])
    else:
        jacobian = np.hstack([np.cross(lever, normals) / scale, normals])
    return jacobian.T @ jacobian, scale


def constraint_ratio(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    center: NDArray[np.float64],
    planar: bool,
) -> float:
    """How well matched points pin the pose: min/max eigenvalue of the point-to-plane Hessian.

    With `planar`, only x, y and yaw count: the floor, seen in every view, pins none of
    them, and a single wall leaves the slide along it free (ratio near 0).
    """
    if len(points) < 10:
        return 0.0
    eigenvalues = np.linalg.eigvalsh(point_to_plane_hessian(points, normals, center, planar)[0])
    return float(max(eigenvalues[0], 0.0) / max(eigenvalues[-1], 1e-12))


def _moved(
    world_T_camera: NDArray[np.float64], direction: NDArray[np.float64], scale: float
) -> NDArray[np.float64]:
    """The pose moved by a Hessian-parameter step about its own camera center."""
    if len(direction) == 3:  # planar: x, y, yaw * scale
        rotation = Rotation.from_rotvec([0.0, 0.0, direction[2] / scale]).as_matrix()
        translation = np.array([direction[0], direction[1], 0.0])
    else:  # rotation * scale, translation
        rotation = Rotation.from_rotvec(direction[:3] / scale).as_matrix()
        translation = direction[3:]
    out = np.array(world_T_camera)
    out[:3, :3] = rotation @ out[:3, :3]
    out[:3, 3] += translation
    return out


def relocalize(
    points: NDArray[np.float64],
    point_map: PointMap,
    init_world_T_camera: NDArray[np.float64],
    config: RelocalizationConfig,
    world_T_camera_odom: NDArray[np.float64] | None = None,
) -> RelocalizationResult:
    """Align camera-frame `points` to the map from `init`; grade as the module says.

    With `world_T_camera_odom` the motion is planar (see planar.py): every ICP pose is
    projected onto the odometry's height, roll and pitch before it is compared or
    returned. The degeneracy test always looks at x, y and yaw, the directions a room
    lets a match slide in (the floor pins the others in every view, and a 6-DoF ratio
    would rate a good match by its weakest of six directions).
    """
    init = np.asarray(init_world_T_camera, dtype=np.float64)

    def rejected(reason: str, fitness: float = 0.0, rmse: float = math.inf) -> RelocalizationResult:
        return RelocalizationResult(init, -1, fitness, rmse, False, reason)

    def settle(start: NDArray[np.float64]) -> tuple[NDArray[np.float64], Any]:
        result = _icp(source, local, start, config)
        pose = se3.orthonormalize(np.asarray(result.transformation))
        if world_T_camera_odom is not None:
            pose = planar_motion.project_pose(pose, world_T_camera_odom)
        return pose, result

    if len(points) < config.min_points:
        return rejected(f"{len(points)} points (< {config.min_points})")
    # every map point a source point could reach: the farthest source point (off-axis
    # points lie beyond their depth) plus the largest move ICP and the restarts may make
    reach = float(np.linalg.norm(points, axis=1).max()) + config.max_correction_m
    reach += max(config.max_correspondence_m) + config.verify_offset_m
    local = point_map.near(init[:3, 3], reach)
    if local.size < config.min_points:
        return rejected(f"{local.size} map points near the camera (< {config.min_points})")
    source = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    pose, result = settle(init)
    fitness, rmse = float(result.fitness), float(result.inlier_rmse)
    matches = np.asarray(result.correspondence_set).reshape(-1, 2)
    if fitness < config.min_matched_point_fraction:
        minimum = config.min_matched_point_fraction
        return rejected(f"fitness {fitness:.2f} (min {minimum:.2f})", fitness, rmse)
    if len(matches) < 10:  # possible only with min_matched_point_fraction near 0
        return rejected(f"{len(matches)} matches", fitness, rmse)
    if rmse > config.max_inlier_rmse_m:
        return rejected(f"inlier rmse {100 * rmse:.1f} cm too large", fitness, rmse)
    # ICP's correspondences belong to its own (unprojected) result
    icp_pose = np.asarray(result.transformation)
    world = points[matches[:, 0]] @ icp_pose[:3, :3].T + icp_pose[:3, 3]
    normals = np.asarray(local.cloud.normals)[matches[:, 1]]
    # x, y, yaw only, also in 6-DoF mode (on stairs the restarts and the edge information
    # still cover height, roll and pitch)
    ratio = constraint_ratio(world, normals, icp_pose[:3, 3], planar=True)
    if ratio < config.min_constraint_ratio:
        return rejected(
            f"degenerate match (constraint ratio {ratio:.3f} < {config.min_constraint_ratio})",
            fitness,
            rmse,
        )
    correction = se3.relative(init, pose)
    if se3.exceeds(correction, config.max_correction_m, config.max_correction_rad):
        return rejected(f"corrects {se3.describe(correction)}", fitness, rmse)
    # restarts: turned to either side, and pushed both ways along the least constrained
    # direction (where a match that can slide would stay put)
    planar = world_T_camera_odom is not None
    hessian, scale = point_to_plane_hessian(world, normals, icp_pose[:3, 3], planar)
    weakest = np.linalg.eigh(hessian)[1][:, 0]
    turn = np.array([0.0, 0.0, config.verify_offset_rad])  # yaw step at unit lever scale
    restarts = [_moved(init, side * turn, 1.0) for side in (-1, 1)]
    restarts += [_moved(init, side * config.verify_offset_m * weakest, scale) for side in (-1, 1)]
    for start in restarts:
        difference = se3.relative(pose, settle(start)[0])
        if se3.exceeds(difference, config.verify_tolerance_m, config.verify_tolerance_rad):
            return rejected("restarts do not converge to the same pose", fitness, rmse)
    anchor = int(np.bincount(local.owner[matches[:, 1]]).argmax())
    information = _edge_information(world, normals, icp_pose)
    return RelocalizationResult(pose, anchor, fitness, rmse, True, information=information)


def _edge_information(
    world: NDArray[np.float64], normals: NDArray[np.float64], world_T_camera: NDArray[np.float64]
) -> NDArray[np.float64]:
    """J^T J of the matched points in camera axes, rotation first (Open3D's edge order).

    Perturbations act on the keyframe's points in its own camera axes, as for the
    registration edges (registration_hessian), so the pose graph weighs directions the
    match pins strongly and leaves weak ones weak.
    """
    rotation = world_T_camera[:3, :3]
    points = (world - world_T_camera[:3, 3]) @ rotation  # back into camera axes
    normals_camera = normals @ rotation
    jacobian = np.hstack([np.cross(points, normals_camera), normals_camera])
    return jacobian.T @ jacobian
