"""The graph constructor (paper, Sec. III-B): detections + depth + pose -> object graph.

`GraphConstructor.update` runs one stage after the other, each in its own module, and
times each:

1. observation (`observation.py`): each confident mask -> world points, one per 2 cm voxel;
2. scene memory (`carving.py`): points of known nodes that the current depth now sees
   *through* are stale and are removed;
3. association and fusion (`association.py`, `fusion.py`): each observation fuses into
   the node it belongs to, replaces a moved node's geometry, or becomes a new node; nodes
   of one label that come to overlap are merged;
4. relations (`interaction.py`, `relation_upkeep.py`): revealed objects get their
   interaction edge to what the last skill acted on; parts are `of` their owner, objects
   `on` their support, the rest on the room;
5. the space map (the voxel map, optional) integrates the depth and
6. rescores the obstruction of the nodes in view.

The constructor never sees a simulator: only a `Frame`, a pose and detections.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from curiousbot.geometry import finite_pose
from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import Skill
from curiousbot.perception.association import AssociationKind, Associator
from curiousbot.perception.carving import Carver
from curiousbot.perception.config import GraphConstructorConfig
from curiousbot.perception.detection import Detection, keep_confident
from curiousbot.perception.errors import PerceptionError
from curiousbot.perception.fusion import Fusion
from curiousbot.perception.interaction import InteractionTracker
from curiousbot.perception.observation import Observation, observe
from curiousbot.perception.relation_upkeep import RelationUpkeep
from curiousbot.perception.tracks import Tracks
from curiousbot.robots.base import CameraIntrinsics, Frame

__all__ = ["STAGES", "GraphConstructor", "GraphConstructorConfig", "SpaceMap", "UpdateStats"]

STAGES = ("backproject", "memory", "associate", "relations", "voxel", "obstruction")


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
    # This frame's confident detections with their world points (what `observe` gives),
    # for callers that also want the frame's objects without graph memory.
    observations: tuple[Observation, ...] = ()

    @property
    def total_ms(self) -> float:
        return float(sum(self.timings_ms.values()))


@dataclass
class _Touched:
    """The nodes association and fusion made or changed in one update, in order."""

    created: list[NodeId] = field(default_factory=list)
    fused: list[NodeId] = field(default_factory=list)
    moved: list[NodeId] = field(default_factory=list)


class _StageClock:
    """Milliseconds per stage of one update, each stage from the end of the previous one."""

    def __init__(self) -> None:
        self.timings_ms: dict[str, float] = dict.fromkeys(STAGES, 0.0)
        self._start = time.perf_counter()

    def lap(self, stage: str) -> None:
        now = time.perf_counter()
        self.timings_ms[stage] = (now - self._start) * 1e3
        self._start = now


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
        self._tracks = Tracks(self.graph, self.config.association_voxel_m)
        self._carver = Carver(self.graph, self._tracks, self.config)
        self._associator = Associator(self.graph, self._tracks, self.config)
        self._fusion = Fusion(self.graph, self._tracks, self.config)
        self._interactions = InteractionTracker(self.graph, self.config)
        self._relations = RelationUpkeep(self.graph, self.config.relations)

    # -- public API ----------------------------------------------------------------------
    def notify_action(self, skill: Skill | str, node_id: NodeId) -> None:
        """Tell the constructor a skill acted on `node_id`; call it before the next update.

        New objects that appear within the next few updates near that node get the skill's
        relation to it (`Skill.reveals`: open/flip -> inside, lift/sit -> under, push ->
        behind); the node and its parts may move, and a same-label detection near them
        updates them instead of making a duplicate. The acted-on node (and its owner) is
        marked explored. A skill name parses as `Skill.parse` does; an unknown one, or an
        unknown node, raises `PerceptionError` naming the valid ones.
        """
        self._interactions.notify(skill, node_id)

    def observe(
        self, frame: Frame, world_T_camera: ArrayLike, detections: Sequence[Detection]
    ) -> list[Observation]:
        """This frame's confident detections with their world points; no graph change.

        The first stage of `update` (whose `UpdateStats.observations` hold the same), for
        callers that want the frame's objects in 3-D without graph memory. Bad input raises
        `PerceptionError`.
        """
        return observe(frame, world_T_camera, detections, self.config)

    def update(
        self,
        frame: Frame,
        world_T_camera: ArrayLike,
        detections: Sequence[Detection],
    ) -> UpdateStats:
        """Fuse one observation into the graph; `world_T_camera` from the pose estimator."""
        pose = finite_pose(world_T_camera, "world_T_camera", PerceptionError)
        frame = frame.sanitized()
        clock = _StageClock()
        observations = self.observe(frame, pose, detections)  # raises before any change
        self.update_count += 1
        clock.lap("backproject")

        removed = self._forget_stale(frame, pose)
        clock.lap("memory")

        touched = self._associate_and_fuse(observations, pose)
        merged = self._merge_duplicates(touched)
        clock.lap("associate")

        self._interactions.assign_parents(touched.created)
        self._relations.update(self._interactions.parents)
        self._interactions.tick()
        clock.lap("relations")

        if self.space_map is not None:
            self.space_map.integrate(frame.depth_m, frame.intrinsics, pose)
            clock.lap("voxel")
            self._rescore_obstructions(pose)
            clock.lap("obstruction")

        gone = set(merged) | set(removed)
        return UpdateStats(
            timings_ms=clock.timings_ms,
            num_detections=len(keep_confident(detections, self.config.min_score)),
            created=tuple(i for i in touched.created if i not in gone),
            fused=tuple(dict.fromkeys(i for i in touched.fused if i not in gone)),
            moved=tuple(dict.fromkeys(i for i in touched.moved if i not in gone)),
            merged=tuple(merged),
            removed=tuple(removed),
            observations=tuple(observations),
        )

    def interaction_parent(self, node_id: NodeId) -> tuple[NodeId, Relation] | None:
        """The interaction-driven edge recorded for a node, if any."""
        return self._interactions.parent_of(node_id)

    def summary(self) -> dict[str, Any]:
        return {"updates": self.update_count, **self.graph.summary()}

    # -- stages ----------------------------------------------------------------------------
    def _forget_stale(self, frame: Frame, pose: NDArray[np.float64]) -> list[NodeId]:
        if not self.config.carve_stale_points:
            return []
        moving = self._interactions.moving()
        removed = self._carver.carve(frame.depth_m, frame.intrinsics, pose, moving)
        self._interactions.forget(removed)
        return removed

    def _associate_and_fuse(
        self, observations: Sequence[Observation], pose: NDArray[np.float64]
    ) -> _Touched:
        touched = _Touched()
        for observation in observations:
            association = self._associator.associate(observation, self._interactions.pending)
            node_id = self._fusion.apply(observation, association, pose, self.update_count)
            if association.kind is AssociationKind.NEW:
                touched.created.append(node_id)
            elif association.kind is AssociationKind.FUSE:
                touched.fused.append(node_id)
            else:
                touched.moved.append(node_id)
                self._interactions.mark_moved(node_id)
        return touched

    def _merge_duplicates(self, touched: _Touched) -> list[NodeId]:
        merges = self._fusion.merge_duplicates({*touched.created, *touched.fused, *touched.moved})
        for merge in merges:
            self._interactions.merged(merge.kept, merge.gone)
            self._relations.merged(merge.kept, merge.gone)
        return [merge.gone for merge in merges]

    def _rescore_obstructions(self, pose: NDArray[np.float64]) -> None:
        assert self.space_map is not None
        self.space_map.update_obstructions(self.graph, pose[:3, 3])
        if self.config.explored_clears_obstruction:
            # The paper: once a skill explored a node it is no longer an obstruction,
            # even if some of its hidden space stays unseen (score and volume stay).
            for node in self.graph.non_root_nodes():
                if node.explored:
                    node.obstruction = False
