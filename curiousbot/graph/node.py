"""Object nodes: what the robot knows about one object or object part."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from curiousbot.errors import GraphValueError
from curiousbot.graph.safe_text import check_label, check_node_id

NodeId = str | int
"""Node ids are strings or ints (JSON keeps the type)."""

Points = NDArray[np.float32]


def _as_points(points: Any) -> Points:
    array = np.asarray(points, dtype=np.float32)
    if array.size == 0:
        return np.zeros((0, 3), dtype=np.float32)
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(f"points must be Nx3, got shape {array.shape}")
    return np.ascontiguousarray(array)


@dataclass
class ObjectNode:
    """One object (or part) in the relational object graph.

    Geometry is in the world frame, metres. `bounds_min`/`bounds_max` (axis-aligned) and
    `centroid` follow the points whenever they change (`set_points`, `merge_points`); a node
    without points (a ground-truth node, say) may carry explicit bounds instead.

    The id and the label are checked on every assignment (`safe_text`: one line of text
    without the serializer's delimiters), and the numbers given at construction must be
    finite with `bounds_min <= bounds_max`; a violation raises `GraphValueError` (a
    `ValueError` too).
    """

    id: NodeId
    label: str
    score: float = 1.0
    points: Points = field(default_factory=lambda: np.zeros((0, 3), dtype=np.float32))
    bounds_min: NDArray[np.float64] | None = None
    bounds_max: NDArray[np.float64] | None = None
    centroid: NDArray[np.float64] | None = None
    normal: NDArray[np.float64] | None = None
    obstruction: bool = False
    obstruction_score: float = 0.0
    unknown_volume_m3: float = 0.0
    explored: bool = False
    num_observations: int = 1
    attributes: dict[str, Any] = field(default_factory=dict)

    def __setattr__(self, name: str, value: Any) -> None:
        if name == "id":
            value = check_node_id(value)
        elif name == "label":
            try:
                value = check_label(value)
            except GraphValueError as exc:
                node_id = self.__dict__.get("id")
                raise GraphValueError(f"node {node_id!r}: {exc}") from None
        object.__setattr__(self, name, value)

    def __post_init__(self) -> None:
        self.points = _as_points(self.points)
        if not np.isfinite(self.points).all():
            raise GraphValueError(f"node {self.id!r}: points must be finite")
        for name in ("score", "obstruction_score", "unknown_volume_m3"):
            try:
                finite = math.isfinite(getattr(self, name))
            except TypeError:
                finite = False
            if not finite:
                raise GraphValueError(f"node {self.id!r}: {name} must be a finite number")
        for name in ("bounds_min", "bounds_max", "centroid", "normal"):
            value = getattr(self, name)
            if value is not None:
                vector = np.asarray(value, dtype=np.float64).reshape(-1)
                if vector.shape != (3,):
                    raise GraphValueError(f"node {self.id!r}: {name} must have 3 values")
                if not np.isfinite(vector).all():
                    raise GraphValueError(
                        f"node {self.id!r}: {name} must be finite, got {vector.tolist()}"
                    )
                setattr(self, name, vector)
        if self.bounds_min is not None and self.bounds_max is not None:
            above = np.flatnonzero(self.bounds_min > self.bounds_max)
            if len(above):
                axis = "xyz"[int(above[0])]
                raise GraphValueError(
                    f"node {self.id!r}: bounds_min {self.bounds_min.tolist()} lies above"
                    f" bounds_max {self.bounds_max.tolist()} on {axis}"
                )
        if len(self.points) and self.bounds_min is None:
            self._update_geometry()

    # -- geometry -----------------------------------------------------------------------
    def set_points(self, points: Any, normal: Any | None = None) -> None:
        """Replace the node's points (world frame) and recompute its bounds and centroid."""
        self.points = _as_points(points)
        if normal is not None:
            self.normal = np.asarray(normal, dtype=np.float64).reshape(3)
        self._update_geometry()

    def merge_points(self, points: Any) -> None:
        """Append points (world frame) and recompute bounds and centroid."""
        extra = _as_points(points)
        if len(extra):
            self.points = np.concatenate([self.points, extra], axis=0)
            self._update_geometry()

    def _update_geometry(self) -> None:
        if len(self.points) == 0:
            self.bounds_min = self.bounds_max = self.centroid = None
            return
        points = self.points.astype(np.float64)
        self.bounds_min = points.min(axis=0)
        self.bounds_max = points.max(axis=0)
        self.centroid = points.mean(axis=0)

    @property
    def has_bounds(self) -> bool:
        return self.bounds_min is not None and self.bounds_max is not None

    @property
    def extent(self) -> NDArray[np.float64] | None:
        """Size of the axis-aligned box along x, y, z, or None without geometry."""
        if not self.has_bounds:
            return None
        assert self.bounds_min is not None and self.bounds_max is not None
        return self.bounds_max - self.bounds_min

    def copy(self) -> ObjectNode:
        """A deep copy (points and attributes are not shared)."""
        import copy

        return copy.deepcopy(self)
