"""The object graph drawn as a tree (inline SVG): nodes, relations, obstruction marks.

The layout is the depth-first tree of `ObjectGraph.dfs` read left to right: the root on
the left, each level one column further right, leaves one row each in DFS order and every
parent centered beside its children. Edges carry their relation (`on`, `of`, `inside`,
...); an edge to a node already placed under another parent is drawn dashed. A node that
is an obstruction has a thick red border and a red `obstruction` tag, an explored node a
green fill. The SVG is plain text for a self-contained HTML page (no script).
"""

from __future__ import annotations

import html
from dataclasses import dataclass

from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph

BOX_W, BOX_H = 168, 36
COLUMN_W, ROW_H = 232, 46
MARGIN = 12
COLORS = {
    "root": "#e4e4e0",
    "explored": "#d6eed2",
    "unexplored": "#ffffff",
    "border": "#5a5a5a",
    "obstruction": "#c0282d",
    "edge": "#7a7a7a",
}


@dataclass
class _Place:
    x: float
    y: float


def _layout(
    graph: ObjectGraph,
) -> tuple[dict[NodeId, _Place], list[tuple[NodeId, NodeId, str, bool]]]:
    """Positions (box top-left corners) and edges (parent, child, relation, extra)."""
    children: dict[NodeId, list[tuple[NodeId, str]]] = {}
    extra: list[tuple[NodeId, NodeId, str, bool]] = []
    depth: dict[NodeId, int] = {}
    order: list[NodeId] = []
    for visit in graph.dfs():
        node_id = visit.node.id
        if visit.repeated:
            assert visit.parent is not None and visit.relation is not None
            extra.append((visit.parent, node_id, visit.relation.value, True))
            continue
        depth[node_id] = visit.depth
        order.append(node_id)
        if visit.parent is not None and visit.relation is not None:
            children.setdefault(visit.parent, []).append((node_id, visit.relation.value))
    places: dict[NodeId, _Place] = {}
    next_row = 0

    def place(node_id: NodeId) -> float:
        nonlocal next_row
        kids = children.get(node_id, [])
        if kids:
            rows = [place(child) for child, _ in kids]
            row = (rows[0] + rows[-1]) / 2.0
        else:
            row = float(next_row)
            next_row += 1
        places[node_id] = _Place(MARGIN + depth[node_id] * COLUMN_W, MARGIN + row * ROW_H)
        return row

    if order:
        place(order[0])
    edges = [
        (parent, child, relation, False)
        for parent, kids in children.items()
        for child, relation in kids
    ]
    return places, edges + extra


def _curve(a: _Place, b: _Place) -> tuple[str, float, float, str]:
    """An S-curve from the right of box a to the left of box b, and where its relation
    goes: just before box b (one row per child, so siblings' labels never overlap)."""
    x0, y0 = a.x + BOX_W, a.y + BOX_H / 2
    x1, y1 = b.x, b.y + BOX_H / 2
    if x1 <= x0:  # an extra edge going back left: leave from the bottom instead
        x0, y0 = a.x + BOX_W / 2, a.y + BOX_H
        x1, y1 = b.x + BOX_W / 2, b.y
        mx = (x0 + x1) / 2
        path = f"M{x0:.1f},{y0:.1f} C{x0:.1f},{y1:.1f} {x1:.1f},{y0:.1f} {x1:.1f},{y1:.1f}"
        return path, mx, (y0 + y1) / 2, "middle"
    mx = (x0 + x1) / 2
    path = f"M{x0:.1f},{y0:.1f} C{mx:.1f},{y0:.1f} {mx:.1f},{y1:.1f} {x1:.1f},{y1:.1f}"
    return path, x1 - 4, y1, "end"


def graph_svg(graph: ObjectGraph, title: str = "object graph") -> str:
    """The graph as an `<svg>` element (see the module docstring)."""
    e = html.escape
    places, edges = _layout(graph)
    width = MARGIN * 2 + max((p.x for p in places.values()), default=0) + BOX_W
    height = MARGIN * 2 + max((p.y for p in places.values()), default=0) + BOX_H
    parts = [
        f"<svg xmlns='http://www.w3.org/2000/svg' class='graph-tree' role='img' "
        f"width='{width:.0f}' height='{height:.0f}' viewBox='0 0 {width:.0f} {height:.0f}' "
        f"font-family='system-ui,sans-serif' font-size='12'><title>{e(title)}</title>"
    ]
    for parent, child, relation, dashed in edges:
        if parent not in places or child not in places:
            continue
        path, lx, ly, anchor = _curve(places[parent], places[child])
        dash = " stroke-dasharray='5,4'" if dashed else ""
        parts.append(
            f"<path d='{path}' fill='none' stroke='{COLORS['edge']}' stroke-width='1.4'{dash}/>"
            f"<text x='{lx:.1f}' y='{ly - 3:.1f}' text-anchor='{anchor}' fill='#555' "
            f"font-size='10' class='relation'>{e(relation)}</text>"
        )
    for node in graph:
        place = places.get(node.id)
        if place is None:
            continue
        is_root = node.id == graph.root_id
        fill = COLORS["root"] if is_root else COLORS["explored" if node.explored else "unexplored"]
        border = COLORS["obstruction"] if node.obstruction else COLORS["border"]
        stroke = 3.0 if node.obstruction else 1.2
        label = f"{node.label} ({node.id})"
        if len(label) > 26:
            label = label[:25] + "…"
        state = "" if is_root else ("explored" if node.explored else "unexplored")
        parts.append(
            f"<g class='node{' obstruction' if node.obstruction else ''}'>"
            f"<title>{e(f'{node.label} (id={node.id})')} {state}"
            f"{' [obstruction]' if node.obstruction else ''}</title>"
            f"<rect x='{place.x:.1f}' y='{place.y:.1f}' width='{BOX_W}' height='{BOX_H}' "
            f"rx='6' fill='{fill}' stroke='{border}' stroke-width='{stroke}'/>"
            f"<text x='{place.x + 8:.1f}' y='{place.y + 15:.1f}' font-weight='600'>"
            f"{e(label)}</text>"
        )
        if node.obstruction:
            parts.append(
                f"<text x='{place.x + 8:.1f}' y='{place.y + 29:.1f}' fill='{COLORS['obstruction']}'"
                f" font-size='10'>⚠ obstruction</text>"
            )
        elif state:
            parts.append(
                f"<text x='{place.x + 8:.1f}' y='{place.y + 29:.1f}' fill='#666' font-size='10'>"
                f"{state}</text>"
            )
        parts.append("</g>")
    parts.append("</svg>")
    return "".join(parts)
