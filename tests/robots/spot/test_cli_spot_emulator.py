"""`curiousbot spot-emulator` as a user runs it: a process, a port, a CA file, Ctrl-C."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .conftest import SCENES

pytestmark = pytest.mark.sim


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _command(*args: str) -> list[str]:
    return [str(Path(sys.executable).parent / "curiousbot"), "spot-emulator", *args]


def test_the_command_writes_the_ca_when_ready_serves_the_sdk_and_stops_on_ctrl_c(tmp_path):
    import bosdyn.client

    port, ca_file = _free_port(), tmp_path / "ca.pem"
    process = subprocess.Popen(
        _command(
            "--scene",
            str(SCENES / "pick.yaml"),
            "--port",
            str(port),
            "--ca-file",
            str(ca_file),
            "--username",
            "lab",
            "--password",
            "pw-from-test",
            "--width",
            "64",
            "--height",
            "48",
        ),
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "COLUMNS": "200"},
    )
    try:
        deadline = time.monotonic() + 120
        while not ca_file.exists():
            assert process.poll() is None, process.stderr.read() if process.stderr else ""
            assert time.monotonic() < deadline, "the emulator did not get ready"
            time.sleep(0.1)
        assert ca_file.read_bytes().startswith(b"-----BEGIN CERTIFICATE-----")
        sdk = bosdyn.client.create_standard_sdk("cli-test", cert_resource_glob=str(ca_file))
        robot = sdk.create_robot("127.0.0.1")
        robot.update_secure_channel_port(port)
        robot.authenticate("lab", "pw-from-test")
        assert robot.has_arm()
    finally:
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=60)
    assert process.returncode == 0, stderr
    assert f"127.0.0.1:{port}" in stderr
    assert "pw-from-test" not in stderr  # the password is never printed


def test_a_bad_scene_is_a_one_line_error(tmp_path):
    result = subprocess.run(
        _command(
            "--scene",
            "no_such_scene",
            "--port",
            "0",
            "--ca-file",
            str(tmp_path / "ca.pem"),
            "--username",
            "u",
            "--password",
            "p",
        ),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2
    assert "no_such_scene" in result.stderr
    assert not Path(tmp_path / "ca.pem").exists()
