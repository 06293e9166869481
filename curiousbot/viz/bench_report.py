"""The HTML report of a benchmark: its tables, the failure chart, a link to every trial.

One page (`report.html` in the benchmark's folder) with Table I (and II for the prompt
ablation) in the paper's layout, the paper's figures in their own grey columns, the
failure breakdown as a table and a chart (inlined PNG), and one row per trial linking to
that trial's own `report.html` (relative links: the folder can be moved or served as it
is). No script, no external resource.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from curiousbot.outputs import write_text

if TYPE_CHECKING:
    from curiousbot.eval.bench import BenchSummary
    from curiousbot.eval.bench_table import Table

_STYLE = """
body{font-family:system-ui,sans-serif;margin:1.5em;color:#222;max-width:1400px}
h1{font-size:1.4em} h2{font-size:1.1em;margin-top:1.6em}
table{border-collapse:collapse;margin:.4em 0} td,th{border:1px solid #ccc;padding:3px 8px}
th{background:#f3f3ef;text-align:left} td.num{text-align:right}
th.paper{background:#ececec;color:#666;font-style:italic} td.paper{color:#777;background:#f8f8f8}
.ok{color:#186a1c;font-weight:bold} .bad{color:#a51d1d;font-weight:bold}
.note{color:#555;font-size:.9em;max-width:1100px} img{max-width:100%}
"""


def _table_html(table: Table) -> str:
    e = html.escape
    paper = [h.startswith("paper:") for h in table.header]
    head = "".join(
        f"<th class='paper'>{e(h)}</th>" if is_paper else f"<th>{e(h)}</th>"
        for h, is_paper in zip(table.header, paper, strict=True)
    )
    body = []
    for row in table.rows:
        cells = "".join(
            f"<td class='paper num'>{e(c)}</td>" if is_paper else f"<td>{e(c)}</td>"
            for c, is_paper in zip(row, paper, strict=True)
        )
        body.append(f"<tr>{cells}</tr>")
    note = f"<p class='note'>{e(table.note.replace('*', ''))}</p>" if table.note else ""
    return (
        f"<h2>{e(table.title)}</h2>{note}<table class='results'><thead><tr>{head}</tr></thead>"
        f"<tbody>{''.join(body)}</tbody></table>"
    )


def _trials_html(rows: Sequence[dict[str, Any]]) -> str:
    e = html.escape
    head = "".join(
        f"<th>{h}</th>"
        for h in (
            "trial",
            "scene",
            "seed",
            "planner",
            "result",
            "OR",
            "GED",
            "steps",
            "skills",
            "cause",
            "wall s",
            "report",
        )
    )
    body = []
    for row in rows:
        ok = bool(row.get("success"))
        result = "success" if ok else "failed"
        cause = (
            "" if ok else f"{row.get('failure_category') or ''}: {row.get('failure_reason', '')}"
        )
        ged = row.get("ged")
        recovery = row.get("object_recovery")
        body.append(
            "<tr>"
            f"<td>{e(str(row['trial_id']))}</td><td>{e(str(row['scene_name']))}</td>"
            f"<td class='num'>{e(str(row['seed']))}</td><td>{e(str(row['planner_label']))}</td>"
            f"<td class='{'ok' if ok else 'bad'}'>{result}</td>"
            f"<td class='num'>{'' if recovery is None else f'{100 * recovery:.0f}%'}</td>"
            f"<td class='num'>{'' if ged is None else f'{ged:.0f}'}</td>"
            f"<td class='num'>{e(str(row.get('steps') or 0))}</td>"
            f"<td>{e(str(row.get('skills_text', '')))}</td><td>{e(cause)}</td>"
            f"<td class='num'>{float(row.get('wall_s') or 0):.0f}</td>"
            f"<td><a href='{e(str(row['report']), quote=True)}'>report</a></td></tr>"
        )
    return (
        f"<h2>Trials ({len(rows)})</h2><table class='trials'><thead><tr>{head}</tr></thead>"
        f"<tbody>{''.join(body)}</tbody></table>"
    )


def render_bench_report(
    rows: Sequence[dict[str, Any]],
    tables: Sequence[Table],
    failures: Table,
    chart_png: bytes,
    summary: BenchSummary,
) -> str:
    """The benchmark's report page, as HTML text."""
    e = html.escape
    scenes = ", ".join(dict.fromkeys(str(r["scene_name"]) for r in rows))
    successes = sum(1 for r in rows if r.get("success"))
    chart = base64.b64encode(chart_png).decode("ascii")
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'><title>curiousbot benchmark</title>"
        f"<style>{_STYLE}</style></head><body>",
        "<h1>curiousbot benchmark</h1>",
        f"<p>Scenes: {e(scenes)}. {len(rows)} trials, {successes} succeeded. This run: "
        f"{summary.ran} trials in {summary.minutes:.1f} min ({summary.skipped} finished "
        "before).</p>",
        *(_table_html(t) for t in tables),
        _table_html(failures),
        f"<img alt='failure breakdown' src='data:image/png;base64,{chart}'>",
        _trials_html(rows),
        "</body></html>",
    ]
    return "\n".join(parts)


def write_bench_report(
    out_dir: Path,
    rows: Sequence[dict[str, Any]],
    tables: Sequence[Table],
    failures: Table,
    chart_png: bytes,
    summary: BenchSummary,
) -> Path:
    """Write `report.html` in the benchmark's folder (atomically); return its path."""
    path = Path(out_dir) / "report.html"
    write_text(path, render_bench_report(rows, tables, failures, chart_png, summary))
    return path
