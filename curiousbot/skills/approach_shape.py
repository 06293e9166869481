"""An object's footprint from its node's points: an oriented rectangle on the floor.

The graph keeps axis-aligned boxes, which for a carton turned 0.5 rad are a quarter too
wide on each side; a skill that comes to an object's side or pushes on its face needs the
object's own axes. `footprint_of` fits the rectangle whose sides the points seen from
above hug most closely (the closeness criterion of L-shape fitting: a camera sees an
object's faces, which lie on its footprint's sides), then takes robust extents along its
axes so that a few stray points (a mask spilling onto the background) do not widen it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull, QhullError

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Footprint:
    """A gravity-aligned box: center (x, y) on the floor, `yaw` of its first axis (rad),
    half extents along its two axes (m), and the height range of the points (m)."""

    center_xy: tuple[float, float]
    yaw: float
    half_m: tuple[float, float]
    z_min_m: float
    z_max_m: float

    @cached_property
    def axes(self) -> FloatArray:
        """Rows: the unit axes (first along `yaw`, second 90 degrees counter-clockwise)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, s], [-s, c]])

    @cached_property
    def center(self) -> FloatArray:
        return np.array(self.center_xy, dtype=np.float64)

    @cached_property
    def radius_m(self) -> float:
        """Half the diagonal: no point of the rectangle is farther from the center."""
        return math.hypot(*self.half_m)

    @property
    def height_m(self) -> float:
        return self.z_max_m

    def half_along(self, direction: ArrayLike) -> float:
        """Half the extent along a floor direction (its support function)."""
        unit = _unit(direction)
        return float(np.abs(self.axes @ unit) @ np.asarray(self.half_m))

    def local(self, points_xy: ArrayLike) -> FloatArray:
        """Floor points (N x 2) in the footprint's frame (coordinates along its axes)."""
        return (np.asarray(points_xy, dtype=np.float64).reshape(-1, 2) - self.center) @ self.axes.T

    def distance_to(self, points_xy: ArrayLike) -> FloatArray:
        """Distance from each floor point to the rectangle (0 inside)."""
        outside = np.maximum(np.abs(self.local(points_xy)) - np.asarray(self.half_m), 0.0)
        return np.asarray(np.linalg.norm(outside, axis=1), dtype=np.float64)

    @cached_property
    def corners(self) -> FloatArray:
        """The 4 corners (x, y), counter-clockwise."""
        signs = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], dtype=np.float64)
        return np.asarray(self.center + (signs * self.half_m) @ self.axes, dtype=np.float64)

    def face_normal_near(self, direction: ArrayLike) -> tuple[FloatArray, float]:
        """The face normal closest to `direction` and the angle between them (rad)."""
        unit = _unit(direction)
        normals = np.vstack([self.axes, -self.axes])
        cosines = normals @ unit
        best = int(np.argmax(cosines))
        return normals[best], float(math.acos(min(1.0, max(-1.0, cosines[best]))))

    def completed(
        self, viewer_xy: ArrayLike, *, thin_ratio: float = 0.5, max_depth_m: float = 1.0
    ) -> Footprint:
        """The footprint with its unseen depth filled in, as seen from `viewer_xy`.

        An object seen only from the front (its top above the camera, or too far to show
        it) gives a thin slab of points: its depth away from the viewer is unknown. When
        the axis nearest the line of sight is under `thin_ratio` of the other, it is
        stretched away from the viewer to the other's length (at most `max_depth_m`):
        chairs and cartons are about as deep as they are wide. The near face stays put.
        """
        sight = self.center - np.asarray(viewer_xy, dtype=np.float64).reshape(2)
        if float(np.linalg.norm(sight)) < 1e-6:
            return self
        sight = sight / float(np.linalg.norm(sight))
        along = int(np.argmax(np.abs(self.axes @ sight)))
        other = 1 - along
        half = list(self.half_m)
        if half[along] >= thin_ratio * half[other]:
            return self
        depth_half = min(half[other], max_depth_m / 2.0)
        if depth_half <= half[along]:
            return self
        axis = self.axes[along] * np.sign(self.axes[along] @ sight)
        center = self.center + axis * (depth_half - half[along])
        half[along] = depth_half
        return Footprint(
            (float(center[0]), float(center[1])),
            self.yaw,
            (half[0], half[1]),
            self.z_min_m,
            self.z_max_m,
        )

    def shifted(self, offset_xy: ArrayLike) -> Footprint:
        x, y = self.center + np.asarray(offset_xy, dtype=np.float64)
        return Footprint((float(x), float(y)), self.yaw, self.half_m, self.z_min_m, self.z_max_m)


def _unit(direction: ArrayLike) -> FloatArray:
    vector = np.asarray(direction, dtype=np.float64).reshape(2)
    norm = float(np.linalg.norm(vector))
    if norm < 1e-9:
        raise ValueError(f"a direction must be non-zero, got {vector.tolist()}")
    return vector / norm


def min_area_yaw(points_xy: ArrayLike) -> float:
    """The yaw of the smallest-area rectangle around floor points, in [0, pi/2).

    The best rectangle has a side along an edge of the convex hull (Freeman and Shapira);
    fewer than three distinct points, or collinear ones, give the direction of their
    spread.
    """
    xy = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
    if len(xy) < 3:
        return 0.0 if len(xy) < 2 else math.atan2(*(xy[-1] - xy[0])[::-1]) % (math.pi / 2)
    try:
        hull = xy[ConvexHull(xy).vertices]
    except QhullError:  # collinear or repeated points: the main direction of spread
        centered = xy - xy.mean(axis=0)
        _, vectors = np.linalg.eigh(centered.T @ centered)
        return math.atan2(vectors[1, 1], vectors[0, 1]) % (math.pi / 2)
    edges = np.roll(hull, -1, axis=0) - hull
    yaws = np.unique(np.round(np.arctan2(edges[:, 1], edges[:, 0]) % (math.pi / 2), 6))
    c, s = np.cos(yaws), np.sin(yaws)
    along = hull @ np.stack([c, s])  # N x K coordinates on each candidate axis
    across = hull @ np.stack([-s, c])
    areas = np.ptp(along, axis=0) * np.ptp(across, axis=0)
    return float(yaws[int(np.argmin(areas))])


def closeness_yaw(
    points_xy: ArrayLike, *, step_rad: float = 0.02, floor_m: float = 0.01, max_points: int = 400
) -> float:
    """The yaw in [0, pi/2) of the rectangle whose sides the points hug most closely.

    The closeness criterion of L-shape fitting (Zhang et al., "Efficient L-shape fitting
    for vehicle detection using laser scanners", IV 2017): for each candidate yaw, each
    point's distance to the nearer of the rectangle's sides along either axis, and the sum
    of its inverse (clipped at `floor_m`) is the score. What a camera sees of a box are
    its faces: they lie on the true rectangle's sides, while a smallest-area rectangle
    ties between a leg and the hypotenuse of an L-shaped view.
    """
    xy = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
    if len(xy) < 3:
        return min_area_yaw(xy)
    if len(xy) > max_points:  # an even subsample: the score is a sum over points
        xy = xy[:: math.ceil(len(xy) / max_points)]
    yaws = np.arange(0.0, math.pi / 2, step_rad)
    c, s = np.cos(yaws), np.sin(yaws)
    u = xy @ np.stack([c, s])  # N x K coordinates on each candidate's axes
    v = xy @ np.stack([-s, c])
    lo_u, hi_u = np.quantile(u, [0.01, 0.99], axis=0)
    lo_v, hi_v = np.quantile(v, [0.01, 0.99], axis=0)
    du = np.minimum(np.abs(u - lo_u), np.abs(hi_u - u))
    dv = np.minimum(np.abs(v - lo_v), np.abs(hi_v - v))
    d = np.maximum(np.minimum(du, dv), floor_m)
    return float(yaws[int(np.argmax(np.sum(1.0 / d, axis=0)))])


def footprint_of(
    points: ArrayLike, *, floor_cut_m: float = 0.03, trim: float = 0.005
) -> Footprint | None:
    """The oriented footprint of a node's points (world frame), None for too few points.

    Points within `floor_cut_m` of the floor are left out (masks bleed onto the floor)
    unless nothing else is left; the extents along the rectangle's axes are the `trim`
    and `1 - trim` quantiles.
    """
    array = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    array = array[np.all(np.isfinite(array), axis=1)]
    if len(array) < 3:
        return None
    above = array[array[:, 2] > floor_cut_m]
    body = above if len(above) >= 3 else array
    yaw = closeness_yaw(body[:, :2])
    c, s = math.cos(yaw), math.sin(yaw)
    axes = np.array([[c, s], [-s, c]])
    local = body[:, :2] @ axes.T
    lo = np.quantile(local, trim, axis=0)
    hi = np.quantile(local, 1.0 - trim, axis=0)
    center = ((lo + hi) / 2.0) @ axes
    half = (hi - lo) / 2.0
    z_lo, z_hi = np.quantile(array[:, 2], [trim, 1.0 - trim])
    return Footprint(
        (float(center[0]), float(center[1])),
        yaw,
        (float(half[0]), float(half[1])),
        float(z_lo),
        float(z_hi),
    )
