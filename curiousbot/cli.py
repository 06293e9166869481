"""The `curiousbot` command (typer). Bad input ends with a one-line error and exit code 2."""

from __future__ import annotations

import json
import logging
from collections.abc import Callable, Mapping
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, TypeVar

import typer
from rich.console import Console
from rich.markup import escape

from curiousbot.errors import CuriousbotError

if TYPE_CHECKING:
    from curiousbot.components import Components
    from curiousbot.config import ExplorerConfig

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
        logging.getLogger(__name__).debug("the error's traceback", exc_info=True)
        err_console.print(f"[bold red]error:[/] {_one_line(exc)}", highlight=False, soft_wrap=True)
        raise typer.Exit(code=2) from None


def _one_line(exc: Exception) -> str:
    """The message as one line of literal text: line breaks and other unprintable
    characters escaped (they may come from a file name), rich markup escaped."""
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(exc))
    return escape(text)


@app.callback()
def main(
    verbose: Annotated[bool, typer.Option("--verbose", "-v", help="Log at INFO level.")] = False,
    debug: Annotated[
        bool, typer.Option("--debug", help="Log at DEBUG level, with error tracebacks.")
    ] = False,
) -> None:
    logging.basicConfig(
        level=logging.DEBUG if debug else logging.INFO if verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )


def _check_gl() -> None:
    """A one-line error for an unknown `MUJOCO_GL` (importing the simulator checks it)."""
    import curiousbot.sim  # noqa: F401  (checks MUJOCO_GL, then picks the GL backend)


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
    from curiousbot.outputs import check_output_dir, write_text

    files = ("gt.json", "graph.json", "graph.txt", "metrics.json")
    run_or_exit(lambda: check_output_dir(out, files, option="--out"))
    gt, pred = household_ground_truth(), household_prediction()
    text = serialize_graph(pred)
    result = _comparison_dict(compare_graphs(pred, gt))

    def write() -> None:
        save_graph(gt, out / "gt.json")
        save_graph(pred, out / "graph.json")
        write_text(out / "graph.txt", text)
        write_text(out / "metrics.json", json.dumps(result, indent=2, sort_keys=True) + "\n")

    run_or_exit(write)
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

    run_or_exit(_check_gl)  # MuJoCo refuses an unknown MUJOCO_GL even here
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
    """Render the robot's first view of SCENE: rgb.png, depth.png, depth.npy, segmentation.png,
    segments.json, with overview.png, scene.json and gt.json."""
    from curiousbot.outputs import check_output_dir

    run_or_exit(_check_gl)
    from curiousbot.sim.scene import load_scene
    from curiousbot.sim.snapshot import FIRST_VIEW_FILES, render_first_view
    from curiousbot.sim.world import SimWorld

    def run() -> list[Path]:
        check_output_dir(out, FIRST_VIEW_FILES, option="--out")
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


ConfigFile = Annotated[
    Path | None,
    typer.Option(
        "--config", help="Pipeline configuration YAML (see `curiousbot config`); options win."
    ),
]


def _sim_components() -> Components:
    """What a simulated run can build: the built-in components and the simulator's (whose
    import checks MUJOCO_GL: call it inside `run_or_exit`)."""
    from curiousbot.components import BUILTIN
    from curiousbot.robots.sim import SIM_COMPONENTS

    return BUILTIN | SIM_COMPONENTS


def _pipeline_config(path: Path | None, overrides: Mapping[str, object]) -> ExplorerConfig:
    """The configuration of a simulated run: FILE (or the defaults) with the options over it."""
    from curiousbot.config import ExplorerConfig, load_config, with_overrides

    components = _sim_components()
    config = ExplorerConfig() if path is None else load_config(path, components)
    return with_overrides(config, overrides, components)


@app.command("config")
def show_config(config_file: ConfigFile = None) -> None:
    """Print the pipeline configuration as YAML: the defaults, or FILE checked and completed.

    Save it, edit what you need and pass it back with `--config FILE` to `survey` or
    `perceive`. Secrets (an LLM api_key) are never printed: set them in the environment.
    """
    from curiousbot.config import config_to_yaml

    components = run_or_exit(_sim_components)
    config = run_or_exit(lambda: _pipeline_config(config_file, {}))
    typer.echo(config_to_yaml(config, components), nl=False)


@app.command()
def perceive(
    scene: Annotated[str, typer.Argument(help="Built-in scene name or path to a scene YAML.")],
    seed: Annotated[int, typer.Option("--seed", help="Seed of the scene and the noise.")] = 0,
    out: Annotated[Path, typer.Option("--out", help="Output directory.")] = Path("runs/perceive"),
    views: Annotated[
        int | None,
        typer.Option("--views", min=1, max=36, help="Headings to look (default: the config's)."),
    ] = None,
    noise: Annotated[
        bool | None, typer.Option("--noise/--no-noise", help="Detector noise (default: on).")
    ] = None,
    estimator: Annotated[
        str | None, typer.Option("--slam", help="odometry|rgbd|ground_truth (default: rgbd)")
    ] = None,
    config_file: ConfigFile = None,
) -> None:
    """Look around from the robot's start and build the object graph from rendered frames.

    Writes graph.json and graph.txt in OUT and prints the DFS text. The look-around, the
    pose estimator and the detector are the configured pipeline's (`survey` without the
    planning and scoring).
    """
    run_or_exit(_check_gl)
    from curiousbot.eval.session import sim_session
    from curiousbot.graph.io import save_graph
    from curiousbot.graph.serialize import serialize as serialize_graph
    from curiousbot.outputs import check_output_dir, write_text
    from curiousbot.sim.scene import load_scene

    def run() -> str:
        overrides = {
            "survey.headings": views,
            "detector.settings.sim.noise": noise,
            "slam.estimator": estimator,
        }
        config = _pipeline_config(config_file, overrides)
        loaded = load_scene(scene, seed=seed)
        check_output_dir(out, ("graph.json", "graph.txt"), option="--out")
        with sim_session(loaded, config, seed=seed) as session:
            session.explorer.survey()
            graph = session.explorer.graph
        text = serialize_graph(graph)
        save_graph(graph, out / "graph.json")
        write_text(out / "graph.txt", text)
        return text

    typer.echo(run_or_exit(run), nl=False)


@app.command()
def survey(
    scene: Annotated[str, typer.Argument(help="Built-in scene name or path to a scene YAML.")],
    seed: Annotated[int, typer.Option("--seed", help="Seed of the scene and the noise.")] = 0,
    out: Annotated[Path, typer.Option("--out", help="Output directory.")] = Path("runs/survey"),
    planner: Annotated[
        str | None, typer.Option("--planner", help="rule|llm|heuristic|memoryless (default: rule)")
    ] = None,
    estimator: Annotated[
        str | None, typer.Option("--slam", help="odometry|rgbd|ground_truth (default: rgbd)")
    ] = None,
    headings: Annotated[
        int | None, typer.Option("--headings", min=1, max=36, help="Views (default: 5).")
    ] = None,
    config_file: ConfigFile = None,
) -> None:
    """Look around in a simulated scene with SLAM, build the graph, plan, and score it.

    Writes graph.json, graph.txt, gt.json, plan.json, metrics.json and view_<i>.png in OUT.
    The pipeline is `--config FILE` (default: the defaults), the options over it.
    """
    from rich.progress import Progress

    from curiousbot.outputs import check_output_dir

    run_or_exit(_check_gl)
    from curiousbot.eval.survey import run_survey, survey_files

    def run() -> dict[str, object]:
        overrides = {
            "planning.planner": planner,
            "slam.estimator": estimator,
            "survey.headings": headings,
        }
        config = _pipeline_config(config_file, overrides)
        check_output_dir(out, survey_files(config.survey.headings), option="--out")
        # Off when stderr is not a terminal: rich would print an empty line there.
        with Progress(
            console=err_console, transient=True, disable=not err_console.is_terminal
        ) as progress:
            task = progress.add_task(f"surveying {scene}", total=config.survey.headings)
            result = run_survey(
                scene,
                out,
                seed=seed,
                config=config,
                on_view=lambda index, step: progress.advance(task),
            )
        return result.metrics

    metrics = run_or_exit(run)
    typer.echo((out / "graph.txt").read_text(encoding="utf-8"), nl=False)
    _dump(metrics)
    typer.echo(f"Wrote {out}/graph.json, graph.txt, gt.json, plan.json, metrics.json, views")


@app.command()
def explore(
    scene: Annotated[
        str | None,
        typer.Argument(help="Built-in scene name or path to a scene YAML (not with --resume)."),
    ] = None,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the scene and the noise.")] = 0,
    planner: Annotated[
        str | None,
        typer.Option("--planner", help="rule|llm|vlm|heuristic|memoryless (default: rule)"),
    ] = None,
    goal: Annotated[
        str | None, typer.Option("--goal", help='Retrieve an object, e.g. "collect toy".')
    ] = None,
    max_steps: Annotated[
        int | None,
        typer.Option("--max-steps", min=0, max=10_000, help="Skill steps (default: 30)."),
    ] = None,
    out: Annotated[Path, typer.Option("--out", help="Output directory.")] = Path("runs/explore"),
    resume: Annotated[
        Path | None,
        typer.Option("--resume", help="Continue the run in this folder from its checkpoint."),
    ] = None,
    config_file: ConfigFile = None,
    robot: Annotated[
        str, typer.Option("--robot", help="sim (default) or spot (a real Spot or the emulator).")
    ] = "sim",
    hostname: Annotated[
        str | None, typer.Option("--hostname", help="Spot's address (--robot spot).")
    ] = None,
    port: Annotated[
        int | None, typer.Option("--port", min=1, max=65535, help="Spot's port (default 443).")
    ] = None,
    ca_file: Annotated[
        Path | None,
        typer.Option("--ca-file", help="CA certificate of the robot (default: Boston Dynamics')."),
    ] = None,
    record: Annotated[
        bool, typer.Option("--record", help="Write a rerun recording, OUT/recording.rrd (sim).")
    ] = False,
) -> None:
    """Explore a scene: cover it, plan, act through physics, find what is hidden.

    Writes in OUT: graph.json, graph.txt, gt.json, metrics.json, steps.jsonl, images of
    every skill, checkpoint/ and report.html (and with `--record`, recording.rrd: open it
    with `rerun`). `--resume DIR` continues a killed run.
    `--robot spot` drives a Spot (or the emulator: `curiousbot spot-emulator`) with the
    same loop; SCENE then gives the room's size, and the run has no ground truth to score.
    """
    run_or_exit(_check_gl)
    if robot not in ("sim", "spot"):
        run_or_exit(lambda: _fail(f"--robot: unknown robot {robot!r}; valid: sim, spot"))
    if robot == "spot" and record:
        run_or_exit(lambda: _fail("--record: recordings are of simulated runs (--robot sim)"))
    if robot == "spot":
        result = run_or_exit(
            lambda: _explore_spot(
                scene, out, seed, planner, goal, max_steps, config_file, hostname, port, ca_file
            )
        )
        typer.echo((out / "graph.txt").read_text(encoding="utf-8"), nl=False)
        _dump({k: result.get(k) for k in ("steps", "coverage", "frames", "wall_s", "ms_per_image")})
        typer.echo(f"Report: {out / 'report.html'}")
        return

    def run() -> dict[str, object]:
        from curiousbot.components import BUILTIN
        from curiousbot.config import ExplorerConfig, parse_config
        from curiousbot.eval.explore import read_run_args, run_explore
        from curiousbot.robots.sim import SIM_COMPONENTS
        from curiousbot.viz.live import LiveDisplay

        run_dir, config = out, None
        chosen_scene, chosen_seed, chosen_goal = scene, seed, goal
        if resume is not None:
            if scene is not None:
                raise CuriousbotError(
                    f"--resume {resume}: the run's scene comes from its run.json; "
                    f"do not also give a scene ({scene!r})"
                )
            args = read_run_args(resume)
            run_dir, chosen_scene = resume, str(args["scene"])
            chosen_seed, chosen_goal = int(args["seed"]), args.get("goal")
            config = parse_config(
                args.get("config"), BUILTIN | SIM_COMPONENTS, source=f"{resume}/run.json"
            )
        elif scene is None:
            raise CuriousbotError("explore: give a SCENE (see `curiousbot scenes`) or --resume DIR")
        if config is None:
            config = _pipeline_config(config_file, {})
        assert chosen_scene is not None and isinstance(config, ExplorerConfig)
        display = LiveDisplay(
            err_console,
            f"exploring {chosen_scene} (seed {chosen_seed})",
            max_steps if max_steps is not None else config.loop.max_steps,
        )
        with display:
            metrics = run_explore(
                chosen_scene,
                run_dir,
                seed=chosen_seed,
                planner=planner if resume is None else None,
                goal=chosen_goal,
                max_steps=max_steps,
                config=config,
                resume=resume is not None,
                on_phase=display.update,
                record=record,
            )
        metrics["out"] = str(run_dir)
        return metrics

    result = run_or_exit(run)
    run_dir = Path(str(result.get("out", out)))
    typer.echo((run_dir / "graph.txt").read_text(encoding="utf-8"), nl=False)
    summary = {
        key: result.get(key)
        for key in (
            "scene",
            "seed",
            "success",
            "failure",
            "object_recovery",
            "ged",
            "steps",
            "coverage",
            "furniture_contacts",
            "wall_s",
            "peak_rss_mb",
        )
    }
    _dump(summary)
    typer.echo(f"Report: {run_dir / 'report.html'}")


@app.command()
def bench(
    scenes: Annotated[
        list[str] | None,
        typer.Option(
            "--scenes",
            help="Built-in scenes, scene files or folders of them, comma-separated or "
            "repeated (default: the five task families).",
        ),
    ] = None,
    trials: Annotated[
        int, typer.Option("--trials", min=1, max=1000, help="Trials per scene: seeds 0..N-1.")
    ] = 10,
    planners: Annotated[
        list[str] | None,
        typer.Option("--planners", help="Comma-separated (default: rule,heuristic,memoryless)."),
    ] = None,
    examples: Annotated[
        list[str] | None,
        typer.Option("--examples", help="llm: prompt examples per run, e.g. 7,5,3,1 (Table II)."),
    ] = None,
    workers: Annotated[
        int,
        typer.Option(
            "--workers", min=0, max=256, help="Trials in parallel processes (0: in this one)."
        ),
    ] = 2,
    ray_address: Annotated[
        str | None,
        typer.Option("--ray", help="Run trials as Ray tasks: auto, local or a cluster address."),
    ] = None,
    out: Annotated[Path, typer.Option("--out", help="Output directory.")] = Path("runs/bench"),
    max_steps: Annotated[
        int | None,
        typer.Option("--max-steps", min=0, max=10_000, help="Skill steps (default: 30)."),
    ] = None,
    camera: Annotated[
        str, typer.Option("--camera", help="Robot camera WIDTHxHEIGHT (default 640x480).")
    ] = "640x480",
    config_file: ConfigFile = None,
) -> None:
    """Run scenes x trials x planners; write results, Table I, the failure breakdown, reports.

    Trial k of a scene is seed k for every planner. Each finished trial is its own file in
    OUT/results: run the same command again after an interruption and only the missing
    trials run; other options against the same OUT are refused. Writes results.csv,
    results.json, table.md, failures.png and report.html (see docs/benchmark.md).
    """
    from curiousbot.eval.bench import bench_options, make_runner, run_bench
    from curiousbot.viz.bench_progress import BenchProgress

    run_or_exit(_check_gl)

    def run() -> str:
        options = bench_options(
            scenes=scenes,
            trials=trials,
            planners=planners,
            examples=examples,
            max_steps=max_steps,
            camera=camera,
        )
        runner = make_runner(workers, ray_address)
        config = _pipeline_config(config_file, {})
        with BenchProgress(err_console, f"bench {out}") as progress:
            summary = run_bench(
                options, out, config=config, runner=runner, progress=progress.update
            )
        return summary.speed_line()

    speed = run_or_exit(run)
    typer.echo((out / "table.md").read_text(encoding="utf-8"), nl=False)
    typer.echo(f"Report: {out / 'report.html'}")
    typer.echo(speed)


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
    judge_out: Annotated[
        Path | None,
        typer.Option("--judge-out", help="Write the physics' verdict (JSON) here on stop."),
    ] = None,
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
            judge_out=judge_out,
        )
    )


def _fail(message: str) -> None:
    raise CuriousbotError(message)


def _explore_spot(
    scene: str | None,
    out: Path,
    seed: int,
    planner: str | None,
    goal: str | None,
    max_steps: int | None,
    config_file: Path | None,
    hostname: str | None,
    port: int | None,
    ca_file: Path | None,
) -> dict[str, object]:
    """`explore --robot spot`: the same loop on a `SpotRobot` (see `curiousbot.eval.spot_run`)."""
    from curiousbot.eval.spot_run import run_spot_explore

    if hostname is None:
        raise CuriousbotError("--robot spot needs --hostname (the robot's address)")
    if scene is None:
        raise CuriousbotError("--robot spot needs a SCENE (a scene file giving the room's size)")
    config = _pipeline_config(
        config_file, {"planning.planner": planner, "loop.max_steps": max_steps}
    )
    return run_spot_explore(
        scene, out, config, hostname=hostname, port=port, ca_file=ca_file, seed=seed, goal=goal
    )
