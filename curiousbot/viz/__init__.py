"""Reports and recordings of runs: a self-contained HTML page per run (more with issue 13)."""

from curiousbot.viz.report import write_run_report

__all__ = ["write_run_report"]
