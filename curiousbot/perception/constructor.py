"""The graph constructor (paper, Sec. III-B): detections + depth + pose -> object graph.

One `update` runs the stages in order and times each:

1. back-projection: each confident mask -> world points, one per 2 cm voxel;
2. scene memory: points of known nodes that the current depth now sees *through* are
   stale (the object moved or was never there) and are removed;
3. association and fusion: C[i, j] = IoU of detection i and node j over 5 cm voxels if the
   labels match, else 0; best C >= 0.15 -> fuse into the best node; otherwise a partial
   view touching a part of one same-label node fuses into it, a node a skill just moved
   takes a same-label detection near it, and the rest become new nodes; nodes of one label
   that come to overlap are merged;
4. relations: parts `of` their owner, revealed objects `inside`/`under`/`behind` the node
   the last skill acted on, objects `on` their support, the rest on the room;
5. the space map (the voxel map, optional) integrates the depth and
6. rescores the obstruction of the nodes in view.

The constructor never sees a simulator: only a `Frame`, a pose and detections.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.categories import SIMILAR_LABELS
from curiousbot.errors import GraphError
from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.relation import Relation
from curiousbot.perception.backproject import (
    BackprojectionConfig,
    backproject,
    voxel_downsample,
    voxel_keys,
)
from curiousbot.perception.detection import Detection, check_masks, keep_confident
from curiousbot.perception.errors import PerceptionError
from curiousbot.perception.relations import (
    SKILL_RELATIONS,
    BoxTable,
    RelationConfig,
    find_part_owner,
    find_support,
)
from curiousbot.robots.base import CameraIntrinsics, Frame

log = logging.getLogger(__name__)

STAGES = ("backproject", "memory", "associate", "relations", "voxel", "obstruction")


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


class SpaceMap(Protocol):
    """What the constructor needs from a voxel map (curiousbot.mapping.VoxelMap has it)."""

    def integrate(
        self, depth_m: NDArray[np.float32], intrinsics: CameraIntrinsics, world_T_camera: ArrayLike
    ) -> object: ...

    def update_obstructions(
        self, graph: ObjectGraph, camera_position_world: ArrayLike
    ) -> Mapping[NodeId, object]: ...


@dataclass(frozen=True)
class UpdateStats:
    """What one update did, and how long each stage took (milliseconds)."""

    timings_ms: dict[str, float]
    num_detections: int
    created: tuple[NodeId, ...]
    fused: tuple[NodeId, ...]
    moved: tuple[NodeId, ...]
    merged: tuple[NodeId, ...]  # duplicates fused away
    removed: tuple[NodeId, ...]  # nodes whose every point was seen through

    @property
    def total_ms(self) -> float:
        return float(sum(self.timings_ms.values()))


@dataclass
class _Track:
    keys: NDArray[np.int64]  # sorted unique association-voxel keys of the node's points
    created_update: int
    last_seen_update: int
    last_centroid: NDArray[np.float64] | None = None  # before its points were carved


@dataclass
class _PendingAction:
    skill: str
    relation: Relation | None
    acted: NodeId
    target: NodeId  # what revealed objects relate to (the owner of a handle, say)
    anchor_min: NDArray[np.float64] | None
    anchor_max: NDArray[np.float64] | None
    moving: set[NodeId] = field(default_factory=set)
    moved: set[NodeId] = field(default_factory=set)  # already re-placed once
    edge_updates_left: int = 0
    move_updates_left: int = 0


class GraphConstructor:
    """Builds and maintains the relational object graph from observations."""

    def __init__(
        self,
        config: GraphConstructorConfig | None = None,
        graph: ObjectGraph | None = None,
        space_map: SpaceMap | None = None,
    ) -> None:
        self.config = config if config is not None else GraphConstructorConfig()
        self.graph = graph if graph is not None else ObjectGraph()
        self.space_map = space_map
        self.update_count = 0
        self._tracks: dict[NodeId, _Track] = {}
        self._interaction_parent: dict[NodeId, tuple[NodeId, Relation]] = {}
        self._part_owner: dict[NodeId, NodeId] = {}  # parts keep their owner when moved
        self._pending: _PendingAction | None = None
        for node in self.graph.non_root_nodes():
            self._tracks[node.id] = _Track(self._keys(node.points), 0, 0)

    # -- public API ----------------------------------------------------------------------
    def notify_action(self, skill: str, node_id: NodeId) -> None:
        """Tell the constructor a skill acted on `node_id`; call it before the next update.

        New objects that appear within the next few updates near that node get the skill's
        relation to it (open/flip -> inside, lift/sit -> under, push -> behind); the node
        and its parts may move, and a same-label detection near them updates them instead
        of making a duplicate. The acted-on node (and its owner) is marked explored.
        """
        if skill not in SKILL_RELATIONS:
            valid = ", ".join(sorted(SKILL_RELATIONS))
            raise PerceptionError(f"unknown skill {skill!r}; valid: {valid}")
        if node_id not in self.graph or node_id == self.graph.root_id:
            known = ", ".join(repr(n.id) for n in self.graph.non_root_nodes()[:10])
            raise PerceptionError(f"no node {node_id!r} to act on; known ids: {known}")
        target = self._climb_parts(node_id)
        moving = self._part_family(target) | {node_id}
        target_node = self.graph.node(target)
        for explored in {node_id, target}:
            self.graph.node(explored).explored = True
        rc = self.config.relations
        self._pending = _PendingAction(
            skill=skill,
            relation=SKILL_RELATIONS[skill],
            acted=node_id,
            target=target,
            anchor_min=None if target_node.bounds_min is None else target_node.bounds_min.copy(),
            anchor_max=None if target_node.bounds_max is None else target_node.bounds_max.copy(),
            moving=moving,
            edge_updates_left=rc.interaction_window_updates,
            move_updates_left=self.config.moved_window_updates,
        )
        log.info("action %s on %r (target %r, may move: %s)", skill, node_id, target, moving)

    def update(
        self,
        frame: Frame,
        world_T_camera: ArrayLike,
        detections: Sequence[Detection],
    ) -> UpdateStats:
        """Fuse one observation into the graph; `world_T_camera` from the pose estimator."""
        timings: dict[str, float] = dict.fromkeys(STAGES, 0.0)
        pose = np.asarray(world_T_camera, dtype=np.float64)
        if pose.shape != (4, 4) or not np.all(np.isfinite(pose)):
            what = f"shape {pose.shape}" if pose.shape != (4, 4) else "non-finite values"
            raise PerceptionError(f"world_T_camera must be a finite 4x4 matrix, got {what}")
        frame = frame.sanitized()
        intrinsics = frame.intrinsics
        check_masks(detections, intrinsics.height, intrinsics.width)
        depth = frame.depth_m
        self.update_count += 1

        start = time.perf_counter()
        confident = keep_confident(detections, self.config.min_score)
        observations: list[tuple[Detection, NDArray[np.float32]]] = []
        for detection in confident:
            assert detection.box_xyxy is not None
            points = backproject(
                detection.mask,
                detection.box_xyxy,
                depth,
                intrinsics,
                pose,
                self.config.backprojection,
            )
            if len(points) >= self.config.min_detection_points:
                observations.append((detection, points))
        now = time.perf_counter()
        timings["backproject"], start = (now - start) * 1e3, now

        removed: list[NodeId] = []
        if self.config.carve_stale_points:
            removed = self._carve(depth, intrinsics, pose)
        now = time.perf_counter()
        timings["memory"], start = (now - start) * 1e3, now

        created: list[NodeId] = []
        fused: list[NodeId] = []
        moved: list[NodeId] = []
        for detection, points in observations:
            node_id, kind = self._associate(detection, points, pose)
            {"created": created, "fused": fused, "moved": moved}[kind].append(node_id)
        merged = self._merge_duplicates({*created, *fused, *moved})
        now = time.perf_counter()
        timings["associate"], start = (now - start) * 1e3, now

        self._assign_interaction_parents(created)
        self._update_relations()
        self._tick_pending()
        now = time.perf_counter()
        timings["relations"], start = (now - start) * 1e3, now

        if self.space_map is not None:
            self.space_map.integrate(depth, intrinsics, pose)
            now = time.perf_counter()
            timings["voxel"], start = (now - start) * 1e3, now
            self.space_map.update_obstructions(self.graph, pose[:3, 3])
            if self.config.explored_clears_obstruction:
                # The paper: once a skill explored a node it is no longer an obstruction,
                # even if some of its hidden space stays unseen (score and volume stay).
                for node in self.graph.non_root_nodes():
                    if node.explored:
                        node.obstruction = False
            now = time.perf_counter()
            timings["obstruction"], start = (now - start) * 1e3, now

        gone = set(merged) | set(removed)
        return UpdateStats(
            timings_ms=timings,
            num_detections=len(confident),
            created=tuple(i for i in created if i not in gone),
            fused=tuple(dict.fromkeys(i for i in fused if i not in gone)),
            moved=tuple(dict.fromkeys(i for i in moved if i not in gone)),
            merged=tuple(merged),
            removed=tuple(removed),
        )

    def interaction_parent(self, node_id: NodeId) -> tuple[NodeId, Relation] | None:
        """The interaction-driven edge recorded for a node, if any."""
        return self._interaction_parent.get(node_id)

    # -- association and fusion ------------------------------------------------------------
    def _keys(self, points: NDArray[np.floating]) -> NDArray[np.int64]:
        if len(points) == 0:
            return np.zeros(0, dtype=np.int64)
        return np.unique(voxel_keys(points, self.config.association_voxel_m))

    def _iou_row(
        self,
        label: str | None,
        keys: NDArray[np.int64],
        lo: NDArray[np.float64],
        hi: NDArray[np.float64],
    ) -> list[tuple[float, NodeId]]:
        """C[i, :] for one detection: IoU with every node of the same label (any: None)."""
        pad = self.config.association_voxel_m
        row: list[tuple[float, NodeId]] = []
        for node in self.graph.non_root_nodes():
            if (label is not None and node.label != label) or not node.has_bounds:
                continue
            assert node.bounds_min is not None and node.bounds_max is not None
            if np.any(node.bounds_min - pad > hi) or np.any(lo > node.bounds_max + pad):
                continue
            node_keys = self._track(node.id).keys
            inter = np.intersect1d(keys, node_keys, assume_unique=True).size
            union = keys.size + node_keys.size - inter
            if inter:
                row.append((inter / union, node.id))
        return row

    def _associate(
        self, detection: Detection, points: NDArray[np.float32], pose: NDArray[np.float64]
    ) -> tuple[NodeId, str]:
        keys = self._keys(points)
        lo, hi = points.min(axis=0).astype(np.float64), points.max(axis=0).astype(np.float64)
        row = self._iou_row(detection.label, keys, lo, hi)
        best_iou, best_id = max(
            row, key=lambda item: (item[0], -self._age_rank(item[1])), default=(0.0, None)
        )
        if best_id is not None and best_iou >= self.config.new_node_iou:
            self._fuse_into(best_id, points, detection, pose)
            return best_id, "fused"
        owner_id = self._owner_by_parts(detection.label, lo, hi)
        if owner_id is not None:
            self._fuse_into(owner_id, points, detection, pose)
            return owner_id, "fused"
        moved = self._moved_candidate(detection.label, points)
        if moved is not None:
            moved_id, replace = moved
            if not replace:
                self._fuse_into(moved_id, points, detection, pose)
                return moved_id, "fused"
            assert self._pending is not None
            self._pending.moved.add(moved_id)
            node = self.graph.node(moved_id)
            self._refresh(node, pose, detection.score, points)
            return moved_id, "moved"
        # Beyond the paper: a detection lying where a node of another label is (IoU over
        # `relabel_iou`) is a vote on that node's label, not a second object; the label
        # with the most score wins. Detectors confuse similar categories now and then.
        relabel = self.config.relabel_iou
        if relabel is not None:
            other_iou, other_id = max(self._iou_row(None, keys, lo, hi), default=(0.0, None))
            if other_id is None or other_iou < relabel:
                other_id = self._similar_container(detection.label, points)
            if other_id is not None:
                self._fuse_into(other_id, points, detection, pose)
                return other_id, "fused"
        node_id = self.graph.next_id()
        node = ObjectNode(
            id=node_id, label=detection.label, score=float(detection.score), points=points
        )
        node.attributes["label_votes"] = {detection.label: round(float(detection.score), 4)}
        node.normal = self._normal(points, pose[:3, 3])
        self.graph.add_node(node)
        self._tracks[node_id] = _Track(keys, self.update_count, self.update_count)
        return node_id, "created"

    def _similar_container(self, label: str, points: NDArray[np.float32]) -> NodeId | None:
        """The node of a similar label whose box holds the detection's points, if one."""
        similar = {
            other
            for group in self.config.similar_labels
            if label in group
            for other in group
            if other != label
        }
        if not similar:
            return None
        pad = self.config.association_voxel_m
        found: list[NodeId] = []
        for node in self.graph.non_root_nodes():
            if node.label not in similar or not node.has_bounds:
                continue
            assert node.bounds_min is not None and node.bounds_max is not None
            inside = np.all(
                (points >= node.bounds_min - pad) & (points <= node.bounds_max + pad), axis=1
            )
            if float(np.mean(inside)) >= self.config.similar_containment:
                found.append(node.id)
        return found[0] if len(found) == 1 else None

    def _owner_by_parts(
        self, label: str, lo: NDArray[np.float64], hi: NDArray[np.float64]
    ) -> NodeId | None:
        """The one same-label node owning a part (`of`) that touches the detection's box.

        A partial view (the thin side edge of a cabinet whose door hides the rest) shares
        no voxels with the node, but it touches that cabinet's door.
        """
        reach = self.config.relations.of_max_gap_m
        owners: set[NodeId] = set()
        for node in self.graph.non_root_nodes():
            if node.label != label:
                continue
            for part_id, relation in self.graph.children(node.id):
                part = self.graph.node(part_id)
                if relation != Relation.OF or not part.has_bounds:
                    continue
                assert part.bounds_min is not None and part.bounds_max is not None
                gap = np.maximum(0.0, np.maximum(lo - part.bounds_max, part.bounds_min - hi))
                if float(np.linalg.norm(gap)) <= reach:
                    owners.add(node.id)
        return owners.pop() if len(owners) == 1 else None

    def _track(self, node_id: NodeId) -> _Track:
        """The node's association state (made on first use for nodes added from outside)."""
        track = self._tracks.get(node_id)
        if track is None:
            track = _Track(self._keys(self.graph.node(node_id).points), 0, 0)
            self._tracks[node_id] = track
        return track

    def _age_rank(self, node_id: NodeId) -> int:
        return self._track(node_id).created_update

    def _fuse_into(
        self,
        node_id: NodeId,
        points: NDArray[np.float32],
        detection: Detection,
        pose: NDArray[np.float64],
    ) -> None:
        node = self.graph.node(node_id)
        combined = np.concatenate([node.points, np.asarray(points, dtype=node.points.dtype)])
        votes = node.attributes.setdefault("label_votes", {node.label: float(node.score)})
        votes[detection.label] = round(votes.get(detection.label, 0.0) + detection.score, 4)
        node.label = max(votes, key=lambda label: (votes[label], label == node.label))
        node.score = (node.score * node.num_observations + float(detection.score)) / (
            node.num_observations + 1
        )
        node.num_observations += 1
        self._refresh(node, pose, None, combined)

    def _refresh(
        self,
        node: ObjectNode,
        pose: NDArray[np.float64],
        score: float | None,
        raw_points: NDArray[np.floating],
    ) -> None:
        """Set the node's points to `raw_points` re-voxelised; update normal and keys.

        One geometry update per fusion (the node's box, centroid and keys are recomputed
        once, from the downsampled points).
        """
        points = voxel_downsample(raw_points, self.config.backprojection.voxel_size_m)
        if len(points) > self.config.max_points_per_node:
            points = points[:: int(np.ceil(len(points) / self.config.max_points_per_node))]
        node.set_points(points, normal=self._normal(points, pose[:3, 3]))
        if score is not None:
            node.score = float(score)
        track = self._tracks.get(node.id)
        keys = self._keys(points)
        if track is None:
            self._tracks[node.id] = _Track(keys, self.update_count, self.update_count)
        else:
            track.keys = keys
            track.last_seen_update = self.update_count

    @staticmethod
    def _normal(
        points: NDArray[np.float32], camera_world: NDArray[np.float64]
    ) -> NDArray[np.float64] | None:
        """Direction of least spread of the points (a face's normal), towards the camera."""
        if len(points) < 3:
            return None
        centred = points.astype(np.float64) - points.mean(axis=0)
        _, vectors = np.linalg.eigh(centred.T @ centred)
        normal = vectors[:, 0]
        if np.dot(camera_world - points.mean(axis=0), normal) < 0:
            normal = -normal
        return normal

    def _moved_candidate(
        self, label: str, points: NDArray[np.float32]
    ) -> tuple[NodeId, bool] | None:
        """A node the last skill may have moved that should take this detection.

        (node id, replace): the first sighting after the skill replaces the node's
        geometry (within `moved_search_radius_m` of where it was); later partial views
        within `moved_fuse_gap_m` of its new box fuse into it.
        """
        pending = self._pending
        if pending is None or pending.move_updates_left <= 0:
            return None
        centre = points.mean(axis=0)
        lo, hi = points.min(axis=0), points.max(axis=0)
        best: tuple[float, NodeId, bool] | None = None
        for node_id in pending.moving:
            if node_id not in self.graph:
                continue
            node = self.graph.node(node_id)
            if node.label != label:
                continue
            if node_id in pending.moved:
                if not node.has_bounds:
                    continue
                assert node.bounds_min is not None and node.bounds_max is not None
                gap = np.maximum(0.0, np.maximum(lo - node.bounds_max, node.bounds_min - hi))
                distance = float(np.linalg.norm(gap))
                if distance > self.config.moved_fuse_gap_m:
                    continue
                candidate = (distance, node_id, False)
            else:
                reference = node.centroid
                if reference is None:
                    reference = self._track(node_id).last_centroid
                if reference is None:
                    continue
                distance = float(np.linalg.norm(np.asarray(reference) - centre))
                if distance > self.config.moved_search_radius_m:
                    continue
                candidate = (distance, node_id, True)
            if best is None or candidate[0] < best[0]:
                best = candidate
        return None if best is None else (best[1], best[2])

    def _containment(self, small: ObjectNode, big: ObjectNode) -> float:
        """Share of `small`'s points inside `big`'s box padded by one association voxel."""
        assert big.bounds_min is not None and big.bounds_max is not None
        pad = self.config.association_voxel_m
        inside = np.all(
            (small.points >= big.bounds_min - pad) & (small.points <= big.bounds_max + pad), axis=1
        )
        return float(np.mean(inside)) if len(inside) else 0.0

    def _footprint_containment(self, small: ObjectNode, big: ObjectNode) -> float:
        """Share of `small`'s points over `big`'s padded xy footprint, 0 unless their
        heights overlap by `merge_min_z_overlap_m` (stacked boxes only touch)."""
        assert small.bounds_min is not None and small.bounds_max is not None
        assert big.bounds_min is not None and big.bounds_max is not None
        z_overlap = min(small.bounds_max[2], big.bounds_max[2]) - max(
            small.bounds_min[2], big.bounds_min[2]
        )
        if z_overlap < self.config.merge_min_z_overlap_m:
            return 0.0
        pad = self.config.association_voxel_m
        xy = small.points[:, :2]
        inside = np.all((xy >= big.bounds_min[:2] - pad) & (xy <= big.bounds_max[:2] + pad), axis=1)
        return float(np.mean(inside)) if len(inside) else 0.0

    def _merge_duplicates(self, touched: Iterable[NodeId]) -> list[NodeId]:
        """Fuse same-label nodes that overlap: shared voxels, one inside the other's box,
        or one standing within the other's footprint at the same height.

        Partial views of one object (its front, later its top, the lower half of a sofa)
        can share too few voxels for the IoU test; two objects cannot share floor space.
        """
        merged: list[NodeId] = []
        for node_id in sorted(set(touched), key=self._age_rank):
            if node_id not in self.graph or node_id in merged:
                continue
            for other in self.graph.non_root_nodes():
                node = self.graph.node(node_id)
                if other.id == node_id or other.label != node.label:
                    continue
                if not (node.has_bounds and other.has_bounds):
                    continue
                keys, other_keys = self._track(node_id).keys, self._track(other.id).keys
                inter = np.intersect1d(keys, other_keys, assume_unique=True).size
                smaller = min(keys.size, other_keys.size)
                overlap = inter / smaller if smaller else 0.0
                small, big = (node, other) if keys.size <= other_keys.size else (other, node)
                if max(overlap, self._containment(small, big)) < self.config.merge_overlap and (
                    self._footprint_containment(small, big) < self.config.merge_footprint
                ):
                    continue
                keep, gone = sorted([node_id, other.id], key=self._age_rank)
                self._fuse_nodes(keep, gone)
                merged.append(gone)
                if gone == node_id:
                    break
        return merged

    def _fuse_nodes(self, keep: NodeId, gone: NodeId) -> None:
        kept_node = self.graph.node(keep)
        kept_votes = kept_node.attributes.setdefault(
            "label_votes", {kept_node.label: float(kept_node.score)}
        )
        for label, votes in self.graph.node(gone).attributes.get("label_votes", {}).items():
            kept_votes[label] = round(kept_votes.get(label, 0.0) + votes, 4)
        try:
            self.graph.fuse(keep, gone)
        except GraphError as exc:  # a cycle through the two: keep the older, drop the other
            log.warning("fusing %r into %r failed (%s); dropping %r", gone, keep, exc, gone)
            self.graph.remove_node(gone)
        kept = self.graph.node(keep)
        points = voxel_downsample(kept.points, self.config.backprojection.voxel_size_m)
        kept.set_points(points)
        self._track(keep).keys = self._keys(points)
        self._tracks.pop(gone, None)
        record = self._interaction_parent.pop(gone, None)
        if record is not None and keep not in self._interaction_parent and record[0] != keep:
            self._interaction_parent[keep] = record
        for child, (parent, relation) in list(self._interaction_parent.items()):
            if parent == gone:
                self._interaction_parent[child] = (keep, relation)
        self._part_owner.pop(gone, None)
        for part, owner in list(self._part_owner.items()):
            if owner == gone:
                self._part_owner[part] = keep
        if self._pending is not None:
            if gone in self._pending.moving:
                self._pending.moving.add(keep)
            if self._pending.target == gone:
                self._pending.target = keep

    # -- scene memory ----------------------------------------------------------------------
    def _carve(
        self, depth: NDArray[np.float32], intrinsics: CameraIntrinsics, pose: NDArray[np.float64]
    ) -> list[NodeId]:
        """Remove node points the current depth sees through; drop nodes left empty."""
        nodes = [n for n in self.graph.non_root_nodes() if len(n.points)]
        if not nodes:
            return []
        camera_T_world = np.linalg.inv(pose)
        rotation, translation = camera_T_world[:3, :3], camera_T_world[:3, 3]
        height, width = depth.shape
        moving = self._pending.moving if self._pending is not None else set()
        removed: list[NodeId] = []
        for node in nodes:
            cam = node.points.astype(np.float64) @ rotation.T + translation
            z = cam[:, 2]
            in_front = z > 0.05
            if not in_front.any():
                continue
            safe_z = np.where(in_front, z, 1.0)
            u = np.floor(intrinsics.fx * cam[:, 0] / safe_z + intrinsics.cx + 0.5)
            v = np.floor(intrinsics.fy * cam[:, 1] / safe_z + intrinsics.cy + 0.5)
            seen = in_front & (u >= 0) & (u < width) & (v >= 0) & (v < height)
            if not seen.any():
                continue
            # The nearest surface in the 3x3 pixels around each point: a point on an
            # object's silhouette must not be carved because its pixel sees the background.
            # Gathered per point (cheaper than filtering the whole image).
            rows = v[seen].astype(np.int64)
            cols = u[seen].astype(np.int64)
            near = np.full(len(rows), np.inf, dtype=np.float32)
            for dv in (-1, 0, 1):
                r = np.clip(rows + dv, 0, height - 1)
                for du in (-1, 0, 1):
                    near = np.minimum(near, depth[r, np.clip(cols + du, 0, width - 1)])
            d = np.zeros_like(z)
            d[seen] = near
            margin = self.config.carve_margin_m + self.config.carve_margin_fraction * d
            stale = seen & (d > 0) & (z < d - margin)
            if not stale.any():
                continue
            track = self._track(node.id)
            if node.centroid is not None:
                track.last_centroid = node.centroid.copy()
            before = len(node.points)
            node.set_points(node.points[~stale])
            track.keys = self._keys(node.points)
            # Points right on the floor or a wall survive carving (the surface behind them
            # is within the margin): losing most points at once also means "gone".
            too_few = len(node.points) < max(
                self.config.min_node_points, self.config.min_kept_fraction * before
            )
            if too_few and node.id not in moving:
                log.info("node %r (%s) seen through everywhere: removed", node.id, node.label)
                self.graph.remove_node(node.id)
                self._tracks.pop(node.id, None)
                self._interaction_parent.pop(node.id, None)
                removed.append(node.id)
        return removed

    # -- relations -------------------------------------------------------------------------
    def _climb_parts(self, node_id: NodeId) -> NodeId:
        climb = self.config.relations.climb_part_labels
        current = node_id
        for _ in range(8):
            node = self.graph.node(current)
            if node.label not in climb:
                break
            owners = [p for p, rel in self.graph.parents(current) if rel == Relation.OF]
            if not owners:
                break
            current = owners[0]
        return current

    def _part_family(self, node_id: NodeId) -> set[NodeId]:
        family = {node_id}
        stack = [node_id]
        while stack:
            for child, relation in self.graph.children(stack.pop()):
                if relation == Relation.OF and child not in family:
                    family.add(child)
                    stack.append(child)
        return family

    def _assign_interaction_parents(self, created: Sequence[NodeId]) -> None:
        pending = self._pending
        if pending is None or pending.relation is None or pending.edge_updates_left <= 0:
            return
        if pending.target not in self.graph or pending.anchor_min is None:
            return
        assert pending.anchor_max is not None
        radius = self.config.relations.interaction_radius_m
        for node_id in created:
            if node_id not in self.graph or node_id in pending.moving:
                continue
            node = self.graph.node(node_id)
            if node.label in self.config.relations.part_parents or not node.has_bounds:
                continue
            assert node.bounds_min is not None and node.bounds_max is not None
            gap = np.maximum(
                0.0,
                np.maximum(
                    node.bounds_min - pending.anchor_max, pending.anchor_min - node.bounds_max
                ),
            )
            if float(np.linalg.norm(gap)) <= radius:
                self._interaction_parent[node_id] = (pending.target, pending.relation)
                log.info(
                    "node %r (%s) revealed by %s: %s %r",
                    node_id,
                    node.label,
                    pending.skill,
                    pending.relation.value,
                    pending.target,
                )

    def _tick_pending(self) -> None:
        pending = self._pending
        if pending is None:
            return
        pending.edge_updates_left -= 1
        pending.move_updates_left -= 1
        if pending.edge_updates_left <= 0 and pending.move_updates_left <= 0:
            self._pending = None

    def _update_relations(self) -> None:
        graph = self.graph
        table = BoxTable(graph.non_root_nodes())
        config = self.config.relations
        for node in graph.non_root_nodes():
            desired: tuple[NodeId, Relation] | None = None
            index = table.index.get(node.id)
            if node.label in config.part_parents:
                owner = None if index is None else find_part_owner(table, index, config)
                if owner is None:  # an opened drawer or door moved off its owner's box
                    owner = self._part_owner.get(node.id)
                    owner = owner if owner in graph else None
                if owner is not None:
                    self._part_owner[node.id] = owner
                    desired = (owner, Relation.OF)
            if desired is None and node.id in self._interaction_parent:
                parent, relation = self._interaction_parent[node.id]
                if parent in graph:
                    desired = (parent, relation)
            if desired is None and index is not None:
                support = find_support(table, index, config)
                if support is not None:
                    desired = (support, Relation.ON)
            if desired is None:
                if graph.parents(node.id) and index is None:
                    continue  # no geometry now (moved, pending): keep what it had
                desired = (graph.root_id, Relation.ON)
            if graph.parents(node.id) == [desired]:
                continue
            try:
                graph.set_parent(node.id, desired[0], desired[1])
            except GraphError as exc:
                log.debug("relation %r -> %r skipped: %s", desired, node.id, exc)

    def summary(self) -> dict[str, Any]:
        return {"updates": self.update_count, **self.graph.summary()}
