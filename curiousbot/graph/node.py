"""Object nodes: what the robot knows about one object or object part."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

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

    def __post_init__(self) -> None:
        if isinstance(self.id, bool) or not isinstance(self.id, str | int):
            raise ValueError(f"node id must be a str or int, got {self.id!r}")
        if not isinstance(self.label, str) or not self.label:
            raise ValueError(f"node {self.id!r}: label must be a non-empty string")
        self.points = _as_points(self.points)
        for name in ("bounds_min", "bounds_max", "centroid", "normal"):
            value = getattr(self, name)
            if value is not None:
                vector = np.asarray(value, dtype=np.float64).reshape(-1)
                if vector.shape != (3,):
                    raise ValueError(f"node {self.id!r}: {name} must have 3 values")
                setattr(self, name, vector)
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
