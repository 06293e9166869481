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


@app.command()
def metrics(
    pred: Annotated[Path, typer.Option("--pred", help="Predicted graph JSON.")],
    gt: Annotated[Path, typer.Option("--gt", help="Ground-truth graph JSON.")],
) -> None:
    """Print Object Recovery and graph edit distance of a predicted graph as JSON."""
    from curiousbot.graph.io import load_graph
    from curiousbot.graph.metrics import compare_graphs

    pred_graph = run_or_exit(lambda: load_graph(pred))
    gt_graph = run_or_exit(lambda: load_graph(gt))
    _dump(_comparison_dict(compare_graphs(pred_graph, gt_graph)))


@app.command()
def demo(
    out: Annotated[Path, typer.Option("--out", help="Where to write the demo files.")] = Path(
        "runs/demo"
    ),
) -> None:
    """Run the graph library on the built-in household example and print the result."""
    from curiousbot.graph.examples import household_ground_truth, household_prediction
    from curiousbot.graph.io import save_graph
    from curiousbot.graph.metrics import compare_graphs
    from curiousbot.graph.serialize import serialize as serialize_graph

    gt, pred = household_ground_truth(), household_prediction()
    save_graph(gt, out / "gt.json")
    save_graph(pred, out / "graph.json")
    text = serialize_graph(pred)
    (out / "graph.txt").write_text(text, encoding="utf-8")
    result = _comparison_dict(compare_graphs(pred, gt))
    (out / "metrics.json").write_text(json.dumps(result, indent=2, sort_keys=True) + "\n")
    typer.echo("Predicted graph (serialized for the planner):")
    typer.echo(text)
    typer.echo("Metrics against the ground truth:")
    _dump(result)
    typer.echo(f"Wrote {out}/graph.json, gt.json, graph.txt, metrics.json")


def _comparison_dict(comparison) -> dict[str, object]:
    return {
        "object_recovery": round(comparison.object_recovery, 6),
        "ged": comparison.ged,
        "node_edits": comparison.node_edits,
        "edge_edits": comparison.edge_edits,
        "exact": comparison.exact,
    }


def _dump(data: object) -> None:
    typer.echo(json.dumps(data, indent=2, sort_keys=True))
