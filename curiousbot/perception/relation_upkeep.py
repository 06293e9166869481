"""Relation upkeep: every update, each node gets exactly one parent, by priority.

1. a part (`RelationConfig.part_parents`) is `of` its owner by the geometric rule
   (`relations.find_part_owner`); a part that moved off its owner's box (an opened drawer,
   a swung door) keeps the owner it had;
2. an object a skill revealed keeps its interaction parent (`interaction`);
3. an object standing on another is `on` it (`relations.find_support`);
4. the rest hang `on` the room; a node without geometry now keeps the parent it had.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping

from curiousbot.errors import GraphError
from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.relation import Relation
from curiousbot.perception.relations import (
    BoxTable,
    RelationConfig,
    find_part_owner,
    find_support,
)

log = logging.getLogger(__name__)


class RelationUpkeep:
    """Sets the graph's edges from the rules, remembering each part's last owner."""

    def __init__(self, graph: ObjectGraph, config: RelationConfig) -> None:
        self._graph = graph
        self._config = config
        self._part_owner: dict[NodeId, NodeId] = {}  # parts keep their owner when moved

    def update(self, interaction_parents: Mapping[NodeId, tuple[NodeId, Relation]]) -> None:
        graph = self._graph
        config = self._config
        table = BoxTable(graph.non_root_nodes())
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
            if desired is None and node.id in interaction_parents:
                parent, relation = interaction_parents[node.id]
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

    def merged(self, kept: NodeId, gone: NodeId) -> None:
        """Node `gone` was fused into node `kept`: parts it owned now belong to `kept`."""
        self._part_owner.pop(gone, None)
        for part, owner in list(self._part_owner.items()):
            if owner == gone:
                self._part_owner[part] = kept
