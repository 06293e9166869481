"""The run report and the graph-as-tree drawing, read as text (the browser test sees them)."""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

from curiousbot.viz.graph_tree import graph_svg
from curiousbot.viz.report import render_run_report

from .run_folder import example_graph, make_run_folder


def test_the_tree_marks_obstructions_and_labels_relations() -> None:
    svg = graph_svg(example_graph())
    assert svg.startswith("<svg") and svg.endswith("</svg>")
    assert svg.count("<g class='node") == 8  # the root and 7 nodes
    assert svg.count("class='node obstruction'") == 1  # only the cabinet
    assert "cabinet (1)" in svg and "⚠ obstruction" in svg
    relations = re.findall(r"class='relation'>([a-z]+)<", svg)
    assert sorted(relations) == sorted(["on", "of", "of", "on", "behind", "on", "on"])


def test_children_sit_right_of_their_parent_and_between_each_other() -> None:
    svg = graph_svg(example_graph())
    boxes = {
        m["label"]: (float(m["x"]), float(m["y"]))
        for m in re.finditer(
            r"<rect x='(?P<x>[\d.]+)' y='(?P<y>[\d.]+)'[^>]*/><text[^>]*>(?P<label>[^<]+)<", svg
        )
    }
    cabinet, door, handle = boxes["cabinet (1)"], boxes["door (2)"], boxes["handle (3)"]
    assert cabinet[0] < door[0] < handle[0]  # one column per depth
    chair, toy = boxes["chair (4)"], boxes["toy (5)"]
    assert chair[1] == toy[1]  # a single child beside its parent
    rows = sorted({y for _, y in boxes.values()})
    assert len(rows) == 3  # one row per leaf: handle, toy, cup
    assert boxes["room (root)"][1] == rows[1]  # the root centered beside its children


def test_the_run_report_holds_every_part(tmp_path: Path) -> None:
    page = render_run_report(make_run_folder(tmp_path))
    for part in (
        "Exploration of hand_made (seed 3)",
        "failure: not revealed: cabinet",
        "Object graph (final)",
        "class='graph-tree'",
        "Ground-truth graph",
        "Serialized graph",
        "[obstruction]",
        "Voxel map from above",
        "Failure attribution",
        "1. push on 4",
        "2. open on 3",
        "failed (no_grasp)",
    ):
        assert part in page, part
    assert page.count("data:image/png;base64,") == 1 + 4  # the map and two image pairs
    assert "<script" not in page


def external_references(page: str) -> list[str]:
    """Every reference of a page that leaves it: a URL with a scheme other than `data:`,
    a protocol-relative or absolute path (`src`, `href`, CSS `url(...)`, `@import`)."""
    refs = re.findall(r"""(?:src|href)\s*=\s*['"]([^'"]*)['"]""", page)
    refs += re.findall(r"""url\(\s*['"]?([^'")]*)""", page)
    refs += re.findall(r"""@import\s+['"]([^'"]*)""", page)
    leaving = re.compile(r"^(?!data:)[a-zA-Z][a-zA-Z0-9+.-]*:|^//|^/")
    return [ref for ref in refs if leaving.match(ref.strip())]


def test_the_reports_are_self_contained(tmp_path: Path) -> None:
    from curiousbot.eval.bench import BenchSummary
    from curiousbot.eval.bench_table import failure_table, table_i
    from curiousbot.viz.bench_report import render_bench_report
    from curiousbot.viz.failure_chart import failure_chart_png

    from .test_reports_browser import bench_rows

    assert external_references("<img src='https://x/a.png'><a href='//cdn/x'>") == [
        "https://x/a.png",
        "//cdn/x",
    ]
    run_page = render_run_report(make_run_folder(tmp_path / "run"))
    rows = bench_rows()
    summary = BenchSummary(rows, ran=4, skipped=0, minutes=2.0, out_dir=tmp_path)
    chart = failure_chart_png({"rule": Counter(success=1, action=1)})
    bench_page = render_bench_report(rows, [table_i(rows)], failure_table(rows), chart, summary)
    for page in (run_page, bench_page):
        assert external_references(page) == []
        assert "<script" not in page and "<link" not in page
    links = re.findall(r"href='([^']*)'", bench_page)
    assert links == [row["report"] for row in rows]  # relative: the folder can move
