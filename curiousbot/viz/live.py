"""The live terminal display of an exploration run (rich): step, phase, plan and graph.

Shown on stderr while the run goes; off when stderr is not a terminal (a log or a test
reads plain lines instead).
"""

from __future__ import annotations

from collections.abc import Callable
from types import TracebackType

from rich.console import Console, Group
from rich.live import Live
from rich.panel import Panel
from rich.text import Text

from curiousbot.exploration import LoopState, Phase


class LiveDisplay:
    """A context manager whose `update` is an `ExplorationRun` `on_phase` callback."""

    def __init__(
        self,
        console: Console,
        title: str,
        max_steps: int,
        graph_text: Callable[[], str] | None = None,
        graph_lines: int = 14,
    ) -> None:
        self.console = console
        self.title = title
        self.max_steps = max_steps
        self.graph_text = graph_text
        self.graph_lines = graph_lines
        self.last_plan = ""
        self._live: Live | None = None

    def __enter__(self) -> LiveDisplay:
        if self.console.is_terminal:
            self._live = Live(console=self.console, refresh_per_second=4, transient=True)
            self._live.__enter__()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        if self._live is not None:
            self._live.__exit__(kind, value, traceback)
            self._live = None

    def update(self, phase: Phase, what: str, state: LoopState) -> None:
        if phase == "plan":
            self.last_plan = what
        if self._live is None:
            return
        header = Text.assemble(
            (f"step {state.steps}/{self.max_steps}", "bold"),
            f"  frames {state.frames}  frontier stops {state.viewpoints}  coverage ",
            "-" if state.coverage is None else f"{state.coverage:.2f}",
        )
        lines = [header, Text.assemble(("now: ", "bold"), f"{phase}: {what}")]
        if self.last_plan:
            lines.append(Text.assemble(("plan: ", "bold"), self.last_plan))
        if self.graph_text is not None:
            graph = self.graph_text().splitlines()
            shown = graph[: self.graph_lines]
            if len(graph) > len(shown):
                shown.append(f"... {len(graph) - len(shown)} more")
            lines.append(Text("\n".join(shown), style="dim"))
        self._live.update(Panel(Group(*lines), title=self.title))
