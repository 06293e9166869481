"""The `curiousbot` command (typer). Bad input ends with a one-line error and exit code 2."""

from __future__ import annotations

import json
import logging
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, TypeVar

import typer
from rich.console import Console

from curiousbot.errors import CuriousbotError

app = typer.Typer(
    name="curiousbot",
    help="Interactive mobile exploration with an actionable 3D relational object graph.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
err_console = Console(stderr=True)

T = TypeVar("T")


def run_or_exit(action: Callable[[], T]) -> T:
    """Run `action`; a `CuriousbotError` becomes a one-line message and exit code 2."""
    try:
        return action()
    except CuriousbotError as exc:
        err_console.print(f"[bold red]error:[/] {exc}", highlight=False, soft_wrap=True)
        raise typer.Exit(code=2) from None


@app.callback()
def main(
    verbose: Annotated[bool, typer.Option("--verbose", "-v", help="Log at INFO level.")] = False,
) -> None:
    logging.basicConfig(
        level=logging.INFO if verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )


@app.command()
def serialize(graph_file: Annotated[Path, typer.Argument(help="Graph JSON file.")]) -> None:
    """Print the depth-first text serialization of a graph file."""
    from curiousbot.graph.io import load_graph
    from curiousbot.graph.serialize import serialize as serialize_graph

    graph = run_or_exit(lambda: load_graph(graph_file))
    typer.echo(serialize_graph(graph), nl=False)


def _dump(data: object) -> None:
    typer.echo(json.dumps(data, indent=2, sort_keys=True))
