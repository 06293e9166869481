"""Refine a handle's geometry from near depth frames, around where the graph puts it.

A node's points gather every frame that saw the object, most of them from afar, where
depth noise grows with the square of the distance (about 3 cm at 2.5 m on a D455) and
each frame carries its own pose error: the bar's few points scatter by centimetres
along the normal, too much for fingers that must close around a 16 mm bar 27 mm in
front of a door. The frames the skill takes from near see the bar and the panel around
it together: fitting both from the same frames keeps the bar's offset from the panel to
a few millimetres whatever the pose error.

`points_near` back-projects the pixels of a frame that fall within a ball around a
point (world frame); `refine_handle` fits the local front plane and the bar from them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from curiousbot.robots.base import Frame
from curiousbot.skills.handle_geometry import (
    FrontPlane,
    HandleEstimate,
    estimate_handle,
    fit_front_plane,
)


def points_near(
    frame: Frame,
    world_T_camera: NDArray[np.float64],
    center_world: NDArray[np.float64],
    radius_m: float,
    *,
    min_depth_m: float = 0.05,
) -> NDArray[np.float64]:
    """World points of the valid depth pixels within `radius_m` of `center_world`.

    Only the image window the ball projects to is back-projected (OpenCV camera axes:
    x right, y down, z forward). Empty when the ball is behind the camera or off-image.
    """
    intrinsics = frame.intrinsics
    camera_T_world = np.linalg.inv(np.asarray(world_T_camera, dtype=np.float64))
    center_cam = camera_T_world[:3, :3] @ np.asarray(center_world, dtype=np.float64)
    center_cam += camera_T_world[:3, 3]
    z = float(center_cam[2])
    if z <= min_depth_m:
        return np.zeros((0, 3))
    u = intrinsics.fx * center_cam[0] / z + intrinsics.cx
    v = intrinsics.fy * center_cam[1] / z + intrinsics.cy
    near_z = max(z - radius_m, min_depth_m)
    half_u = intrinsics.fx * radius_m / near_z
    half_v = intrinsics.fy * radius_m / near_z
    u0, u1 = int(max(0, np.floor(u - half_u))), int(min(intrinsics.width, np.ceil(u + half_u)))
    v0, v1 = int(max(0, np.floor(v - half_v))), int(min(intrinsics.height, np.ceil(v + half_v)))
    if u0 >= u1 or v0 >= v1:
        return np.zeros((0, 3))
    depth = np.asarray(frame.depth_m[v0:v1, u0:u1], dtype=np.float64)
    vv, uu = np.mgrid[v0:v1, u0:u1]
    valid = np.isfinite(depth) & (depth > min_depth_m)
    d = depth[valid]
    x = (uu[valid] - intrinsics.cx) / intrinsics.fx * d
    y = (vv[valid] - intrinsics.cy) / intrinsics.fy * d
    camera_points = np.column_stack([x, y, d])
    pose = np.asarray(world_T_camera, dtype=np.float64)
    world = camera_points @ pose[:3, :3].T + pose[:3, 3]
    keep = np.linalg.norm(world - center_world, axis=1) <= radius_m
    return world[keep]


def refine_handle(
    views: Sequence[tuple[Frame, NDArray[np.float64]]],
    prior_plane: FrontPlane,
    prior_handle: HandleEstimate,
    *,
    radius_m: float = 0.3,
    plane_band_m: float = 0.05,
    bar_window_m: float = 0.07,
    bar_half_thickness_m: float = 0.008,
    front_percentile: float = 75.0,
    min_points: int = 30,
) -> tuple[FrontPlane, HandleEstimate] | None:
    """The local front plane and the bar, from near frames (`(frame, world_T_camera)`).

    The plane is fit to the points within `plane_band_m` of the prior plane (the panel
    around the handle); the bar to the points standing proud of the new plane within
    `bar_window_m` of the prior bar (across it; along it, its half length more). None when
    the frames do not show enough of either; the caller keeps the prior then.
    """
    center = np.asarray(prior_handle.center, dtype=np.float64)
    clouds = [points_near(frame, pose, center, radius_m) for frame, pose in views]
    points = np.concatenate([c for c in clouds if len(c)] or [np.zeros((0, 3))])
    if len(points) < min_points:
        return None
    offsets = prior_plane.offsets_m(points)
    panel = points[np.abs(offsets) <= plane_band_m]
    plane = fit_front_plane(
        panel,
        (prior_plane.point + prior_plane.normal)[:2],
        min_points=min_points,
        inlier_m=0.01,
    )
    if plane is None or float(plane.normal @ prior_plane.normal) < np.cos(np.radians(20.0)):
        return None
    # Candidates for the bar: proud of the plane, within a window around the prior bar.
    axis = prior_handle.axis
    across = np.cross(plane.normal, axis)
    relative = points - center
    along_m = relative @ axis
    across_m = relative @ across
    half_length = 0.5 * max(prior_handle.length_m, 0.04)
    in_window = (np.abs(along_m) <= half_length + bar_window_m) & (np.abs(across_m) <= bar_window_m)
    bar = points[in_window]
    handle = estimate_handle(
        bar,
        plane,
        bar_half_thickness_m=bar_half_thickness_m,
        front_percentile=front_percentile,
        proud_only=True,
    )
    if handle is None:
        return None
    return plane, handle


def find_handle(
    views: Sequence[tuple[Frame, NDArray[np.float64]]],
    prior_plane: FrontPlane,
    along_m: tuple[float, float],
    height_m: tuple[float, float],
    *,
    inset_m: float = 0.01,
    plane_band_m: float = 0.05,
    min_points: int = 20,
    bar_half_thickness_m: float = 0.008,
) -> tuple[FrontPlane, HandleEstimate] | None:
    """A bar standing proud of a panel, from near frames alone: the panel spans `along_m`
    (along the plane's tangent, from its point) and `height_m` (z); the points within it
    that stand 12 mm to 15 cm proud of the refit plane are the bar. None if too few."""
    middle = 0.5 * (along_m[0] + along_m[1])
    center = prior_plane.point + middle * prior_plane.tangent
    center = np.array([center[0], center[1], 0.5 * (height_m[0] + height_m[1])])
    radius = 0.5 * float(np.hypot(along_m[1] - along_m[0], height_m[1] - height_m[0])) + 0.05
    clouds = [points_near(frame, pose, center, radius) for frame, pose in views]
    points = np.concatenate([c for c in clouds if len(c)] or [np.zeros((0, 3))])
    if len(points) < min_points:
        return None
    panel = points[np.abs(prior_plane.offsets_m(points)) <= plane_band_m]
    plane = fit_front_plane(
        panel, (prior_plane.point + prior_plane.normal)[:2], min_points=min_points, inlier_m=0.01
    )
    if plane is None or float(plane.normal @ prior_plane.normal) < np.cos(np.radians(20.0)):
        return None
    along = prior_plane.along_m(points)  # the extent is given along the prior's axis
    within = (
        (along >= along_m[0] + inset_m)
        & (along <= along_m[1] - inset_m)
        & (points[:, 2] >= height_m[0] + inset_m)
        & (points[:, 2] <= height_m[1] - inset_m)
    )
    handle = estimate_handle(
        points[within],
        plane,
        bar_half_thickness_m=bar_half_thickness_m,
        front_percentile=75.0,
        min_points=min_points,
        proud_only=True,
    )
    return None if handle is None else (plane, handle)
