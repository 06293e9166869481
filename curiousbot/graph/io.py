"""JSON save and load of an `ObjectGraph` (format in docs/graph-format.md).

Points are stored compactly as base64 of little-endian float32 (exact round trip); plain
lists of [x, y, z] are accepted on load. Unknown node fields are kept in the node's
`attributes`; unknown top-level fields are ignored. Malformed input raises
`GraphFormatError` naming the field.
"""

from __future__ import annotations

import base64
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, StrictBool, StrictInt, ValidationError

from curiousbot.errors import GraphError, GraphFormatError
from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.relation import Relation

FORMAT_NAME = "curiousbot.graph"
FORMAT_VERSION = 1

JsonId = StrictInt | str
Vector3 = tuple[float, float, float]


class _PointsModel(BaseModel):
    model_config = ConfigDict(extra="ignore")
    dtype: str = "float32"
    shape: tuple[StrictInt, StrictInt]
    data: str


class _NodeModel(BaseModel):
    model_config = ConfigDict(extra="allow")
    id: JsonId
    label: str = Field(min_length=1)
    score: float = 1.0
    obstruction: StrictBool = False
    obstruction_score: float = 0.0
    unknown_volume_m3: float = 0.0
    explored: StrictBool = False
    num_observations: StrictInt = 1
    bounds_min: Vector3 | None = None
    bounds_max: Vector3 | None = None
    centroid: Vector3 | None = None
    normal: Vector3 | None = None
    points: _PointsModel | list[Vector3] | None = None
    attributes: dict[str, Any] = Field(default_factory=dict)


class _EdgeModel(BaseModel):
    model_config = ConfigDict(extra="allow")
    parent: JsonId
    child: JsonId
    relation: str


class _GraphModel(BaseModel):
    model_config = ConfigDict(extra="ignore")
    root: JsonId
    nodes: list[_NodeModel]
    edges: list[_EdgeModel] = Field(default_factory=list)


def _encode_points(points: np.ndarray) -> dict[str, Any]:
    data = np.ascontiguousarray(points, dtype="<f4")
    return {
        "dtype": "float32",
        "shape": list(data.shape),
        "data": base64.b64encode(data.tobytes()).decode(),
    }


def _decode_points(model: _PointsModel | list[Vector3] | None, where: str) -> np.ndarray:
    if model is None:
        return np.zeros((0, 3), dtype=np.float32)
    if isinstance(model, list):
        return np.asarray(model, dtype=np.float32).reshape(-1, 3)
    if model.dtype != "float32":
        raise GraphFormatError(f"{where}.points.dtype: expected 'float32', got {model.dtype!r}")
    rows, cols = model.shape
    if cols != 3 or rows < 0:
        raise GraphFormatError(f"{where}.points.shape: expected [N, 3], got {list(model.shape)}")
    try:
        raw = base64.b64decode(model.data, validate=True)
    except ValueError as exc:
        raise GraphFormatError(f"{where}.points.data: not valid base64 ({exc})") from None
    if len(raw) != rows * 3 * 4:
        raise GraphFormatError(
            f"{where}.points.data: {len(raw)} bytes do not hold {rows}x3 float32 values"
        )
    return np.frombuffer(raw, dtype="<f4").reshape(rows, 3).astype(np.float32)


def _array(value: Vector3 | None) -> np.ndarray | None:
    return None if value is None else np.asarray(value, dtype=np.float64)


def _vector(value: Any) -> list[float] | None:
    return None if value is None else [float(v) for v in value]


def graph_to_dict(graph: ObjectGraph) -> dict[str, Any]:
    """The graph as a JSON-ready dict."""
    nodes = []
    for node in graph:
        entry: dict[str, Any] = {
            "id": node.id,
            "label": node.label,
            "score": float(node.score),
            "obstruction": bool(node.obstruction),
            "obstruction_score": float(node.obstruction_score),
            "unknown_volume_m3": float(node.unknown_volume_m3),
            "explored": bool(node.explored),
            "num_observations": int(node.num_observations),
        }
        for name in ("bounds_min", "bounds_max", "centroid", "normal"):
            value = getattr(node, name)
            if value is not None:
                entry[name] = _vector(value)
        if len(node.points):
            entry["points"] = _encode_points(node.points)
        if node.attributes:
            entry["attributes"] = node.attributes
        nodes.append(entry)
    edges = [
        {"parent": e.parent, "child": e.child, "relation": e.relation.value} for e in graph.edges()
    ]
    return {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "root": graph.root_id,
        "nodes": nodes,
        "edges": edges,
    }


def _field_path(loc: tuple[Any, ...]) -> str:
    path = ""
    for part in loc:
        if isinstance(part, int):
            path += f"[{part}]"
        elif part in ("str", "int", "list[tuple[float, float, float]]", "_PointsModel"):
            continue  # union branch names pydantic adds
        else:
            path += f".{part}" if path else str(part)
    return path or "<top level>"


def graph_from_dict(data: Any) -> ObjectGraph:
    """Build a graph from a parsed JSON document; raises `GraphFormatError`."""
    if not isinstance(data, dict):
        raise GraphFormatError(f"<top level>: expected a JSON object, got {type(data).__name__}")
    try:
        model = _GraphModel.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        raise GraphFormatError(f"{_field_path(first['loc'])}: {first['msg']}") from None

    by_id: dict[NodeId, tuple[int, _NodeModel]] = {}
    for index, node_model in enumerate(model.nodes):
        if node_model.id in by_id:
            raise GraphFormatError(f"nodes[{index}].id: duplicate node id {node_model.id!r}")
        by_id[node_model.id] = (index, node_model)
    if model.root not in by_id:
        raise GraphFormatError(f"root: no node with id {model.root!r}")

    def build(index: int, m: _NodeModel) -> ObjectNode:
        where = f"nodes[{index}]"
        attributes = dict(m.attributes)
        attributes.update(m.model_extra or {})
        try:
            return ObjectNode(
                id=m.id,
                label=m.label,
                score=m.score,
                points=_decode_points(m.points, where),
                bounds_min=_array(m.bounds_min),
                bounds_max=_array(m.bounds_max),
                centroid=_array(m.centroid),
                normal=_array(m.normal),
                obstruction=m.obstruction,
                obstruction_score=m.obstruction_score,
                unknown_volume_m3=m.unknown_volume_m3,
                explored=m.explored,
                num_observations=m.num_observations,
                attributes=attributes,
            )
        except ValueError as exc:
            raise GraphFormatError(f"{where}: {exc}") from None

    root_index, root_model = by_id[model.root]
    graph = ObjectGraph(root=build(root_index, root_model))
    for node_id, (index, node_model) in by_id.items():
        if node_id != model.root:
            graph.add_node(build(index, node_model))
    for index, edge in enumerate(model.edges):
        where = f"edges[{index}]"
        for end in ("parent", "child"):
            if getattr(edge, end) not in by_id:
                raise GraphFormatError(f"{where}.{end}: no node with id {getattr(edge, end)!r}")
        relation = Relation.parse(edge.relation, where=f"{where}.relation")
        try:
            graph.add_edge(edge.parent, edge.child, relation)
        except GraphError as exc:
            raise GraphFormatError(f"{where}: {exc}") from None
    return graph


def save_graph(graph: ObjectGraph, path: str | Path) -> Path:
    """Write the graph as JSON atomically (a crash never leaves half a file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(graph_to_dict(graph), indent=1)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text + "\n")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def load_graph(path: str | Path) -> ObjectGraph:
    """Read a graph JSON file; every problem raises `GraphFormatError` naming the file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise GraphFormatError(f"{path}: file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise GraphFormatError(f"{path}: cannot read ({exc})") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise GraphFormatError(f"{path}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    try:
        return graph_from_dict(data)
    except GraphFormatError as exc:
        raise GraphFormatError(f"{path}: {exc}") from None
