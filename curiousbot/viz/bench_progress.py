"""The benchmark's progress on the terminal (rich): trials done, successes, time left.

A `run_bench` progress callback. On a terminal it shows a bar with trials done of all,
the successes so far, the time spent and an estimate of the time left (the mean time
per trial finished in this run times the trials left: the workers run in parallel, so
it already counts them); elsewhere (a log, a test) it prints one plain line per trial.
"""

from __future__ import annotations

import time
from types import TracebackType
from typing import Any

from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn


def _duration(seconds: float | None) -> str:
    if seconds is None:
        return "estimating"
    minutes, secs = divmod(round(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes}:{secs:02d}"


class BenchProgress:
    """A context manager whose `update` is a `run_bench` progress callback."""

    def __init__(self, console: Console, title: str = "benchmark") -> None:
        self.console = console
        self.title = title
        self._progress: Progress | None = None
        self._task: Any = None
        self._started = time.monotonic()
        self._first_done: int | None = None

    def __enter__(self) -> BenchProgress:
        if self.console.is_terminal:
            self._progress = Progress(
                TextColumn("[bold]{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("trials, [green]{task.fields[successes]}[/] successes"),
                TimeElapsedColumn(),
                TextColumn("left ~{task.fields[left]}"),
                console=self.console,
                transient=False,
            )
            self._progress.__enter__()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        if self._progress is not None:
            self._progress.__exit__(kind, value, traceback)
            self._progress = None

    def time_left_s(self, done: int, total: int) -> float | None:
        """Seconds left: the mean time per trial finished in this run, times those left."""
        if self._first_done is None or done <= self._first_done:
            return None
        per_trial = (time.monotonic() - self._started) / (done - self._first_done)
        return per_trial * (total - done)

    def update(self, done: int, total: int, successes: int, row: dict[str, Any] | None) -> None:
        if row is None:  # the start: trials finished by an earlier run count as done
            self._first_done = done
            self._started = time.monotonic()
        left = _duration(self.time_left_s(done, total)) if done < total else "0:00"
        if self._progress is not None:
            if self._task is None:
                self._task = self._progress.add_task(
                    self.title, total=total, completed=done, successes=successes, left=left
                )
            self._progress.update(self._task, completed=done, successes=successes, left=left)
            if row is not None:
                self._progress.console.print(escape(self._line(row)), highlight=False)
            return
        if row is None:
            self.console.print(
                f"{self.title}: {total} trials, {done} finished before", highlight=False
            )
            return
        self.console.print(
            escape(f"[{done}/{total}] {self._line(row)}; {successes} successes, ~{left} left"),
            highlight=False,
            soft_wrap=True,
        )

    @staticmethod
    def _line(row: dict[str, Any]) -> str:
        result = "success" if row.get("success") else f"failed ({row.get('failure_category')})"
        return (
            f"{row['scene_name']} {row['planner_label']} seed {row['seed']}: {result} "
            f"in {float(row.get('wall_s') or 0):.0f} s"
        )
