"""The relational object graph: model, JSON io, DFS serialization and metrics."""

from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.object_graph import ROOT_ID, ROOT_LABEL, Edge, ObjectGraph, Visit
from curiousbot.graph.relation import Relation
from curiousbot.graph.serialize import serialize

__all__ = [
    "ROOT_ID",
    "ROOT_LABEL",
    "Edge",
    "NodeId",
    "ObjectGraph",
    "ObjectNode",
    "Relation",
    "Visit",
    "serialize",
]
