"""The HTML report of one run: a single self-contained file (images inlined, no script).

It shows the metrics, the final graph drawn as a tree with relations and obstruction
marks (`curiousbot.viz.graph_tree`) beside the ground truth's, the serialized graph, the
top-down map of the voxel map with the robot's path, the failure attribution of a
benchmark trial (`attribution.json`) and, per step, the plan, the skill's outcome and the
camera before and after. It reads only the run folder's files (`curiousbot.run`), so it
can be rebuilt from any finished or interrupted run.
"""

from __future__ import annotations

import base64
import html
import io
import json
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from curiousbot.errors import CuriousbotError
from curiousbot.graph.io import load_graph
from curiousbot.outputs import write_text
from curiousbot.viz.graph_tree import graph_svg
from curiousbot.viz.topdown import COLORS, topdown_rgb

_STYLE = """
body{font-family:system-ui,sans-serif;margin:1.5em;color:#222;max-width:1200px}
h1{font-size:1.4em} h2{font-size:1.1em;margin-top:1.6em}
table{border-collapse:collapse} td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}
.ok{color:#186a1c;font-weight:bold} .bad{color:#a51d1d;font-weight:bold}
pre{background:#f6f6f2;padding:.6em;overflow-x:auto}
img{max-width:100%} .pair img{width:320px;margin-right:6px}
.legend span{display:inline-block;padding:0 .5em;margin-right:.4em}
.tree{overflow-x:auto;border:1px solid #ddd;padding:4px;background:#fcfcfa}
.attribution{border-left:4px solid #c0282d;padding:.3em .8em;background:#fbf3f3}
"""


def _png(rgb: np.ndarray) -> str:
    buffer = io.BytesIO()
    Image.fromarray(rgb).save(buffer, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")


def _file_png(path: Path) -> str | None:
    if not path.is_file():
        return None
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _steps(path: Path) -> list[dict[str, Any]]:
    if not path.is_file():
        return []
    rows = []
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            rows.append(json.loads(line))
        except ValueError:
            continue
    return rows


def _trees(run_dir: Path) -> list[str]:
    """The final graph as a tree, and the ground truth's (folded) when the run has one."""
    parts = []
    for name, title, folded in (
        ("graph.json", "Object graph (final)", False),
        ("gt.json", "Ground-truth graph", True),
    ):
        try:
            graph = load_graph(run_dir / name)
        except CuriousbotError:
            continue
        svg = f"<div class='tree'>{graph_svg(graph, title)}</div>"
        if folded:
            parts.append(f"<details><summary>{html.escape(title)}</summary>{svg}</details>")
        else:
            parts.append(f"<h2>{html.escape(title)}</h2>{svg}")
    return parts


def _attribution(path: Path) -> list[str]:
    """A benchmark trial's failure cause (`curiousbot.eval.attribution`), if it has one."""
    data = _read_json(path)
    if not isinstance(data, dict) or not data.get("category"):
        return []
    e = html.escape
    return [
        f"<h2>Failure attribution</h2><p class='attribution'><b>{e(str(data['category']))}"
        f"</b>: {e(str(data.get('reason', '')))}"
        + (f" (step {e(str(data['step']))})" if data.get("step") is not None else "")
        + "</p>"
    ]


def render_run_report(run_dir: Path) -> str:
    """The report page of the run in `run_dir`, as HTML text."""
    run_dir = Path(run_dir)
    e = html.escape
    metrics = _read_json(run_dir / "metrics.json") or {}
    parts = [
        f"<!doctype html><html><head><meta charset='utf-8'><title>curiousbot run "
        f"{e(str(metrics.get('scene', run_dir.name)))}</title><style>{_STYLE}</style>"
        "</head><body>"
    ]
    title = metrics.get("scene", run_dir.name)
    parts.append(
        f"<h1>Exploration of {e(str(title))} (seed {e(str(metrics.get('seed', '?')))})</h1>"
    )
    if "success" in metrics:
        ok = bool(metrics["success"])
        verdict = "success" if ok else f"failure: {metrics.get('failure', '')}"
        parts.append(f"<p class='{'ok' if ok else 'bad'}'>{e(verdict)}</p>")
    rows = [
        (key, metrics[key])
        for key in (
            "object_recovery",
            "ged",
            "steps",
            "skills_succeeded",
            "coverage",
            "frames",
            "nodes",
            "gt_nodes",
            "furniture_contacts",
            "planner",
            "goal",
            "stop_reason",
            "wall_s",
            "robot_time_s",
            "peak_rss_mb",
        )
        if key in metrics
    ]
    parts.append("<h2>Metrics</h2><table>")
    parts.extend(f"<tr><th>{e(k)}</th><td>{e(str(v))}</td></tr>" for k, v in rows)
    parts.append("</table>")

    map_file = run_dir / "map.npz"
    if map_file.is_file():
        with np.load(map_file) as data:
            picture = topdown_rgb(
                data["labels"], data["origin_m"], float(data["voxel_size_m"]), data["path_xy"]
            )
        legend = "".join(
            f"<span style='background:rgb{COLORS[name]};color:"
            f"{'#000' if name == 'free' else '#fff'}'>{name}</span>"
            for name in ("free", "unknown", "unexplored", "path")
        )
        parts.append(
            f"<h2>Voxel map from above</h2><p class='legend'>{legend}</p>"
            f"<img alt='top-down map' src='{_png(picture)}'>"
        )

    parts.extend(_attribution(run_dir / "attribution.json"))
    parts.extend(_trees(run_dir))
    graph_text = run_dir / "graph.txt"
    if graph_text.is_file():
        parts.append(
            f"<h2>Serialized graph</h2><pre>{e(graph_text.read_text(encoding='utf-8'))}</pre>"
        )

    steps = _steps(run_dir / "steps.jsonl")
    parts.append(f"<h2>Steps ({len(steps)})</h2>")
    for row in steps:
        plan = row.get("plan", {})
        result = row.get("result") or {}
        ok = bool(result.get("success"))
        outcome = "succeeded" if ok else f"failed ({result.get('reason')})"
        parts.append(
            f"<h3>{e(str(row.get('index')))}. {e(str(plan.get('skill')))} on "
            f"{e(str(plan.get('node_id')))} <span class='{'ok' if ok else 'bad'}'>"
            f"{e(outcome)}</span></h3><p>{e(str(plan.get('reason', '')))}</p>"
            f"<p>{e(str(result.get('message', '')))}</p><div class='pair'>"
        )
        for when in ("before", "after"):
            src = _file_png(run_dir / "images" / f"step_{row.get('index')}_{when}.png")
            if src is not None:
                parts.append(f"<img alt='{when}' title='{when}' src='{src}'>")
        parts.append("</div>")
    parts.append("</body></html>")
    return "\n".join(parts)


def write_run_report(run_dir: Path) -> Path:
    """Write `report.html` in the run folder (atomically); return its path."""
    path = Path(run_dir) / "report.html"
    write_text(path, render_run_report(run_dir))
    return path
