"""The actionable 3D relational object graph: nodes, directed relations, traversal."""

from __future__ import annotations

import copy
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import networkx as nx

from curiousbot.errors import GraphError
from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.relation import Relation

ROOT_ID = "root"
ROOT_LABEL = "room"


def id_sort_key(node_id: NodeId) -> tuple[int, int, str]:
    """Sort key putting int ids first in numeric order, then str ids alphabetically."""
    if isinstance(node_id, int):
        return (0, node_id, "")
    return (1, 0, node_id)


@dataclass(frozen=True)
class Edge:
    """A directed edge: `child` is `relation` `parent` (a cup `on` a table)."""

    parent: NodeId
    child: NodeId
    relation: Relation


@dataclass(frozen=True)
class Visit:
    """One step of a depth-first traversal."""

    node: ObjectNode
    depth: int
    parent: NodeId | None
    relation: Relation | None
    repeated: bool  # the node was already visited through another parent


class ObjectGraph:
    """A rooted DAG of `ObjectNode`s with one relation per (parent, child) pair.

    Invariants: the root (the room) exists and cannot be removed; there are no cycles;
    every other node has at least one parent, and hangs `on` the root only when it has
    no other parent (edits that orphan a node re-hang it on the root); no two ids print
    alike (int 1 and str "1" would both read `id=1` in the serialized text).
    """

    def __init__(self, root: ObjectNode | None = None) -> None:
        root = root if root is not None else ObjectNode(id=ROOT_ID, label=ROOT_LABEL)
        self.root_id: NodeId = root.id
        self._nodes: dict[NodeId, ObjectNode] = {root.id: root}
        self._printed: dict[str, NodeId] = {str(root.id): root.id}
        self._edges = nx.DiGraph()
        self._edges.add_node(root.id)

    # -- access ----------------------------------------------------------------------
    @property
    def root(self) -> ObjectNode:
        return self._nodes[self.root_id]

    def node(self, node_id: NodeId) -> ObjectNode:
        """The node with this id; the error lists a few valid ids."""
        try:
            return self._nodes[node_id]
        except KeyError:
            known = ", ".join(repr(i) for i in sorted(self._nodes, key=id_sort_key)[:10])
            raise GraphError(f"no node with id {node_id!r}; known ids: {known}") from None

    def __contains__(self, node_id: object) -> bool:
        return node_id in self._nodes

    def __len__(self) -> int:
        return len(self._nodes)

    def __iter__(self) -> Iterator[ObjectNode]:
        for node_id in sorted(self._nodes, key=id_sort_key):
            yield self._nodes[node_id]

    @property
    def nodes(self) -> list[ObjectNode]:
        """All nodes, root included, sorted by id."""
        return list(self)

    def non_root_nodes(self) -> list[ObjectNode]:
        return [n for n in self if n.id != self.root_id]

    def edges(self) -> list[Edge]:
        """All edges sorted by (child, parent) id."""
        result = [
            Edge(parent, child, data["relation"])
            for parent, child, data in self._edges.edges(data=True)
        ]
        return sorted(result, key=lambda e: (id_sort_key(e.child), id_sort_key(e.parent)))

    def children(self, node_id: NodeId) -> list[tuple[NodeId, Relation]]:
        """(child id, relation) pairs sorted by child id."""
        self.node(node_id)
        items = [
            (c, self._edges.edges[node_id, c]["relation"]) for c in self._edges.successors(node_id)
        ]
        return sorted(items, key=lambda item: id_sort_key(item[0]))

    def parents(self, node_id: NodeId) -> list[tuple[NodeId, Relation]]:
        """(parent id, relation) pairs sorted by parent id."""
        self.node(node_id)
        items = [
            (p, self._edges.edges[p, node_id]["relation"])
            for p in self._edges.predecessors(node_id)
        ]
        return sorted(items, key=lambda item: id_sort_key(item[0]))

    def relation(self, parent: NodeId, child: NodeId) -> Relation | None:
        if self._edges.has_edge(parent, child):
            return self._edges.edges[parent, child]["relation"]
        return None

    def labels(self) -> dict[NodeId, str]:
        return {node_id: node.label for node_id, node in self._nodes.items()}

    def next_id(self) -> int:
        """A fresh integer id (one above the largest int id in use)."""
        ints = [i for i in self._nodes if isinstance(i, int)]
        return max(ints, default=0) + 1

    # -- edits -----------------------------------------------------------------------
    def add_node(
        self,
        node: ObjectNode,
        parent: NodeId | None = None,
        relation: Relation | str = Relation.ON,
    ) -> ObjectNode:
        """Add `node` as a child of `parent` (the root when None)."""
        if node.id in self._nodes:
            raise GraphError(f"a node with id {node.id!r} already exists")
        twin = self._printed.get(str(node.id))
        if twin is not None:
            raise GraphError(
                f"node id {node.id!r} prints like the existing id {twin!r} (id={twin});"
                " ids must differ as text, not only in type"
            )
        parent_id = self.root_id if parent is None else parent
        self.node(parent_id)
        self._nodes[node.id] = node
        self._printed[str(node.id)] = node.id
        self._edges.add_node(node.id)
        self._link(parent_id, node.id, Relation.parse(relation))
        return node

    def add_edge(self, parent: NodeId, child: NodeId, relation: Relation | str) -> None:
        """Add (or re-label) the edge parent -> child; drops the child's root edge."""
        self._check_edge(parent, child)
        self._link(parent, child, Relation.parse(relation))
        if parent != self.root_id and self._edges.has_edge(self.root_id, child):
            self._edges.remove_edge(self.root_id, child)

    def set_parent(self, child: NodeId, parent: NodeId, relation: Relation | str) -> None:
        """Make `parent` the only parent of `child`."""
        self._check_edge(parent, child)
        for old_parent in list(self._edges.predecessors(child)):
            self._edges.remove_edge(old_parent, child)
        self._link(parent, child, Relation.parse(relation))

    def remove_edge(self, parent: NodeId, child: NodeId) -> None:
        if not self._edges.has_edge(parent, child):
            raise GraphError(f"no edge {parent!r} -> {child!r}")
        self._edges.remove_edge(parent, child)
        self._rehang(child)

    def remove_node(self, node_id: NodeId) -> ObjectNode:
        """Remove a node; its orphaned children hang from the root."""
        if node_id == self.root_id:
            raise GraphError("the root node cannot be removed")
        node = self.node(node_id)
        children = list(self._edges.successors(node_id))
        self._edges.remove_node(node_id)
        del self._nodes[node_id]
        del self._printed[str(node_id)]
        for child in children:
            self._rehang(child)
        return node

    def fuse(self, keep: NodeId, other: NodeId) -> ObjectNode:
        """Merge node `other` into `keep`: points, score, observations, state and edges."""
        if keep == other:
            raise GraphError(f"cannot fuse node {keep!r} with itself")
        if other == self.root_id:
            raise GraphError("the root node cannot be fused into another node")
        kept, gone = self.node(keep), self.node(other)
        kept.merge_points(gone.points)
        kept.score = max(kept.score, gone.score)
        kept.num_observations += gone.num_observations
        kept.explored = kept.explored or gone.explored
        kept.obstruction = kept.obstruction and gone.obstruction
        for key, value in gone.attributes.items():
            kept.attributes.setdefault(key, value)
        for parent, relation in self.parents(other):
            self._link_if_new(parent, keep, relation)
        for child, relation in self.children(other):
            self._link_if_new(keep, child, relation)
        self.remove_node(other)
        self._drop_redundant_root_edge(keep)
        return kept

    def copy(self) -> ObjectGraph:
        return copy.deepcopy(self)

    # -- traversal -------------------------------------------------------------------
    def dfs(self, start: NodeId | None = None) -> Iterator[Visit]:
        """Depth-first traversal with an explicit stack, children in id order.

        A node reachable through several parents is visited in full the first time and
        yielded again with `repeated=True` (children not expanded) after that.
        """
        start_id = self.root_id if start is None else start
        stack: list[tuple[NodeId, int, NodeId | None, Relation | None]] = [
            (start_id, 0, None, None)
        ]
        seen: set[NodeId] = set()
        while stack:
            node_id, depth, parent, relation = stack.pop()
            repeated = node_id in seen
            yield Visit(self._nodes[node_id], depth, parent, relation, repeated)
            if repeated:
                continue
            seen.add(node_id)
            for child, child_relation in reversed(self.children(node_id)):
                stack.append((child, depth + 1, node_id, child_relation))

    def topological_order(self) -> list[NodeId]:
        """Every node id, root first, each after all its parents; iterative, O(V + E).

        Kahn's algorithm with a stack, children in id order: a node's children come right
        after it wherever their other parents allow (the GED search matches a child right
        after its parent; the rule planner propagates what hides a node top-down).
        """
        waiting = {node_id: self._edges.in_degree(node_id) for node_id in self._nodes}
        stack = [self.root_id]
        order: list[NodeId] = []
        while stack:
            node_id = stack.pop()
            order.append(node_id)
            for child, _ in reversed(self.children(node_id)):
                waiting[child] -= 1
                if waiting[child] == 0:
                    stack.append(child)
        return order

    def depth(self, node_id: NodeId) -> int:
        """Length of the shortest path from the root."""
        return nx.shortest_path_length(self._edges, self.root_id, node_id)

    def to_networkx(self) -> nx.DiGraph:
        """A copy as a networkx DiGraph (node attribute `label`, edge attribute `relation`)."""
        graph = nx.DiGraph()
        for node in self:
            graph.add_node(node.id, label=node.label)
        for edge in self.edges():
            graph.add_edge(edge.parent, edge.child, relation=edge.relation.value)
        return graph

    def __repr__(self) -> str:
        nodes = ", ".join(f"{n.id!r}:{n.label}" for n in self)
        edges = ", ".join(f"{e.parent!r}-{e.relation.value}->{e.child!r}" for e in self.edges())
        return f"ObjectGraph(nodes=[{nodes}], edges=[{edges}])"

    def summary(self) -> dict[str, Any]:
        return {"nodes": len(self), "edges": self._edges.number_of_edges(), "root": self.root_id}

    # -- internals -------------------------------------------------------------------
    def _check_edge(self, parent: NodeId, child: NodeId) -> None:
        self.node(parent)
        self.node(child)
        if child == self.root_id:
            raise GraphError("the root node cannot be a child")
        if parent == child:
            raise GraphError(f"an edge from node {parent!r} to itself is not allowed")
        if self._creates_cycle(parent, child):
            raise GraphError(f"edge {parent!r} -> {child!r} would create a cycle")

    def _creates_cycle(self, parent: NodeId, child: NodeId) -> bool:
        return parent == child or nx.has_path(self._edges, child, parent)

    def _link(self, parent: NodeId, child: NodeId, relation: Relation) -> None:
        self._edges.add_edge(parent, child, relation=relation)

    def _link_if_new(self, parent: NodeId, child: NodeId, relation: Relation) -> None:
        """Link unless the edge exists, is a self-loop or would close a cycle (used by fuse)."""
        if parent == child or self._edges.has_edge(parent, child):
            return
        if not self._creates_cycle(parent, child):
            self._link(parent, child, relation)

    def _rehang(self, node_id: NodeId) -> None:
        if node_id != self.root_id and self._edges.in_degree(node_id) == 0:
            self._link(self.root_id, node_id, Relation.ON)

    def _drop_redundant_root_edge(self, node_id: NodeId) -> None:
        if self._edges.has_edge(self.root_id, node_id) and self._edges.in_degree(node_id) > 1:
            self._edges.remove_edge(self.root_id, node_id)
