"""Geometry of a handle and the panel it sits on, from the graph's points (world frame, z up).

The `open` skill grounds every motion on these estimates (paper, Sec. III-D: PCA of the
handle's points gives its axis, the cabinet's points the front normal):

- `fit_front_plane`: the vertical plane of a door or drawer front; its normal points out,
  towards where the points were seen from.
- `estimate_handle`: the bar's center, axis and how far it stands out of that plane. Only
  points standing proud of the plane count (a mask that spills onto the panel behind
  drags the centroid into the door), and the front of the bar is a high percentile of
  their offsets (depth noise spreads them both ways).
- `estimate_hinge`: which edge of the door the hinge is on (the one far from the handle)
  and where, so the pull can follow the door's arc.
- `hinge_from_track` and `line_from_track`: the same, re-estimated from how the grasped
  handle actually moved (the gripper poses while pulling).

Everything here is plain numpy on arrays; nothing knows a robot or a simulator.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

Vector = NDArray[np.float64]
UP = np.array([0.0, 0.0, 1.0])


def _unit(vector: ArrayLike) -> Vector:
    v = np.asarray(vector, dtype=np.float64)
    norm = float(np.linalg.norm(v))
    if norm < 1e-12:
        raise ValueError("cannot normalise a zero vector")
    return v / norm


def rotation_z(angle_rad: float) -> NDArray[np.float64]:
    """3x3 rotation by `angle_rad` about +z."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotate_about_axis_z(pose: NDArray[np.float64], pivot_xy: ArrayLike, angle_rad: float) -> Vector:
    """A 4x4 pose turned by `angle_rad` about the vertical axis through `pivot_xy`."""
    pivot = np.array([*np.asarray(pivot_xy, dtype=np.float64)[:2], 0.0])
    turn = np.eye(4)
    turn[:3, :3] = rotation_z(angle_rad)
    turn[:3, 3] = pivot - turn[:3, :3] @ pivot
    return turn @ np.asarray(pose, dtype=np.float64)


def turn_about_z(before: NDArray[np.float64], after: NDArray[np.float64]) -> float:
    """The rotation about +z (rad, counter-clockwise positive) taking `before` to `after`.

    Both are 3x3 rotations; the part of the relative rotation about the vertical is taken
    from how the frame's horizontal axes turned (robust to a small tilt).
    """
    relative = np.asarray(after) @ np.asarray(before).T
    return math.atan2(relative[1, 0] - relative[0, 1], relative[0, 0] + relative[1, 1])


@dataclass(frozen=True)
class FrontPlane:
    """A vertical plane: `normal` is horizontal and points out of the front; `point` lies on it."""

    normal: Vector
    point: Vector
    inliers: int = 0

    @property
    def tangent(self) -> Vector:
        """The horizontal in-plane direction (normal turned a quarter left about +z)."""
        return np.cross(UP, self.normal)

    def offsets_m(self, points: ArrayLike) -> Vector:
        """Signed distance of each point in front of the plane (positive out along normal)."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        return (p - self.point) @ self.normal

    def along_m(self, points: ArrayLike) -> Vector:
        """Coordinate of each point along the plane's horizontal tangent (from `point`)."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        return (p - self.point) @ self.tangent


def fit_front_plane(
    points: ArrayLike,
    viewpoint_xy: ArrayLike,
    *,
    min_points: int = 20,
    inlier_m: float = 0.03,
    iterations: int = 3,
) -> FrontPlane | None:
    """The vertical plane through a front's points, normal towards `viewpoint_xy`.

    A 2-D PCA of the points' horizontal coordinates: the direction of least spread is the
    normal. Points farther than `inlier_m` from the plane (a side panel seen at an angle,
    stray mask pixels) are dropped and the fit repeated. None with too few points or when
    the points do not spread along a line (no front to speak of).
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(p) < min_points:
        return None
    keep = np.ones(len(p), dtype=bool)
    normal_xy = center = None
    for _ in range(max(1, iterations)):
        xy = p[keep, :2]
        if len(xy) < min_points:
            return None
        center = np.median(xy, axis=0)
        centered = xy - xy.mean(axis=0)
        values, vectors = np.linalg.eigh(centered.T @ centered / len(xy))
        if values[1] < 1e-8 or values[0] > 0.25 * values[1]:
            return None  # a blob, not a front
        normal_xy = vectors[:, 0]
        offsets = (p[:, :2] - center) @ normal_xy
        keep = np.abs(offsets) <= inlier_m
    assert normal_xy is not None and center is not None
    view = np.asarray(viewpoint_xy, dtype=np.float64)[:2]
    if float(np.dot(view - center, normal_xy)) < 0.0:
        normal_xy = -normal_xy
    z = float(np.median(p[keep, 2])) if keep.any() else float(np.median(p[:, 2]))
    normal = np.array([normal_xy[0], normal_xy[1], 0.0])
    return FrontPlane(_unit(normal), np.array([center[0], center[1], z]), int(keep.sum()))


@dataclass(frozen=True)
class HandleEstimate:
    """A bar handle: where its center is, which way it runs, how far it stands out.

    `center` is the middle of the bar (world, metres); `axis` a unit vector along it in the
    panel's plane (pointing up or, when horizontal, along the plane's tangent);
    `standoff_m` how far the bar's front face stands out of the panel; `elongation` the
    ratio of the spread along the axis to the spread across it (large: the axis is sure).
    """

    center: Vector
    axis: Vector
    length_m: float
    standoff_m: float
    elongation: float
    points: int

    @property
    def vertical(self) -> bool:
        return abs(float(self.axis[2])) >= math.cos(math.radians(45.0))


def estimate_handle(
    points: ArrayLike,
    plane: FrontPlane,
    *,
    bar_half_thickness_m: float = 0.008,
    proud_min_m: float = 0.012,
    proud_max_m: float = 0.15,
    front_percentile: float = 90.0,
    min_points: int = 4,
    proud_only: bool = False,
) -> HandleEstimate | None:
    """The handle's bar from its points and the plane it stands on (see module docstring).

    With too few points standing proud of the plane, all points in front of it stand in
    (sparse views from afar), unless `proud_only`; then the answer is None.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(p) < min_points:
        return None
    offsets = plane.offsets_m(p)
    proud = (offsets >= proud_min_m) & (offsets <= proud_max_m)
    if int(proud.sum()) >= min_points:
        bar = p[proud]
    elif proud_only:
        return None
    else:
        bar = p[offsets <= proud_max_m]
    if len(bar) < min_points:
        return None
    bar_offsets = plane.offsets_m(bar)
    front_m = float(np.percentile(bar_offsets, front_percentile))
    standoff = max(front_m, 2.0 * bar_half_thickness_m)
    # In-plane coordinates: along the tangent (a) and up (z).
    tangent = plane.tangent
    a = plane.along_m(bar)
    z = bar[:, 2]
    plane_xy = np.column_stack([a, z])
    mid = np.median(plane_xy, axis=0)
    centered = plane_xy - plane_xy.mean(axis=0)
    values, vectors = np.linalg.eigh(centered.T @ centered / len(bar))
    major = vectors[:, 1]
    spread = np.sqrt(np.maximum(values, 1e-10))
    elongation = float(spread[1] / spread[0])
    axis = major[0] * tangent + major[1] * UP
    if axis[2] < -1e-9 or (abs(axis[2]) <= 1e-9 and major[0] < 0):
        axis = -axis
    along_axis = centered @ major
    length = float(np.percentile(along_axis, 97) - np.percentile(along_axis, 3))
    depth = standoff - bar_half_thickness_m
    center = plane.point + mid[0] * tangent + depth * plane.normal
    center[2] = mid[1]
    return HandleEstimate(
        center=center,
        axis=_unit(axis),
        length_m=length,
        standoff_m=standoff,
        elongation=elongation,
        points=len(bar),
    )


@dataclass(frozen=True)
class HingeEstimate:
    """A vertical hinge: its position (x, y), the handle's radius about it, and which way
    the door opens (`sign` of the turn about +z that swings the handle out)."""

    hinge_xy: Vector
    radius_m: float
    sign: float

    def handle_at(self, handle_xy: ArrayLike, angle_rad: float) -> Vector:
        """Where a handle now at `handle_xy` is after the door turns `angle_rad` further."""
        h = np.asarray(handle_xy, dtype=np.float64)[:2]
        return self.hinge_xy + rotation_z(self.sign * angle_rad)[:2, :2] @ (h - self.hinge_xy)


def opening_sign(hinge_xy: ArrayLike, handle_xy: ArrayLike, normal: ArrayLike) -> float:
    """+1 when turning the handle counter-clockwise about the hinge moves it out along
    `normal` (the way a door opens towards the viewer), else -1."""
    r = np.asarray(handle_xy, dtype=np.float64)[:2] - np.asarray(hinge_xy, dtype=np.float64)[:2]
    tangent_ccw = np.array([-r[1], r[0]])
    return 1.0 if float(tangent_ccw @ np.asarray(normal, dtype=np.float64)[:2]) >= 0.0 else -1.0


def estimate_hinge(
    panel_points: ArrayLike | None,
    handle: HandleEstimate,
    plane: FrontPlane,
    *,
    edge_percentile: float = 2.0,
    min_points: int = 20,
    hinge_depth_m: float = 0.01,
    default_radius_m: float = 0.5,
    edge_inset_m: float = 0.0,
) -> HingeEstimate:
    """The hinge of a door: on the panel edge farther from the handle.

    The edges are robust extremes (percentiles) of the panel's points along the plane's
    tangent; the hinge axis lies `hinge_depth_m` behind the front face. Without usable
    panel points the hinge is put `default_radius_m` from the handle, on the side away
    from the panel's center if known, else to the tangent's negative side.
    """
    handle_along = float(plane.along_m(handle.center)[0])
    p = None if panel_points is None else np.asarray(panel_points, dtype=np.float64).reshape(-1, 3)
    hinge_along: float
    if p is not None and len(p) >= min_points:
        along = plane.along_m(p)
        low = float(np.percentile(along, edge_percentile))
        high = float(np.percentile(along, 100.0 - edge_percentile))
        if handle_along - low >= high - handle_along:
            hinge_along = low + edge_inset_m
        else:
            hinge_along = high - edge_inset_m
        if abs(hinge_along - handle_along) < 0.05:  # the panel seen in part: no far edge
            direction = -1.0 if hinge_along < handle_along else 1.0
            hinge_along = handle_along + direction * default_radius_m
    else:
        hinge_along = handle_along - default_radius_m
    hinge = plane.point + hinge_along * plane.tangent - hinge_depth_m * plane.normal
    hinge_xy = hinge[:2]
    radius = float(np.linalg.norm(handle.center[:2] - hinge_xy))
    return HingeEstimate(hinge_xy, radius, opening_sign(hinge_xy, handle.center, plane.normal))


def hinge_from_track(
    start: NDArray[np.float64],
    poses: Sequence[NDArray[np.float64]],
    *,
    min_turn_rad: float = 0.08,
) -> Vector | None:
    """The vertical axis the grasped handle turned about, from gripper poses (4x4, world).

    A point rigidly held turns about a fixed hinge c: p_i - c = R_i (p_0 - c), with R_i the
    gripper's own turn about +z since `start`. That is linear in c:
    (I - R_i) c = p_i - R_i p_0; every pose that turned at least `min_turn_rad` adds two
    rows, solved by least squares. None while the turn is too small to say.
    """
    rows, rhs = [], []
    p0 = np.asarray(start, dtype=np.float64)[:2, 3]
    for pose in poses:
        turn = turn_about_z(start[:3, :3], pose[:3, :3])
        if abs(turn) < min_turn_rad:
            continue
        rotation = rotation_z(turn)[:2, :2]
        rows.append(np.eye(2) - rotation)
        rhs.append(np.asarray(pose, dtype=np.float64)[:2, 3] - rotation @ p0)
    if not rows:
        return None
    a = np.vstack(rows)
    b = np.concatenate(rhs)
    solution, *_ = np.linalg.lstsq(a, b, rcond=None)
    return np.asarray(solution, dtype=np.float64)


def line_from_track(
    start_xyz: ArrayLike, positions: Sequence[ArrayLike], *, min_travel_m: float = 0.03
) -> Vector | None:
    """The horizontal direction a grasped handle slid along (unit, world), or None while it
    has moved less than `min_travel_m`. The farthest position weighs most (least squares
    through the start)."""
    p0 = np.asarray(start_xyz, dtype=np.float64)[:2]
    moves = np.array([np.asarray(p, dtype=np.float64)[:2] - p0 for p in positions]).reshape(-1, 2)
    if len(moves) == 0:
        return None
    lengths = np.linalg.norm(moves, axis=1)
    if float(lengths.max()) < min_travel_m:
        return None
    _, _, vt = np.linalg.svd(moves[lengths >= min_travel_m / 2.0])
    direction = vt[0]
    if float(direction @ moves[int(np.argmax(lengths))]) < 0.0:
        direction = -direction
    return np.array([direction[0], direction[1], 0.0])
