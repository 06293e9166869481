"""The benchmark's tables: Table I and II in the paper's layout, the failure breakdown.

From the rows of every trial (`curiousbot.eval.bench_trial.trial_row`) this module builds
plain tables (a header and rows of text) and writes them: `results.csv`, `results.json`,
`table.md`, and, through `curiousbot.viz`, `failures.png` and `report.html`. The paper's
figures (`curiousbot.eval.paper`) stand in their own columns, headed "paper: ...".
"""

from __future__ import annotations

import csv
import io
import json
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from curiousbot.eval.attribution import CATEGORIES
from curiousbot.eval.paper import (
    COUNTERPART,
    PAPER_METHODS,
    TABLE_I,
    TABLE_I_AVERAGE,
    TABLE_II,
    TASK_TITLES,
    PaperCell,
)
from curiousbot.outputs import write_bytes, write_text

if TYPE_CHECKING:
    from curiousbot.eval.bench import BenchSummary

CSV_COLUMNS = (
    "trial_id",
    "scene",
    "scene_name",
    "task",
    "seed",
    "planner",
    "examples",
    "success",
    "object_recovery",
    "ged",
    "steps",
    "skills_text",
    "failure_category",
    "failure_reason",
    "failure",
    "furniture_contacts",
    "coverage",
    "wall_s",
    "report",
)
METRICS = (("Success ↑", "success"), ("OR ↑", "object_recovery"), ("GED ↓", "ged"))
AVERAGE = "<average>"  # not a task name: the group keys of the two average blocks
ALL_SCENES = "<all scenes>"
GROUP_TITLES = {
    AVERAGE: "Average",
    ALL_SCENES: "Average, all scenes",
}


@dataclass(frozen=True)
class Table:
    """A header and rows of cells, as text."""

    title: str
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    note: str = ""

    def markdown(self) -> str:
        lines = [f"## {self.title}", ""]
        if self.note:
            lines += [self.note, ""]
        lines.append("| " + " | ".join(self.header) + " |")
        lines.append("|" + "|".join("---" for _ in self.header) + "|")
        lines += ["| " + " | ".join(row) + " |" for row in self.rows]
        return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class Cell:
    """Our figures for one group of trials; None where no trial gave the number."""

    trials: int
    success: float | None
    object_recovery: float | None
    ged: float | None


def _mean(values: Sequence[float]) -> float | None:
    return sum(values) / len(values) if values else None


def cell(rows: Sequence[dict[str, Any]]) -> Cell:
    """Success over every trial; OR and GED over the trials that scored a graph."""
    return Cell(
        len(rows),
        _mean([1.0 if r.get("success") else 0.0 for r in rows]),
        _mean([float(r["object_recovery"]) for r in rows if r.get("object_recovery") is not None]),
        _mean([float(r["ged"]) for r in rows if r.get("ged") is not None]),
    )


def _percent(value: float | None, digits: int = 0) -> str:
    return "–" if value is None else f"{100.0 * value:.{digits}f}%"


def _number(value: float | None) -> str:
    return "–" if value is None else f"{value:.2f}"


def _shown(metric: str, value: float | None) -> str:
    if metric == "success":
        return _percent(value)
    if metric == "object_recovery":
        return _percent(value, 1)
    return _number(value)


def _paper(metric: str, value: PaperCell | None, ged_digits: int | None = None) -> str:
    """A figure of the paper as the paper prints it: percentages and Table I's GED with
    the digits it gives (`80%`, `14.4%`, `2.3`, `2`), Table II's GED with `ged_digits`
    (`1.00`)."""
    if value is None:
        return "–"
    number = float(getattr(value, metric))
    if metric != "ged":
        return f"{round(100.0 * number, 6):g}%"
    return f"{number:.{ged_digits}f}" if ged_digits is not None else f"{round(number, 6):g}"


def planner_labels(rows: Sequence[dict[str, Any]]) -> list[str]:
    """Our planner columns in the order the benchmark ran them."""
    return list(dict.fromkeys(str(r["planner_label"]) for r in rows))


def tasks_of(rows: Sequence[dict[str, Any]]) -> list[str]:
    """The tasks in the paper's order first, then any others in the order they came."""
    seen = list(dict.fromkeys(str(r["task"]) for r in rows))
    return [t for t in TASK_TITLES if t in seen] + [t for t in seen if t not in TASK_TITLES]


def table_i(rows: Sequence[dict[str, Any]]) -> Table:
    """Success, OR and GED per task and on average, per planner, the paper's beside."""
    labels = planner_labels(rows)
    header = ("Task", "Metric", *labels, *(f"paper: {m}" for m in PAPER_METHODS))
    body: list[tuple[str, ...]] = []
    groups = [(t, [r for r in rows if r["task"] == t]) for t in tasks_of(rows)]
    # The paper's Average is over its five tasks: ours beside it over the paper's tasks
    # only (other scenes get their own block and an average of all scenes of their own).
    papers = [r for r in rows if r["task"] in TASK_TITLES]
    others = len(papers) < len(rows)
    if papers:
        groups.append((AVERAGE, papers))
    if others:
        groups.append((ALL_SCENES, list(rows)))
    for task, group in groups:
        ours = {label: cell([r for r in group if r["planner_label"] == label]) for label in labels}
        paper = TABLE_I_AVERAGE if task == AVERAGE else TABLE_I.get(task, {})
        title = GROUP_TITLES.get(task) or TASK_TITLES.get(task, task)
        for index, (name, metric) in enumerate(METRICS):
            body.append(
                (
                    title if index == 0 else "",
                    name,
                    *(_shown(metric, getattr(ours[label], metric)) for label in labels),
                    *(_paper(metric, paper.get(m)) for m in PAPER_METHODS),
                )
            )
    counts = ", ".join(
        f"{label}: {sum(1 for r in rows if r['planner_label'] == label)}" for label in labels
    )
    beside = ", ".join(
        f"{p} ~ paper {COUNTERPART[p]}"
        for p in dict.fromkeys(str(r["planner"]) for r in rows)
        if p in COUNTERPART
    )
    note = (
        f"Ours: this benchmark, in simulation (trials per planner: {counts}). "
        "Columns headed *paper:* are the figures published in the paper's Table I "
        "(a real Spot, ten trials per task) as it prints them, for reference only; its Average "
        "is over its five tasks, and so is ours beside it (other scenes: their own block and "
        f"'Average, all scenes'). Closest counterparts: {beside}."
    )
    return Table("Table I: success, Object Recovery, GED", header, tuple(body), note)


def table_ii(rows: Sequence[dict[str, Any]]) -> Table | None:
    """The prompt ablation (LLM with 7/5/3/1 examples) beside the paper's Table II."""
    ablation = [r for r in rows if r["planner"] == "llm" and r.get("examples") is not None]
    if not ablation:
        return None
    counts = sorted({int(r["examples"]) for r in ablation}, reverse=True)
    header = (
        "Metric",
        *(f"{k} examples" for k in counts),
        *(f"paper: {k} examples" for k in sorted(TABLE_II, reverse=True)),
    )
    cells = {k: cell([r for r in ablation if r["examples"] == k]) for k in counts}
    body = tuple(
        (
            name,
            *(_shown(metric, getattr(cells[k], metric)) for k in counts),
            *(_paper(metric, TABLE_II[k], ged_digits=2) for k in sorted(TABLE_II, reverse=True)),
        )
        for name, metric in METRICS
    )
    note = (
        "Ours: the llm planner with the first K worked examples in its prompt, over every "
        "scene of this benchmark. *paper:* the paper's Table II (flipping boxes, pushing "
        "boxes, lifting cloth; three trials each), for reference."
    )
    return Table("Table II: worked examples in the LLM prompt", header, body, note)


def failure_counts(rows: Sequence[dict[str, Any]]) -> dict[str, Counter[str]]:
    """Per planner: trials that succeeded and failed trials per category."""
    counts: dict[str, Counter[str]] = {label: Counter() for label in planner_labels(rows)}
    for row in rows:
        key = "success" if row.get("success") else str(row.get("failure_category") or "other")
        counts[str(row["planner_label"])][key] += 1
    return counts


def failure_table(rows: Sequence[dict[str, Any]]) -> Table:
    """The failure breakdown (the paper's Fig. 6) per planner, as counts and shares."""
    counts = failure_counts(rows)
    categories = [c.value for c in CATEGORIES]
    header = ("Planner", "Trials", "Succeeded", "Failed", *categories)
    body = []
    for label, count in counts.items():
        total = sum(count.values())
        failed = total - count["success"]

        def share(n: int, of: int) -> str:
            return f"{n} ({100.0 * n / of:.0f}%)" if of else "0"

        body.append(
            (
                label,
                str(total),
                share(count["success"], total),
                share(failed, total),
                *(share(count[c], failed) for c in categories),
            )
        )
    note = (
        "Each failed trial is attributed from ground truth to one cause (docs/benchmark.md): "
        "perception (the graph the planner saw misled it), decision (the graph was right, the "
        "planner chose wrong), action (graph and plan were right, the skill failed in the "
        "physics), other (crashed). Shares of the causes are of the failed trials. The "
        "paper's Fig. 6 gives this breakdown for its system without printing its numbers."
    )
    return Table("Failure breakdown", header, tuple(body), note)


def results_csv(rows: Sequence[dict[str, Any]]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, CSV_COLUMNS, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: "" if row.get(k) is None else row.get(k) for k in CSV_COLUMNS})
    return buffer.getvalue()


def table_markdown(
    rows: Sequence[dict[str, Any]], identity: dict[str, Any], summary: BenchSummary
) -> str:
    scenes = ", ".join(s["name"] for s in identity["scenes"])
    parts = [
        "# Benchmark\n",
        f"Scenes: {scenes}. Trials per scene and planner: {identity['trials']} (trial k is "
        f"seed k). Camera {identity['camera'][0]}x{identity['camera'][1]}. "
        f"{len(rows)} trials; this run: {summary.ran} trials in {summary.minutes:.1f} min "
        f"({summary.skipped} finished before).\n",
        table_i(rows).markdown(),
    ]
    second = table_ii(rows)
    if second is not None:
        parts.append(second.markdown())
    parts.append(failure_table(rows).markdown())
    return "\n".join(parts)


def write_bench_outputs(
    out_dir: Path,
    rows: Sequence[dict[str, Any]],
    identity: dict[str, Any],
    summary: BenchSummary,
) -> None:
    """`results.csv`, `results.json`, `table.md`, `failures.png` and `report.html`."""
    from curiousbot.viz.bench_report import write_bench_report
    from curiousbot.viz.failure_chart import failure_chart_png

    write_text(out_dir / "results.csv", results_csv(rows))
    write_text(out_dir / "results.json", json.dumps(list(rows), indent=1) + "\n")
    write_text(out_dir / "table.md", table_markdown(rows, identity, summary))
    chart = failure_chart_png(failure_counts(rows))
    write_bytes(out_dir / "failures.png", chart)
    tables = [table_i(rows), *(t for t in (table_ii(rows),) if t is not None)]
    write_bench_report(out_dir, rows, tables, failure_table(rows), chart, summary)
