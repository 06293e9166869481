"""Checks shared by the hostile-input tests (issue 11): how a command must fail.

A bad input ends with exit code 2, exactly one line on stderr (`error: ...`) that names
the file and the field, nothing on stdout, no traceback, and no output changed.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import pytest
from typer.testing import CliRunner

from curiousbot.cli import app

REPO = Path(__file__).resolve().parents[1]
CURIOUSBOT = Path(sys.executable).with_name("curiousbot")


@dataclass(frozen=True)
class Outcome:
    exit_code: int
    stdout: str
    stderr: str


def invoke(*args: str, env: dict[str, str] | None = None) -> Outcome:
    """Run `curiousbot ARGS` in this process (typer's runner), stdout and stderr apart."""
    result = CliRunner().invoke(app, list(args), env=env)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception  # an escaped exception would be a traceback for a user
    return Outcome(result.exit_code, result.stdout, result.stderr)


def run(*args: str, env: dict[str, str] | None = None) -> Outcome:
    """Run `curiousbot ARGS` as a separate process (for what must happen before imports)."""
    done = subprocess.run(
        [str(CURIOUSBOT), *args],
        capture_output=True,
        text=True,
        cwd=REPO,
        env={**os.environ, **(env or {})},
        timeout=300,
        check=False,
    )
    return Outcome(done.returncode, done.stdout, done.stderr)


def assert_one_line_error(outcome: Outcome, *needles: str) -> str:
    """Exit 2, one `error:` line on stderr holding every needle, no traceback; the line."""
    assert outcome.exit_code == 2, (outcome.exit_code, outcome.stdout, outcome.stderr)
    assert "Traceback" not in outcome.stderr + outcome.stdout
    assert outcome.stdout == "", outcome.stdout
    lines = outcome.stderr.splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: "), lines[0]
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


def snapshot(folder: Path) -> dict[str, tuple[bytes | None, int, int]]:
    """Every path under `folder` with its content (files), mode and modification time."""
    found: dict[str, tuple[bytes | None, int, int]] = {}
    for path in sorted(folder.rglob("*")):
        info = path.lstat()
        content = path.read_bytes() if path.is_file() else None
        found[str(path.relative_to(folder))] = (content, info.st_mode, info.st_mtime_ns)
    return found


def earlier_outputs(folder: Path, names: tuple[str, ...] | list[str]) -> Path:
    """`folder` holding an old version of every output `names` (a previous run's)."""
    folder.mkdir(parents=True, exist_ok=True)
    for name in names:
        (folder / name).write_text(f"an earlier {name}\n", encoding="utf-8")
    return folder


def unwritable_folder(tmp_path: Path) -> Path:
    """A folder this process cannot create files in (root ignores permission bits: then a
    read-only system folder, or the test is skipped)."""
    folder = tmp_path / "locked"
    folder.mkdir()
    folder.chmod(0o555)
    for candidate in (folder, Path("/sys"), Path("/proc/sys")):
        try:
            fd, probe = tempfile.mkstemp(dir=candidate)
        except OSError:
            return candidate
        os.close(fd)
        Path(probe).unlink()
    pytest.skip("no folder is read-only for this user here")
