"""Both HTML reports in a real headless browser: they load without console errors, show
the graph or the tables, and a screenshot of them has content."""

from __future__ import annotations

from pathlib import Path

import pytest

from curiousbot.eval.bench import BenchSummary
from curiousbot.eval.bench_table import write_bench_outputs

from .browser import has_content, open_page
from .run_folder import make_run_folder

pytestmark = pytest.mark.browser


def test_the_console_check_catches_a_script_error(tmp_path: Path) -> None:
    page = tmp_path / "broken.html"
    page.write_text("<!doctype html><p>x</p><script>undefinedFunction()</script>")
    assert any("undefinedFunction" in line for line in open_page(page).console)


def test_a_run_report_shows_the_graph_in_a_browser(tmp_path: Path) -> None:
    folder = make_run_folder(tmp_path / "run")
    from curiousbot.viz.report import write_run_report

    page = open_page(write_run_report(folder))
    assert page.console == []
    assert 'class="graph-tree"' in page.dom  # the tree, as the browser parsed it
    assert "cabinet (1)" in page.dom and "⚠ obstruction" in page.dom
    assert "Voxel map from above" in page.dom
    assert has_content(page.screenshot)


def bench_rows() -> list[dict]:
    rows = []
    for planner in ("rule", "heuristic"):
        for seed in (0, 1):
            ok = planner == "rule" and seed == 0
            rows.append(
                {
                    "trial_id": f"flip_boxes.{planner}.seed{seed}",
                    "scene": "flip_boxes",
                    "scene_name": "flip_boxes",
                    "task": "flip_boxes",
                    "seed": seed,
                    "planner": planner,
                    "planner_label": planner,
                    "examples": None,
                    "success": ok,
                    "object_recovery": 1.0 if ok else 0.5,
                    "ged": 0.0 if ok else 2.0,
                    "steps": 2,
                    "skills_text": "flip:ok" if ok else "flip:no_grasp",
                    "failure_category": None
                    if ok
                    else ("action" if planner == "rule" else "decision"),
                    "failure_reason": "",
                    "wall_s": 30.0,
                    "report": f"trials/flip_boxes/{planner}/seed_{seed}/report.html",
                }
            )
    return rows


def test_a_bench_report_shows_its_tables_in_a_browser(tmp_path: Path) -> None:
    rows = bench_rows()
    identity = {"scenes": [{"name": "flip_boxes"}], "trials": 2, "camera": [640, 480]}
    summary = BenchSummary(rows, ran=4, skipped=0, minutes=2.0, out_dir=tmp_path)
    write_bench_outputs(tmp_path, rows, identity, summary)
    for row in rows:  # the trials' own reports, for the links to lead somewhere
        make_run_folder(tmp_path / Path(row["report"]).parent)
    page = open_page(tmp_path / "report.html")
    assert page.console == []
    assert "Table I: success, Object Recovery, GED" in page.dom
    assert "paper: Ours" in page.dom and "Flipping Boxes" in page.dom
    assert "Failure breakdown" in page.dom and 'alt="failure breakdown"' in page.dom
    assert page.dom.count("trials/flip_boxes/") == 4
    assert has_content(page.screenshot)
