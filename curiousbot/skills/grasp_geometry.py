"""The floor footprint of an object from its graph points: an oriented rectangle and heights.

The grasp skills (flip, lift, collect) act on objects that rest on the floor; what they
need of the geometry is where the object stands, how it is turned, how large it is and how
tall. `footprint_from_points` fits the smallest-area rectangle around the points' floor
projection (rotating calipers over the convex hull, with the extents taken at quantiles so
that a few stray points from a mask that bled onto the background do not widen it), and
takes the top from a high quantile of the heights. Walls of an upside-down box, the visible
faces of a toy, the drape of a cloth all project onto their footprint, so partial views
still give the right orientation once two faces or the top are in view.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull, QhullError, cKDTree

Vector2 = NDArray[np.float64]


@dataclass(frozen=True)
class Edge:
    """One side of a footprint rectangle, in the world floor plane (metres).

    `normal` points out of the rectangle; `direction` runs along the side (normal turned
    +90 degrees); `half_length` is half the side's length, `half_depth` the distance from
    the rectangle's center to the side along `normal`.
    """

    index: int
    midpoint: Vector2
    normal: Vector2
    direction: Vector2
    half_length: float
    half_depth: float

    @property
    def normal_yaw(self) -> float:
        return math.atan2(float(self.normal[1]), float(self.normal[0]))

    def point(self, along_m: float) -> Vector2:
        """The point `along_m` from the midpoint along `direction`."""
        return self.midpoint + along_m * self.direction


@dataclass(frozen=True)
class Rectangle:
    """An oriented rectangle in the floor plane (world frame, metres).

    `yaw` turns the first axis from world +x; `half_extents` are along the first and the
    second axis.
    """

    center_xy: Vector2
    yaw: float
    half_extents: Vector2

    @classmethod
    def along(
        cls, center_xy: ArrayLike, first_axis: ArrayLike, half_first_m: float, half_second_m: float
    ) -> Rectangle:
        """A rectangle whose first axis points along `first_axis`."""
        axis = np.asarray(first_axis, dtype=np.float64).reshape(2)
        return cls(
            np.asarray(center_xy, dtype=np.float64).reshape(2),
            math.atan2(float(axis[1]), float(axis[0])),
            np.array([half_first_m, half_second_m], dtype=np.float64),
        )

    @property
    def axes(self) -> NDArray[np.float64]:
        """Rows: the first and the second axis (unit vectors in the floor plane)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, s], [-s, c]])

    @property
    def size_m(self) -> Vector2:
        return 2.0 * self.half_extents

    @property
    def radius_m(self) -> float:
        """Half the diagonal: the rectangle fits in a circle of this radius."""
        return float(np.linalg.norm(self.half_extents))

    def grown(self, margin_m: float) -> Rectangle:
        """The rectangle with `margin_m` added on every side."""
        return Rectangle(self.center_xy, self.yaw, self.half_extents + margin_m)

    def corners(self) -> NDArray[np.float64]:
        """The four corners (4 x 2), counter-clockwise."""
        signs = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], dtype=float)
        return np.asarray(self.center_xy + (signs * self.half_extents) @ self.axes)

    def edges(self) -> list[Edge]:
        """The four sides, counter-clockwise from the one facing the first axis."""
        out = []
        axes = self.axes
        for index in range(4):
            axis = index % 2
            sign = 1.0 if index < 2 else -1.0
            normal = sign * axes[axis]
            direction = np.array([-normal[1], normal[0]])
            half_depth = float(self.half_extents[axis])
            out.append(
                Edge(
                    index=index,
                    midpoint=self.center_xy + half_depth * normal,
                    normal=normal,
                    direction=direction,
                    half_length=float(self.half_extents[1 - axis]),
                    half_depth=half_depth,
                )
            )
        return out

    def local_xy(self, xy: ArrayLike) -> NDArray[np.float64]:
        """World floor points (N x 2 or 2) in the rectangle's axes, centered on it."""
        return np.asarray((np.asarray(xy, dtype=np.float64) - self.center_xy) @ self.axes.T)

    def contains(self, xy: ArrayLike, margin_m: float = 0.0) -> NDArray[np.bool_]:
        """Whether floor points lie inside the rectangle grown by `margin_m` on every side."""
        local = np.abs(self.local_xy(xy))
        return np.asarray(np.all(local <= self.half_extents + margin_m, axis=-1))

    def distance_to(self, xy: ArrayLike) -> NDArray[np.float64]:
        """Floor distance from points to the rectangle (0 inside)."""
        outside = np.maximum(np.abs(self.local_xy(xy)) - self.half_extents, 0.0)
        return np.asarray(np.linalg.norm(outside, axis=-1), dtype=np.float64)


@dataclass(frozen=True)
class Footprint:
    """Where an object stands: its floor rectangle, and its bottom and top heights (m)."""

    rect: Rectangle
    bottom_z: float
    top_z: float
    num_points: int = 0

    @property
    def center_xy(self) -> Vector2:
        return self.rect.center_xy

    @property
    def height_m(self) -> float:
        return self.top_z - self.bottom_z

    @property
    def size_m(self) -> Vector2:
        return self.rect.size_m

    def edges(self) -> list[Edge]:
        return self.rect.edges()


def isolated(xy: NDArray[np.float64], radius_m: float, neighbors: int) -> NDArray[np.bool_]:
    """Points with fewer than `neighbors` others within `radius_m` (stray points)."""
    if len(xy) <= neighbors:
        return np.ones(len(xy), dtype=bool)
    distances, _ = cKDTree(xy).query(xy, k=neighbors + 1, distance_upper_bound=radius_m)
    return np.asarray(~np.isfinite(distances[:, -1]))  # the k-th other is out of reach


def min_area_rectangle(
    xy: ArrayLike, quantile: float = 0.0, stray_radius_m: float = 0.05, stray_neighbors: int = 3
) -> tuple[Vector2, float, Vector2] | None:
    """The smallest-area rectangle around floor points: (center, yaw, half extents).

    Rotating calipers: the best rectangle has a side along an edge of the convex hull, so
    every hull edge direction is tried, each with the points' full extent. Isolated
    points (fewer than `stray_neighbors` others within `stray_radius_m`) are left out
    first. With `quantile` > 0 the extents along the chosen direction are then taken
    between the `quantile` and `1 - quantile` quantiles, which trims what is left of stray
    points (trimmed extents do not choose the direction: they favour a diagonal of an
    evenly filled square). None for fewer than three points or a degenerate (collinear)
    set. The yaw is folded into [-pi/4, pi/4) (a rectangle has four).
    """
    points = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    if len(points) > 20:
        kept = points[~isolated(points, stray_radius_m, stray_neighbors)]
        points = kept if len(kept) >= 3 else points
    if len(points) < 3:
        return None
    try:
        hull = ConvexHull(points)
    except (QhullError, ValueError):
        return None
    vertices = points[hull.vertices]
    edges = np.roll(vertices, -1, axis=0) - vertices
    angles = np.unique(np.round(np.mod(np.arctan2(edges[:, 1], edges[:, 0]), math.pi / 2), 6))
    best: tuple[float, float] | None = None
    for angle in angles:
        c, s = math.cos(angle), math.sin(angle)
        local = vertices @ np.array([[c, s], [-s, c]]).T
        area = float(np.prod(local.max(axis=0) - local.min(axis=0)))
        if best is None or area < best[0]:
            best = (area, float(angle))
    assert best is not None
    angle = best[1]
    c, s = math.cos(angle), math.sin(angle)
    axes = np.array([[c, s], [-s, c]])
    local = points @ axes.T
    if quantile > 0.0:
        low = np.quantile(local, quantile, axis=0)
        high = np.quantile(local, 1.0 - quantile, axis=0)
    else:
        low, high = local.min(axis=0), local.max(axis=0)
    center = ((low + high) / 2.0) @ axes
    half = (high - low) / 2.0
    if angle >= math.pi / 4:  # fold: the second axis becomes the first
        angle -= math.pi / 2
        half = half[::-1].copy()
    return center, angle, half


def footprint_from_points(
    points: ArrayLike,
    *,
    floor_z: float = 0.0,
    min_height_m: float = 0.015,
    quantile: float = 0.01,
    top_quantile: float = 0.97,
) -> Footprint | None:
    """The footprint of an object standing on the floor, from its world points (N x 3).

    Points within `min_height_m` of the floor are left out of the rectangle (a mask that
    bled onto the floor puts some there) unless nothing else is left (a flat mat). None
    when fewer than three usable points remain.
    """
    array = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    array = array[np.all(np.isfinite(array), axis=1)]
    if len(array) < 3:
        return None
    raised = array[array[:, 2] > floor_z + min_height_m]
    use = raised if len(raised) >= 3 else array
    fitted = min_area_rectangle(use[:, :2], quantile=quantile if len(use) >= 50 else 0.0)
    if fitted is None:
        return None
    center, yaw, half = fitted
    top = float(np.quantile(array[:, 2], top_quantile))
    return Footprint(
        rect=Rectangle(center, yaw, np.maximum(half, 1e-3)),
        bottom_z=floor_z,
        top_z=max(top, floor_z + 1e-3),
        num_points=len(array),
    )
