"""Settings of the graph constructor: one pydantic model, the paper's values as defaults.

The stages (`observation`, `association`, `fusion`, `carving`, `interaction`,
`relation_upkeep`) read their fields from it; back-projection and the relation rules have
their own nested models.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from curiousbot.categories import SIMILAR_LABELS
from curiousbot.perception.backproject import BackprojectionConfig
from curiousbot.perception.relations import RelationConfig


class GraphConstructorConfig(BaseModel):
    """Association, fusion and memory settings; paper values where it gives them."""

    model_config = ConfigDict(extra="forbid")

    min_score: float = Field(0.1, ge=0.0, le=1.0)  # paper: confidence > 0.1
    new_node_iou: float = Field(0.15, ge=0.0, le=1.0)  # paper: below 0.15 -> new node
    association_voxel_m: float = Field(0.05, gt=0.0)  # voxels the 3-D IoU is taken over
    merge_overlap: float = Field(0.5, ge=0.0, le=1.0)  # |A & B| / min(|A|, |B|) -> one node
    merge_footprint: float = Field(0.8, ge=0.0, le=1.0)  # share over the other's footprint
    merge_min_z_overlap_m: float = Field(0.05, ge=0.0)  # ... at overlapping heights
    relabel_iou: float | None = Field(0.5, ge=0.0, le=1.0)  # other label votes; None: off
    # Categories a detector mixes up: a detection lying inside a node of a similar label
    # (`similar_containment` of its points in the node's box) is a label vote too.
    # The detector's confusion table, shared with SimDetector (categories.SIMILAR_LABELS).
    similar_labels: tuple[tuple[str, ...], ...] = SIMILAR_LABELS
    similar_containment: float = Field(0.8, ge=0.0, le=1.0)
    min_detection_points: int = Field(5, ge=1)
    max_points_per_node: int = Field(40_000, ge=100)
    carve_stale_points: bool = True
    carve_margin_m: float = Field(0.05, ge=0.0)  # seen-through by more than this -> stale
    carve_margin_fraction: float = Field(0.02, ge=0.0)  # ... plus this fraction of depth
    min_node_points: int = Field(5, ge=0)  # fewer after carving: the node is gone
    min_kept_fraction: float = Field(0.2, ge=0.0, le=1.0)  # ... or fewer than this share
    explored_clears_obstruction: bool = True  # paper: after its skill a node is no obstruction
    moved_search_radius_m: float = Field(1.5, gt=0.0)
    moved_window_updates: int = Field(10, ge=1)
    moved_fuse_gap_m: float = Field(0.3, ge=0.0)  # later partial views of a moved node
    backprojection: BackprojectionConfig = Field(default_factory=BackprojectionConfig)
    relations: RelationConfig = Field(default_factory=RelationConfig)
