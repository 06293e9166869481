"""The `curiousbot` command (typer). Bad input ends with a one-line error and exit code 2."""

from __future__ import annotations

import json
import logging
from collections.abc import Callable
from functools import partial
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


@app.command()
def scenes(
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")] = False,
) -> None:
    """List the built-in scenes with their task, room layout and what hides where."""
    from rich.table import Table

    from curiousbot.sim.ground_truth import required_skills
    from curiousbot.sim.scene import list_scenes, load_scene

    rows: list[dict[str, str]] = []
    for name in list_scenes():
        scene = run_or_exit(partial(load_scene, name, seed=0))
        skills = ", ".join(f"{skill} {host}" for skill, host in required_skills(scene))
        rows.append(
            {
                "scene": name,
                "task": scene.task,
                "layout": scene.room.layout,
                "objects": str(len(scene.objects)),
                "skills_seed0": skills,
                "description": scene.description.strip(),
            }
        )
    if as_json:
        _dump(rows)
        return
    table = Table("scene", "task", "layout", "objects", "skills (seed 0)")
    for row in rows:
        table.add_row(row["scene"], row["task"], row["layout"], row["objects"], row["skills_seed0"])
    Console().print(table)


@app.command()
def render(
    scene: Annotated[str, typer.Argument(help="Built-in scene name or path to a scene YAML.")],
    seed: Annotated[int, typer.Option("--seed", help="Seed of the random initial conditions.")] = 0,
    out: Annotated[Path, typer.Option("--out", help="Output directory.")] = Path("runs/render"),
    width: Annotated[int, typer.Option("--width", min=16, max=4096)] = 640,
    height: Annotated[int, typer.Option("--height", min=16, max=4096)] = 480,
) -> None:
    """Render the robot's first view of SCENE: rgb.png, depth.png, depth.npy, segmentation.png."""
    from curiousbot.sim.scene import load_scene
    from curiousbot.sim.snapshot import render_first_view
    from curiousbot.sim.world import SimWorld

    def run() -> list[Path]:
        with SimWorld.from_scene(load_scene(scene, seed=seed)) as world:
            return render_first_view(world, out, width, height)

    for path in run_or_exit(run):
        typer.echo(str(path))


@app.command()
def plan(
    graph_file: Annotated[Path, typer.Argument(help="Graph JSON file.")],
    planner: Annotated[
        str, typer.Option("--planner", help="rule, llm, heuristic or vlm (with --image).")
    ] = "rule",
    robot_xy: Annotated[
        str | None, typer.Option("--robot-xy", help="Robot position 'X,Y' in metres (world).")
    ] = None,
    task: Annotated[str, typer.Option("--task", help="explore or collect.")] = "explore",
    examples: Annotated[
        int | None, typer.Option("--examples", help="LLM: worked examples in the prompt (0-7).")
    ] = None,
    base_url: Annotated[
        str | None, typer.Option("--base-url", help="LLM: OpenAI-compatible base URL.")
    ] = None,
    model: Annotated[str | None, typer.Option("--model", help="LLM: model name.")] = None,
    image: Annotated[
        Path | None, typer.Option("--image", help="VLM: the camera image (PNG or JPEG).")
    ] = None,
) -> None:
    """Print the next step (skill and target node) for a graph file as JSON.

    The LLM key is read from CURIOUSBOT_LLM_API_KEY or OPENAI_API_KEY, never from the
    command line. `--planner vlm` needs `--image`; `memoryless` plans from one frame's
    detections, so it is not offered here.
    """
    from curiousbot.graph.io import load_graph
    from curiousbot.planning.factory import plan_once

    result = run_or_exit(
        lambda: plan_once(
            load_graph(graph_file),
            planner=planner,
            robot_xy=robot_xy,
            task=task,
            examples=examples,
            base_url=base_url,
            model=model,
            image=image,
        )
    )
    _dump(result)


@app.command()
def perceive(
    scene: Annotated[str, typer.Argument(help="Built-in scene name or path to a scene YAML.")],
    seed: Annotated[int, typer.Option("--seed", help="Seed of the scene and the noise.")] = 0,
    out: Annotated[Path, typer.Option("--out", help="Output directory.")] = Path("runs/perceive"),
    views: Annotated[int, typer.Option("--views", min=1, max=12, help="Headings to look.")] = 3,
    noise: Annotated[bool, typer.Option("--noise/--no-noise", help="Detector noise.")] = True,
    estimator: Annotated[str, typer.Option("--slam", help="odometry|rgbd|ground_truth")] = "rgbd",
) -> None:
    """Look around from the robot's start and build the object graph from rendered frames.

    Writes graph.json and graph.txt in OUT and prints the DFS text. Camera poses come from
    the configured pose estimator (`--slam`); detections from the simulated detector.
    """
    from curiousbot.sim.gl import configure_gl

    configure_gl()  # the headless GL backend, before anything imports mujoco

    import numpy as np

    from curiousbot.graph.io import save_graph
    from curiousbot.graph.serialize import serialize as serialize_graph
    from curiousbot.mapping import VoxelMap, VoxelMapConfig
    from curiousbot.perception import GraphConstructor, SimDetector, SimDetectorConfig
    from curiousbot.robots.base import SE2Pose
    from curiousbot.robots.sim.robot import SimRobot, SimRobotConfig
    from curiousbot.sim.scene import load_scene
    from curiousbot.sim.world import SimWorld
    from curiousbot.slam import make_pose_estimator

    def run() -> str:
        pose_estimator = make_pose_estimator(estimator)
        loaded = load_scene(scene, seed=seed)
        room = loaded.room
        vmap = VoxelMap(VoxelMapConfig(workspace_max_m=(*room.size_m, room.wall_height_m)))
        constructor = GraphConstructor(space_map=vmap)
        detector = SimDetector(SimDetectorConfig(noise=noise), np.random.default_rng(seed))
        with SimWorld.from_scene(loaded) as world:
            robot = SimRobot(world, SimRobotConfig(hand_camera=False), np.random.default_rng(seed))
            start = robot.odometry()
            for index in range(views):
                yaw = start.yaw + (index - (views - 1) / 2.0) * 0.35
                robot.move_base(SE2Pose(start.x, start.y, yaw))
                frame = robot.observe()
                detections = detector.detect(frame.rgb, frame)
                constructor.update(frame, pose_estimator.estimate(frame), detections)
        text = serialize_graph(constructor.graph)
        save_graph(constructor.graph, out / "graph.json")
        (out / "graph.txt").write_text(text, encoding="utf-8")
        return text

    typer.echo(run_or_exit(run), nl=False)


@app.command()
def survey(
    scene: Annotated[str, typer.Argument(help="Built-in scene name or path to a scene YAML.")],
    seed: Annotated[int, typer.Option("--seed", help="Seed of the scene and the noise.")] = 0,
    out: Annotated[Path, typer.Option("--out", help="Output directory.")] = Path("runs/survey"),
    planner: Annotated[str, typer.Option("--planner", help="rule|llm|heuristic|memoryless")] = (
        "rule"
    ),
    estimator: Annotated[str, typer.Option("--slam", help="odometry|rgbd|ground_truth")] = "rgbd",
    headings: Annotated[int, typer.Option("--headings", min=1, max=36, help="Views.")] = 5,
) -> None:
    """Look around in a simulated scene with SLAM, build the graph, plan, and score it.

    Writes graph.json, graph.txt, gt.json, plan.json, metrics.json and view_<i>.png in OUT.
    """
    from rich.progress import Progress

    from curiousbot.agent import SurveyConfig
    from curiousbot.eval.survey import run_survey

    def run() -> dict[str, object]:
        with Progress(console=err_console, transient=True) as progress:
            task = progress.add_task(f"surveying {scene}", total=headings)
            result = run_survey(
                scene,
                out,
                seed=seed,
                planner=planner,
                estimator=estimator,
                survey=SurveyConfig(headings=headings),
                on_view=lambda index, step: progress.advance(task),
            )
        return result.metrics

    metrics = run_or_exit(run)
    typer.echo((out / "graph.txt").read_text(encoding="utf-8"), nl=False)
    _dump(metrics)
    typer.echo(f"Wrote {out}/graph.json, graph.txt, gt.json, plan.json, metrics.json, views")


@app.command("spot-emulator")
def spot_emulator(
    port: Annotated[int, typer.Option("--port", min=0, max=65535, help="TCP port (0: any).")],
    ca_file: Annotated[
        Path, typer.Option("--ca-file", help="Where to write the CA certificate once ready.")
    ],
    username: Annotated[str, typer.Option("--username", help="The one accepted username.")],
    password: Annotated[
        str, typer.Option("--password", envvar="CURIOUSBOT_EMULATOR_PASSWORD", help="Its password.")
    ],
    scene: Annotated[str, typer.Option("--scene", help="Built-in scene or scene YAML.")] = (
        "household"
    ),
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed of the scene.")] = 0,
    width: Annotated[int, typer.Option("--width", min=16, max=1920)] = 640,
    height: Annotated[int, typer.Option("--height", min=16, max=1080)] = 480,
    max_speed: Annotated[
        float | None, typer.Option("--max-speed", help="Sim seconds per wall second (cap).")
    ] = None,
    noise: Annotated[bool, typer.Option("--noise/--no-noise", help="Depth noise, drift.")] = True,
) -> None:
    """Serve a Spot that the stock bosdyn-client can drive, on 127.0.0.1, backed by the sim."""
    from curiousbot.robots.spot_emulator.command import run_emulator

    run_or_exit(
        lambda: run_emulator(
            scene=scene,
            seed=seed,
            port=port,
            ca_file=ca_file,
            username=username,
            password=password,
            width=width,
            height=height,
            max_speed=max_speed,
            noise=noise,
            say=lambda line: err_console.print(line, highlight=False, soft_wrap=True),
        )
    )
