"""Benchmark trials as Ray tasks, on a cluster or a local Ray (`--ray auto|local|ADDRESS`).

Each trial is one task (one CPU) running `curiousbot.eval.bench_trial.run_trial` in a
temporary folder on whichever node it lands; the task sends back the row and the trial
folder as a compressed archive, and the driver unpacks it into
the benchmark's folder. The result files are the same as with `--workers`, and the nodes
need no shared file system: only curiousbot installed (`pip install 'curiousbot[ray]'`),
the same version, and `CURIOUSBOT_LLM_*` in their environment for the LLM planner.
"""

from __future__ import annotations

import io
import logging
import shutil
import socket
import tarfile
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

from curiousbot.errors import MissingDependencyError
from curiousbot.eval.bench_runner import BenchError, OnDone, quiet_worker
from curiousbot.eval.bench_trial import TrialSettings, TrialSpec, run_trial

log = logging.getLogger(__name__)


def _ray() -> Any:
    try:
        import ray
    except ImportError:
        raise MissingDependencyError(
            "Ray (for --ray)", "install it with pip install 'curiousbot[ray]'"
        ) from None
    return ray


def check_address(address: str, timeout_s: float = 5.0) -> None:
    """Fail at once, with one line, when a cluster address (`host:port`, `ray://host:port`)
    does not answer: `ray.init` would retry it for a minute or more before giving up.
    `auto` and `local` are left to `ray.init`."""
    if address in ("auto", "local"):
        return
    parts = urlsplit(address if "://" in address else f"tcp://{address}")
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host, port = None, None
    if not host or port is None:
        raise BenchError(
            f"--ray {address!r}: give auto (a running cluster), local (start one here), "
            "or a cluster address HOST:PORT (or ray://HOST:PORT)"
        )
    try:
        socket.create_connection((host, port), timeout=timeout_s).close()
    except OSError as exc:
        raise BenchError(
            f"--ray {address}: nothing answers at {host}:{port} ({exc.strerror or exc}); "
            "give 'local' to start Ray on this machine, 'auto' for a running cluster, or "
            "its address"
        ) from None


def pack(folder: Path) -> bytes:
    """`folder`'s files as a gzipped tar, paths relative to it."""
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w:gz") as archive:
        for path in sorted(folder.rglob("*")):
            if path.is_file():
                archive.add(path, arcname=str(path.relative_to(folder)), recursive=False)
    return buffer.getvalue()


def unpack(data: bytes, folder: Path) -> None:
    """Replace `folder` with the archive's files (only regular files inside it)."""
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True, exist_ok=True)
    with tarfile.open(fileobj=io.BytesIO(data), mode="r:gz") as archive:
        archive.extractall(folder, filter="data")


def ray_trial(spec: TrialSpec, settings: TrialSettings) -> tuple[dict[str, Any], bytes]:
    """One trial inside a Ray worker: run it in a temporary folder, return row and files."""
    quiet_worker()
    from curiousbot.sim.gl import configure_gl

    configure_gl()
    with tempfile.TemporaryDirectory(prefix="curiousbot-trial-") as temp:
        row = run_trial(spec, settings, temp)
        return row, pack(Path(temp) / spec.run_dir)


class RayRunner:
    """Trials as Ray tasks (module docstring).

    `address`: "auto" (a running cluster), "local" (start a Ray on this machine with
    `num_cpus` CPUs, stopped at the end), or a cluster address. If Ray is already
    initialised in this process (a test's local instance), that one is used as it is.
    """

    name = "ray"

    def __init__(self, address: str = "auto", num_cpus: int | None = None) -> None:
        _ray()  # a missing extra fails here, before the benchmark touches its folder
        check_address(address)
        self.address = address
        self.num_cpus = num_cpus

    def run(
        self,
        specs: Sequence[TrialSpec],
        settings: TrialSettings,
        out_root: Path,
        on_done: OnDone,
    ) -> None:
        if not specs:
            return
        ray = _ray()
        started_here = False
        if not ray.is_initialized():
            try:
                if self.address == "local":
                    ray.init(num_cpus=self.num_cpus, include_dashboard=False, log_to_driver=False)
                else:
                    ray.init(address=self.address, log_to_driver=False)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                raise BenchError(
                    f"--ray {self.address}: cannot connect to Ray ({exc}); give 'local' to "
                    "start one on this machine, 'auto' for a running cluster, or its address"
                ) from None
            started_here = True
        try:
            task = ray.remote(num_cpus=1, max_retries=0)(ray_trial)
            pending = {task.remote(spec, settings): spec for spec in specs}
            while pending:
                finished, _ = ray.wait(list(pending), num_returns=1)
                for ref in finished:
                    spec = pending.pop(ref)
                    try:
                        row, files = ray.get(ref)
                    except ray.exceptions.RayError as exc:
                        for other in pending:
                            ray.cancel(other, force=True)
                        raise BenchError(
                            f"the Ray task of {spec.trial_id} failed ({exc}); the finished "
                            "trials are kept: run the same command again to finish the rest"
                        ) from None
                    unpack(files, out_root / spec.run_dir)
                    on_done(spec, row)
        finally:
            if started_here:
                ray.shutdown()
