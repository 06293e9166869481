"""`curiousbot explore --robot spot`: the whole loop through gRPC, judged by the emulator's physics.

The command is run as a Spot owner would run it against a robot (hostname, port, CA file,
credentials from the environment); only the emulator, at the other end of the TLS
connection, knows the simulator, and its verdict says whether the boxes were turned.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from pydantic import SecretStr

pytestmark = pytest.mark.sim

USERNAME, PASSWORD = "explorer", "pw-explore-test"


def test_explore_through_the_sdk_reveals_every_box_of_a_task_scene(tmp_path: Path) -> None:
    from curiousbot.robots.sim import SimRobotConfig
    from curiousbot.robots.spot_emulator import EmulatorConfig, SpotEmulator

    config = EmulatorConfig(
        scene="flip_boxes",
        seed=0,
        username=USERNAME,
        password=SecretStr(PASSWORD),
        robot=SimRobotConfig(),
        power_on_s=0.05,
    )
    ca_file, out = tmp_path / "ca.pem", tmp_path / "run"
    with SpotEmulator(config, ca_file) as emulator:
        command = [
            str(Path(sys.executable).parent / "curiousbot"),
            "explore",
            "flip_boxes",
            "--seed",
            "0",
            "--robot",
            "spot",
            "--hostname",
            "127.0.0.1",
            "--port",
            str(emulator.port),
            "--ca-file",
            str(ca_file),
            "--out",
            str(out),
        ]
        env = {
            **os.environ,
            "BOSDYN_CLIENT_USERNAME": USERNAME,
            "BOSDYN_CLIENT_PASSWORD": PASSWORD,
            "COLUMNS": "200",
        }
        finished = subprocess.run(
            command, env=env, capture_output=True, text=True, timeout=900, check=False
        )
        assert finished.returncode == 0, finished.stderr[-3000:]
        emulator.write_judgement(tmp_path / "judge.json")

    verdict = json.loads((tmp_path / "judge.json").read_text())
    assert verdict["success"], verdict["reason"]
    assert verdict["hosts_revealed"] == verdict["hosts_total"] > 0
    assert verdict["contacts"]["furniture_contacts"] == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["robot"] == "spot" and metrics["images"] > 0
    assert metrics["ms_per_image"] > 0
    steps = [json.loads(line) for line in (out / "steps.jsonl").read_text().splitlines()]
    assert any(s["plan"]["skill"] == "flip" and s["result"]["success"] for s in steps)
    # The credentials never reach the run's files or its output.
    for path in out.rglob("*"):
        if path.is_file() and path.suffix in {".json", ".jsonl", ".txt", ".html"}:
            assert PASSWORD not in path.read_text(errors="replace"), path
    assert PASSWORD not in finished.stdout + finished.stderr
