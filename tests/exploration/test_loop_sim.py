"""The closed loop in the simulator: a few fast seeds, the LLM path, kill and resume.

These run the real pipeline (rendered pixels, the noisy sim detector, rgbd SLAM, the graph
constructor, the skills through physics) at a low camera resolution; success is judged
from the physics. The sweep over every scene and seed is `benchmarks/explore.py`.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from curiousbot.components import BUILTIN
from curiousbot.config import ExplorerConfig, with_overrides
from curiousbot.eval.explore import run_explore
from curiousbot.robots.sim import SIM_COMPONENTS, SimRobotConfig

from .llm_responder import GraphReadingServer

pytestmark = pytest.mark.sim

SMALL = SimRobotConfig(width=320, height=240, hand_camera=False)


def steps_of(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "steps.jsonl").read_text().splitlines()]


def test_the_loop_opens_the_cabinet_and_finds_the_bottle(tmp_path: Path) -> None:
    metrics = run_explore("cabinet_corner", tmp_path, seed=0, robot_config=SMALL)
    assert metrics["success"], metrics["failure"]
    assert metrics["furniture_contacts"] == 0
    assert metrics["object_recovery"] >= 0.75
    steps = steps_of(tmp_path)
    assert any(s["plan"]["skill"] == "open" and s["result"]["success"] for s in steps)
    graph = json.loads((tmp_path / "graph.json").read_text())
    labels = {n["label"] for n in graph["nodes"]}
    assert "bottle" in labels  # what the cabinet hid is in the graph
    for name in ("graph.txt", "gt.json", "metrics.json", "report.html", "map.npz"):
        assert (tmp_path / name).is_file(), name
    assert (tmp_path / "images" / "step_1_before.png").is_file()
    phases = metrics["phase_s"]  # where the wall time went, for benchmarks/loop_speed.py
    for phase in ("survey", "plan", "skill", "look", "checkpoint", "files"):
        assert phases[phase] > 0.0, phase
    assert sum(phases.values()) <= metrics["wall_s"] + 0.05


def test_the_llm_planner_runs_in_the_loop(tmp_path: Path) -> None:
    server = GraphReadingServer()
    try:
        config = with_overrides(
            ExplorerConfig(),
            {
                "planning.llm.endpoint.base_url": server.base_url,
                "planning.llm.endpoint.model": "graph-reader",
                "planning.llm.endpoint.api_key": "sk-test",
            },
            BUILTIN | SIM_COMPONENTS,
        )
        metrics = run_explore(
            "cabinet_corner",
            tmp_path,
            seed=0,
            planner="llm",
            max_steps=3,
            config=config,
            robot_config=SMALL,
        )
    finally:
        server.close()
    assert server.requests, "the planner never asked the endpoint"
    prompt = json.dumps(server.requests[0])
    assert "[obstruction]" in prompt  # the serialized graph went to the model
    steps = steps_of(tmp_path)
    assert steps and all(s["plan"]["planner"] == "llm" for s in steps)
    assert metrics["success"], metrics["failure"]
    assert "sk-test" not in (tmp_path / "run.json").read_text()


SCRIPT = """
import sys
from pathlib import Path
from curiousbot.sim.gl import configure_gl
configure_gl()
from curiousbot.eval.explore import run_explore
from curiousbot.robots.sim import SimRobotConfig
run_explore("cabinet_corner", Path(sys.argv[1]), seed=0,
            robot_config=SimRobotConfig(width=320, height=240, hand_camera=False))
"""


def test_a_run_killed_mid_skill_resumes_and_succeeds(tmp_path: Path) -> None:
    out = tmp_path / "run"
    process = subprocess.Popen(
        [sys.executable, "-c", SCRIPT, str(out)],
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    status = out / "status.json"
    deadline = time.monotonic() + 300
    killed_in = None
    try:
        while time.monotonic() < deadline and process.poll() is None:
            try:
                phase = json.loads(status.read_text())
            except (OSError, ValueError):
                phase = {}
            if phase.get("phase") == "skill":
                time.sleep(1.0)  # well inside the skill's motions
                killed_in = phase
                break
            time.sleep(0.05)
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
    assert killed_in is not None, "the run never reached a skill"
    assert (out / "checkpoint" / "state.pkl").is_file()
    metrics = run_explore("cabinet_corner", out, seed=0, resume=True, robot_config=SMALL)
    assert metrics["success"], metrics["failure"]
    indices = [s["index"] for s in steps_of(out)]
    assert indices == list(range(1, len(indices) + 1))  # no step lost or run twice
    assert metrics["steps"] == len(indices)


def _endpoint(server: GraphReadingServer, planner: str) -> ExplorerConfig:
    return with_overrides(
        ExplorerConfig(),
        {
            f"planning.{planner}.endpoint.base_url": server.base_url,
            f"planning.{planner}.endpoint.model": "scripted",
            f"planning.{planner}.endpoint.api_key": "sk-test",
        },
        BUILTIN | SIM_COMPONENTS,
    )


def test_the_vlm_planner_plans_from_the_camera_image_in_the_loop(tmp_path: Path) -> None:
    # A vision model stand-in: it names the cabinet's door it "sees" once, then says done.
    turns: list[str] = []

    def answer(text: str) -> dict:
        turns.append(text)
        if len(turns) == 1:
            return {"skill": "open", "object": "door", "reason": "a closed cabinet door"}
        return {"skill": "done", "object": None, "reason": "nothing hides space"}

    server = GraphReadingServer(answer)
    try:
        metrics = run_explore(
            "cabinet_corner",
            tmp_path,
            seed=0,
            planner="vlm",
            max_steps=3,
            config=_endpoint(server, "vlm"),
            robot_config=SMALL,
        )
    finally:
        server.close()
    first = server.requests[0]["messages"][-1]["content"]
    assert any(part.get("type") == "image_url" for part in first)  # it was shown the frame
    steps = steps_of(tmp_path)
    assert steps[0]["plan"]["planner"] == "vlm" and steps[0]["plan"]["skill"] == "open"
    graph = json.loads((tmp_path / "graph.json").read_text())
    target = next(n for n in graph["nodes"] if n["id"] == steps[0]["plan"]["node_id"])
    # The label grounded on a node of the graph: the door, or the handle it is opened by.
    assert target["label"] in ("door", "handle")
    assert metrics["success"], metrics["failure"]


@pytest.mark.parametrize("planner", ["heuristic", "memoryless"])
def test_the_baselines_run_in_the_loop(tmp_path: Path, planner: str) -> None:
    metrics = run_explore(
        "cabinet_corner", tmp_path, seed=0, planner=planner, max_steps=2, robot_config=SMALL
    )
    steps = steps_of(tmp_path)
    assert steps and all(s["plan"]["planner"] == planner for s in steps)
    acted = [s for s in steps if s["result"] is not None]
    assert acted, "the baseline never acted"
    graph = json.loads((tmp_path / "graph.json").read_text())
    ids = {n["id"] for n in graph["nodes"]}
    assert all(s["plan"]["node_id"] in ids for s in acted)  # grounded on the loop's graph
    assert metrics["steps"] == len(steps) <= 2
