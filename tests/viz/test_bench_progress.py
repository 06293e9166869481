"""The benchmark's progress display: plain lines off a terminal, a bar on one."""

from __future__ import annotations

import io

from rich.console import Console

from curiousbot.viz.bench_progress import BenchProgress


def row(seed: int, ok: bool) -> dict:
    return {
        "scene_name": "flip_boxes",
        "planner_label": "rule",
        "seed": seed,
        "success": ok,
        "failure_category": None if ok else "action",
        "wall_s": 31.4,
    }


def test_off_a_terminal_each_trial_is_one_line() -> None:
    out = io.StringIO()
    with BenchProgress(Console(file=out, width=200), "bench") as progress:
        progress.update(2, 5, 1, None)  # two trials finished by an earlier run
        progress.update(3, 5, 2, row(2, True))
        progress.update(4, 5, 2, row(3, False))
    lines = out.getvalue().splitlines()
    assert lines[0] == "bench: 5 trials, 2 finished before"
    assert lines[1].startswith("[3/5] flip_boxes rule seed 2: success in 31 s; 2 successes, ~")
    assert lines[2].startswith("[4/5] flip_boxes rule seed 3: failed (action) in 31 s;")


def test_the_time_left_counts_only_this_runs_trials() -> None:
    progress = BenchProgress(Console(file=io.StringIO()))
    progress.update(10, 20, 4, None)
    assert progress.time_left_s(10, 20) is None  # nothing finished in this run yet
    progress._started -= 60.0  # a minute ago
    left = progress.time_left_s(12, 20)  # two trials a minute: four minutes for eight
    assert left is not None and 235.0 <= left <= 245.0


def test_on_a_terminal_it_draws_a_bar() -> None:
    out = io.StringIO()
    console = Console(file=out, force_terminal=True, width=120)
    with BenchProgress(console, "bench") as progress:
        progress.update(0, 4, 0, None)
        progress.update(1, 4, 1, row(0, True))
    text = out.getvalue()
    assert "1/4" in text and "successes" in text and "flip_boxes rule seed 0" in text
