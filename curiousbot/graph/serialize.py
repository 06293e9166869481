"""Depth-first text serialization of the graph for the task planner (paper, Sec. III-C).

Format (documented in docs/serialization.md), one line per visit, two spaces of indent
per depth level:

    [0] room (id=root)
      [1] cabinet (id=3) on room(id=root) [obstruction] unexplored
        [2] handle (id=4) of cabinet(id=3) unexplored

A node reached through a second parent is printed once more as a reference line ending
in `(see above)`, without its children. Labels and ids are one line of safe text (no
line breaks, brackets or colons: `safe_text`, enforced by `ObjectNode`), so the text has
exactly one line per visit and no label can forge a line or a marker.
"""

from __future__ import annotations

from collections.abc import Callable

from curiousbot.graph.node import ObjectNode
from curiousbot.graph.object_graph import ObjectGraph

ActionsFn = Callable[[ObjectNode], list[str]]


def format_node(node: ObjectNode) -> str:
    return f"{node.label} (id={node.id})"


def serialize(graph: ObjectGraph, actions: ActionsFn | None = None, indent: str = "  ") -> str:
    """The graph as DFS text, children in id order; `actions` adds `actions: ...`."""
    lines: list[str] = []
    for visit in graph.dfs():
        node = visit.node
        parts = [f"{indent * visit.depth}[{visit.depth}] {format_node(node)}"]
        if visit.parent is not None and visit.relation is not None:
            parent = graph.node(visit.parent)
            parts.append(f"{visit.relation.value} {parent.label}(id={parent.id})")
        if visit.repeated:
            parts.append("(see above)")
            lines.append(" ".join(parts))
            continue
        if visit.depth > 0:
            if node.obstruction:
                parts.append("[obstruction]")
            parts.append("explored" if node.explored else "unexplored")
            if actions is not None:
                names = actions(node)
                if names:
                    parts.append("actions: " + ", ".join(names))
        lines.append(" ".join(parts))
    return "\n".join(lines) + "\n"
