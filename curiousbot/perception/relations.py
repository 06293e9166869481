"""Relation rules: geometry-driven (`on`, `of`) and interaction-driven (after a skill).

All geometry is axis-aligned boxes in the world frame (z up), metres.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import Skill

# Which relation a newly revealed object gets to the node the last skill acted on (paper,
# Sec. III-B): the `Skill` vocabulary's own `reveals` (`collect` reveals nothing).
SKILL_RELATIONS: Mapping[Skill, Relation | None] = MappingProxyType(
    {skill: skill.reveals for skill in Skill}
)


def _default_part_parents() -> dict[str, tuple[str, ...]]:
    # A part's candidate owners in order of preference (categories.py): a handle belongs
    # to a door or a drawer, or to the body when the door was not segmented apart.
    return {
        "handle": ("door", "drawer", "cabinet", "drawer_unit"),
        "door": ("cabinet",),
        "drawer": ("drawer_unit",),
    }


class RelationConfig(BaseModel):
    """Thresholds of the geometric tests (ours; the paper gives none)."""

    model_config = ConfigDict(extra="forbid")

    part_parents: dict[str, tuple[str, ...]] = Field(default_factory=_default_part_parents)
    of_max_gap_m: float = Field(0.06, ge=0.0)  # part box to owner box distance
    on_max_gap_m: float = Field(0.06, ge=0.0)  # |child bottom - parent top|
    on_min_xy_overlap: float = Field(0.5, ge=0.0, le=1.0)  # of the child's footprint
    on_excluded_parents: tuple[str, ...] = ("handle", "door")
    # An object well above the floor must stand on something: then a support seen only in
    # part (its far half hidden) may be up to this far off in xy.
    floor_z_m: float = 0.0
    elevated_clearance_m: float = Field(0.1, ge=0.0)
    elevated_max_xy_gap_m: float = Field(0.15, ge=0.0)
    # Acting on a handle or a door acts on what owns it: climb `of` edges through these.
    climb_part_labels: tuple[str, ...] = ("handle", "door")
    interaction_window_updates: int = Field(5, ge=1)  # updates after a skill that count
    interaction_radius_m: float = Field(0.6, ge=0.0)  # from the acted-on node's box


class BoxTable:
    """Axis-aligned boxes of many nodes as arrays, for vectorized relation tests."""

    def __init__(self, nodes: Sequence[ObjectNode]) -> None:
        placed = [n for n in nodes if n.has_bounds]
        self.ids: list[NodeId] = [n.id for n in placed]
        self.labels = np.array([n.label for n in placed], dtype=object)
        self.lo = np.array([n.bounds_min for n in placed], dtype=np.float64).reshape(-1, 3)
        self.hi = np.array([n.bounds_max for n in placed], dtype=np.float64).reshape(-1, 3)
        self.index = {node_id: i for i, node_id in enumerate(self.ids)}

    def gaps_m(self, i: int) -> NDArray[np.float64]:
        """Distance from box i to every box."""
        gap = np.maximum(0.0, np.maximum(self.lo[i] - self.hi, self.lo - self.hi[i]))
        return np.linalg.norm(gap, axis=1)

    def footprint_m2(self) -> NDArray[np.float64]:
        return np.prod(np.maximum(self.hi[:, :2] - self.lo[:, :2], 1e-3), axis=1)

    def xy_overlap_fraction(self, i: int) -> NDArray[np.float64]:
        """Share of box i's xy footprint over each box's footprint."""
        lo = np.maximum(self.lo[i, :2], self.lo[:, :2])
        hi = np.minimum(self.hi[i, :2], self.hi[:, :2])
        inter = np.prod(np.maximum(hi - lo, 0.0), axis=1)
        return inter / self.footprint_m2()[i]


def find_part_owner(table: BoxTable, i: int, config: RelationConfig) -> NodeId | None:
    """The node box i is `of`: the nearest owner of the most preferred label in reach."""
    owners = config.part_parents.get(table.labels[i])
    if not owners:
        return None
    gaps = table.gaps_m(i)
    centers = 0.5 * (table.lo + table.hi)
    center_distance = np.linalg.norm(centers - centers[i], axis=1)
    for owner_label in owners:
        candidates = np.flatnonzero((table.labels == owner_label) & (gaps <= config.of_max_gap_m))
        candidates = candidates[candidates != i]
        if candidates.size:
            # Nearest box first; among touching owners, the closest center.
            best = candidates[np.lexsort((center_distance[candidates], gaps[candidates]))[0]]
            return table.ids[int(best)]
    return None


def find_support(table: BoxTable, i: int, config: RelationConfig) -> NodeId | None:
    """The node box i stands `on`: its bottom near the parent's top, footprint over it.

    The highest such support wins. An object well above the floor with no such support
    takes the nearest (in xy) box whose top is at its bottom.
    """
    label = table.labels[i]
    if label in config.part_parents:
        return None
    area = table.footprint_m2()
    excluded = np.isin(table.labels, [*config.on_excluded_parents, *config.part_parents])
    level = (
        ~excluded
        & (area > area[i])
        & (np.abs(table.lo[i, 2] - table.hi[:, 2]) <= config.on_max_gap_m)
    )
    level[i] = False
    ok = level & (table.xy_overlap_fraction(i) >= config.on_min_xy_overlap)
    candidates = np.flatnonzero(ok)
    if candidates.size:
        best = candidates[np.argmax(table.hi[candidates, 2])]  # the highest supporting top
        return table.ids[int(best)]
    if table.lo[i, 2] - config.floor_z_m < config.elevated_clearance_m:
        return None
    gap = np.maximum(
        0.0, np.maximum(table.lo[i, :2] - table.hi[:, :2], table.lo[:, :2] - table.hi[i, :2])
    )
    xy_gap = np.linalg.norm(gap, axis=1)
    candidates = np.flatnonzero(level & (xy_gap <= config.elevated_max_xy_gap_m))
    if candidates.size == 0:
        return None
    return table.ids[int(candidates[np.argmin(xy_gap[candidates])])]
