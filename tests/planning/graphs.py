"""Hand-built graphs of the five task families and the household scene, and a stand-in
for skill execution (the target and what it opens stop being obstructions)."""

from __future__ import annotations

from typing import Any

from curiousbot.graph import ObjectGraph, ObjectNode, Relation
from curiousbot.planning import ExecutedStep, PlanStep


def build(entries: list[dict[str, Any]]) -> ObjectGraph:
    """Nodes as dicts: id, label, xyz, optional parent/relation/obstruction/explored."""
    graph = ObjectGraph()
    for e in entries:
        node = ObjectNode(
            id=e["id"],
            label=e["label"],
            centroid=e.get("xyz"),
            obstruction=e.get("obstruction", False),
            explored=e.get("explored", False),
        )
        graph.add_node(node, e.get("parent"), e.get("relation", Relation.ON))
    return graph


def execute(graph: ObjectGraph, step: PlanStep) -> ExecutedStep:
    """Mark the target and everything it is a part of explored, as the agent does."""
    assert step.node_id is not None
    stack = [step.node_id]
    while stack:
        node = graph.node(stack.pop())
        node.explored = True
        node.obstruction = False
        stack += [p for p, rel in graph.parents(node.id) if rel is Relation.OF]
    return ExecutedStep(step, success=True)


def flip_boxes() -> ObjectGraph:
    return build(
        [
            {"id": 1, "label": "box", "xyz": (1.5, 0.5, 0.1), "obstruction": True},
            {"id": 2, "label": "box", "xyz": (0.8, -0.4, 0.1), "obstruction": True},
            {"id": 3, "label": "ball", "xyz": (-1.0, 1.0, 0.05)},
        ]
    )


def open_drawers() -> ObjectGraph:
    entries: list[dict[str, Any]] = [
        {"id": 1, "label": "drawer_unit", "xyz": (1.8, 0.0, 0.4), "obstruction": True},
    ]
    for i, z in enumerate((0.2, 0.45, 0.7)):
        drawer, handle = 2 + 2 * i, 3 + 2 * i
        entries.append(
            {
                "id": drawer,
                "label": "drawer",
                "xyz": (1.6, 0.0, z),
                "parent": 1,
                "relation": Relation.OF,
            }
        )
        entries.append(
            {
                "id": handle,
                "label": "handle",
                "xyz": (1.55, 0.05 * i, z),
                "parent": drawer,
                "relation": Relation.OF,
            }
        )
    return build(entries)


def check_underneath() -> ObjectGraph:
    return build(
        [
            {"id": 1, "label": "table", "xyz": (1.4, 1.0, 0.35), "obstruction": True},
            {"id": 2, "label": "cup", "xyz": (1.4, 1.1, 0.75), "parent": 1},
        ]
    )


def push_boxes() -> ObjectGraph:
    return build(
        [
            {"id": 1, "label": "large_box", "xyz": (1.2, -1.0, 0.3), "obstruction": True},
            {"id": 2, "label": "large_box", "xyz": (2.0, 1.0, 0.3), "obstruction": True},
        ]
    )


def lift_cloth() -> ObjectGraph:
    return build(
        [
            {"id": 1, "label": "cloth", "xyz": (1.0, 0.3, 0.02), "obstruction": True},
            {"id": 2, "label": "cloth", "xyz": (1.0, -1.2, 0.02), "obstruction": True},
            {"id": 3, "label": "blanket", "xyz": (-1.0, -1.0, 0.01)},
        ]
    )


def household() -> ObjectGraph:
    """Sofa, shelf, a table with a cup, a cabinet (two doors) behind a chair, a cloth."""
    return build(
        [
            {"id": 1, "label": "sofa", "xyz": (-1.2, 1.5, 0.4), "obstruction": True},
            {"id": 2, "label": "shelf", "xyz": (-1.4, -1.5, 0.9)},
            {"id": 3, "label": "table", "xyz": (0.9, 1.2, 0.35), "obstruction": True},
            {"id": 4, "label": "cup", "xyz": (0.9, 1.2, 0.75), "parent": 3},
            {"id": 5, "label": "chair", "xyz": (1.0, -0.6, 0.45), "obstruction": True},
            {
                "id": 6,
                "label": "cabinet",
                "xyz": (1.9, -0.6, 0.45),
                "obstruction": True,
                "parent": 5,
                "relation": Relation.BEHIND,
            },
            {
                "id": 7,
                "label": "door",
                "xyz": (1.7, -0.8, 0.45),
                "parent": 6,
                "relation": Relation.OF,
            },
            {
                "id": 8,
                "label": "handle",
                "xyz": (1.68, -0.65, 0.6),
                "parent": 7,
                "relation": Relation.OF,
            },
            {
                "id": 9,
                "label": "door",
                "xyz": (1.7, -0.4, 0.45),
                "parent": 6,
                "relation": Relation.OF,
            },
            {
                "id": 10,
                "label": "handle",
                "xyz": (1.68, -0.55, 0.6),
                "parent": 9,
                "relation": Relation.OF,
            },
            {"id": 11, "label": "cloth", "xyz": (-0.3, -1.8, 0.02), "obstruction": True},
        ]
    )
