"""JSON save and load of an `ObjectGraph` (format in docs/graph-format.md).

Points are stored compactly as base64 of little-endian float32 (exact round trip); plain
lists of [x, y, z] are accepted on load. Unknown node fields are kept in the node's
`attributes`; unknown top-level fields are ignored. Malformed input raises
`GraphFormatError` naming the field: hostile input included (labels and ids that are not
one line of safe text, ids that print alike, a second edge between the same two nodes,
NaN, infinite or overflowing numbers, bounds_min above bounds_max, an unknown `format`
or `version`, duplicate keys, integers of more than 4300 digits, nesting deeper than
`MAX_NESTING`), files over `MAX_GRAPH_FILE_BYTES`.
"""

from __future__ import annotations

import base64
import json
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    FiniteFloat,
    StrictBool,
    StrictInt,
    ValidationError,
    ValidationInfo,
    field_validator,
)

from curiousbot.errors import GraphError, GraphFormatError
from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.graph.relation import Relation
from curiousbot.graph.safe_text import check_label, check_node_id, shown
from curiousbot.inputs import read_text
from curiousbot.outputs import write_text

FORMAT_NAME = "curiousbot.graph"
FORMAT_VERSION = 1
MAX_NESTING = 64
"""Deepest nesting of JSON arrays and objects a graph file may have (the format needs 5)."""

MAX_GRAPH_FILE_BYTES = 256 * 1024 * 1024
"""Largest graph file read (a path like /dev/zero would otherwise be read until memory runs
out; a graph of 100 nodes with the constructor's 40,000 points each is about 64 MB)."""

JsonId = Annotated[StrictInt | str, AfterValidator(check_node_id)]
Label = Annotated[str, AfterValidator(check_label)]
Vector3 = tuple[FiniteFloat, FiniteFloat, FiniteFloat]


class _PointsModel(BaseModel):
    model_config = ConfigDict(extra="ignore")
    dtype: str = "float32"
    shape: tuple[StrictInt, StrictInt]
    data: str


class _NodeModel(BaseModel):
    model_config = ConfigDict(extra="allow")
    id: JsonId
    label: Label
    score: FiniteFloat = 1.0
    obstruction: StrictBool = False
    obstruction_score: FiniteFloat = 0.0
    unknown_volume_m3: FiniteFloat = 0.0
    explored: StrictBool = False
    num_observations: StrictInt = 1
    bounds_min: Vector3 | None = None
    bounds_max: Vector3 | None = None
    centroid: Vector3 | None = None
    normal: Vector3 | None = None
    points: _PointsModel | list[Vector3] | None = None
    attributes: dict[str, Any] = Field(default_factory=dict)

    @field_validator("bounds_max")
    @classmethod
    def _ordered_bounds(cls, high: Vector3 | None, info: ValidationInfo) -> Vector3 | None:
        low = info.data.get("bounds_min")
        if high is not None and low is not None:
            for axis, a, b in zip("xyz", low, high, strict=True):
                if a > b:
                    raise ValueError(f"{list(high)} lies below bounds_min {list(low)} on {axis}")
        return high


class _EdgeModel(BaseModel):
    model_config = ConfigDict(extra="allow")
    parent: JsonId
    child: JsonId
    relation: str


class _GraphModel(BaseModel):
    model_config = ConfigDict(extra="ignore")
    format: str | None = None
    version: StrictInt | None = None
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
        values = np.asarray(model, dtype=np.float64).reshape(-1, 3)
        too_large = np.abs(values) > np.finfo(np.float32).max
        if too_large.any():
            row, axis = (int(i) for i in np.argwhere(too_large)[0])
            raise GraphFormatError(
                f"{where}.points[{row}][{axis}]: {values[row, axis]:g} does not fit a float32"
                " (points are stored as float32: |value| <= 3.4e38)"
            )
        return values.astype(np.float32)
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
    points = np.frombuffer(raw, dtype="<f4").reshape(rows, 3).astype(np.float32)
    if not np.isfinite(points).all():
        raise GraphFormatError(f"{where}.points.data: holds NaN or infinite values")
    return points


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
        elif isinstance(part, str) and (
            part in ("str", "int", "_PointsModel")
            or part.startswith(("list[", "function-", "tuple[", "constrained-"))
        ):
            continue  # union branch and validator names pydantic adds
        else:
            path += f".{part}" if path else str(part)
    return path or "<top level>"


def _nesting(data: Any) -> int:
    """How deeply arrays and objects nest in `data` (iterative: no recursion limit)."""
    deepest = 0
    stack: list[tuple[Any, int]] = [(data, 1)]
    while stack:
        value, depth = stack.pop()
        if isinstance(value, dict | list | tuple):
            deepest = max(deepest, depth)
            if depth > MAX_NESTING:
                break
            items = value.values() if isinstance(value, dict) else value
            stack.extend((item, depth + 1) for item in items)
    return deepest


_WRONG_BRANCH = ("model_type", "model_attributes_type", "dict_type")


def _validation_message(exc: ValidationError) -> str:
    errors = exc.errors(include_url=False)
    # In a union (points: an object or a list) the first error is often the branch the
    # input was never meant for ("should be a valid dictionary" for a list): skip those.
    first = next((e for e in errors if e["type"] not in _WRONG_BRANCH), errors[0])
    message = str(first["msg"]).removeprefix("Value error, ")
    if first["type"] in ("finite_number", "float_parsing", "float_type", "int_type"):
        message += f", got {shown(first.get('input'))}"
    return f"{_field_path(first['loc'])}: {message}"


def graph_from_dict(data: Any) -> ObjectGraph:
    """Build a graph from a parsed JSON document; raises `GraphFormatError`."""
    if not isinstance(data, dict):
        raise GraphFormatError(f"<top level>: expected a JSON object, got {type(data).__name__}")
    if _nesting(data) > MAX_NESTING:
        raise GraphFormatError(f"<top level>: nested more than {MAX_NESTING} levels deep")
    try:
        model = _GraphModel.model_validate(data)
    except ValidationError as exc:
        raise GraphFormatError(_validation_message(exc)) from None
    if model.format is not None and model.format != FORMAT_NAME:
        raise GraphFormatError(
            f"format: unknown format {shown(model.format)}; valid: {FORMAT_NAME!r}"
        )
    if model.version is not None and model.version != FORMAT_VERSION:
        raise GraphFormatError(
            f"version: unsupported version {shown(model.version)}; valid: {FORMAT_VERSION}"
        )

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
            node = build(index, node_model)
            try:
                graph.add_node(node)
            except GraphError as exc:
                raise GraphFormatError(f"nodes[{index}].id: {exc}") from None
    linked: dict[tuple[NodeId, NodeId], int] = {}
    for index, edge in enumerate(model.edges):
        where = f"edges[{index}]"
        for end in ("parent", "child"):
            if getattr(edge, end) not in by_id:
                raise GraphFormatError(
                    f"{where}.{end}: no node with id {shown(getattr(edge, end))}"
                )
        relation = Relation.parse(edge.relation, where=f"{where}.relation")
        pair = (edge.parent, edge.child)
        if pair in linked:
            raise GraphFormatError(
                f"{where}: a second edge from {edge.parent!r} to {edge.child!r} (the first is"
                f" edges[{linked[pair]}]); a pair of nodes has one relation"
            )
        linked[pair] = index
        try:
            graph.add_edge(edge.parent, edge.child, relation)
        except GraphError as exc:
            raise GraphFormatError(f"{where}: {exc}") from None
    return graph


def save_graph(graph: ObjectGraph, path: str | Path) -> Path:
    """Write the graph as JSON atomically (`curiousbot.outputs`: a crash never leaves half
    a file; an existing file keeps its mode, a new one gets 0644)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_text(path, json.dumps(graph_to_dict(graph), indent=1) + "\n")


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    result: dict[str, Any] = {}
    for key, value in pairs:
        if key in result:
            raise GraphFormatError(f"duplicate key {shown(key)} in one JSON object")
        result[key] = value
    return result


def parse_json(text: str) -> Any:
    """`json.loads` with every failure a `GraphFormatError` (without the file name):
    syntax errors, duplicate keys, integers over Python's 4300-digit limit, nesting deep
    enough to reach the recursion limit."""
    try:
        return json.loads(text, object_pairs_hook=_unique_keys)
    except json.JSONDecodeError as exc:
        raise GraphFormatError(f"not valid JSON (line {exc.lineno}: {exc.msg})") from None
    except RecursionError:
        raise GraphFormatError(
            f"not valid JSON for a graph: nested more than {MAX_NESTING} levels deep"
        ) from None
    except ValueError as exc:  # int() refuses more than sys.get_int_max_str_digits() digits
        raise GraphFormatError(f"not valid JSON for a graph ({str(exc).split(';')[0]})") from None


def load_graph(path: str | Path) -> ObjectGraph:
    """Read a graph JSON file; every problem raises `GraphFormatError` naming the file."""
    path = Path(path)
    text = read_text(path, GraphFormatError, "graph file", max_bytes=MAX_GRAPH_FILE_BYTES)
    try:
        return graph_from_dict(parse_json(text))
    except GraphFormatError as exc:
        raise GraphFormatError(f"{path}: {exc}") from None
