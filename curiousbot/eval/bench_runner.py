"""Benchmark trials in parallel worker processes on this machine (`--workers N`), or one
after the other in the calling process (`--workers 0`: for debugging and tests).

Each worker is a fresh (spawned) Python process that imports the simulator once and runs
trial after trial (`curiousbot.eval.bench_trial.run_trial`) straight into the benchmark's
folder. Workers die with the process that started them (Linux `PR_SET_PDEATHSIG`), so a
benchmark killed with SIGKILL leaves no worker writing into its folder while it is run
again. Worker logs go to each trial's `log.txt`, not to the terminal.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import signal
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any, Protocol

from curiousbot.errors import CuriousbotError
from curiousbot.eval.bench_trial import TrialSettings, TrialSpec, run_trial

log = logging.getLogger(__name__)

OnDone = Callable[[TrialSpec, dict[str, Any]], None]
"""Called in the driver with each finished trial's row, in the order trials finish."""

_PR_SET_PDEATHSIG = 1


class BenchError(CuriousbotError):
    """A benchmark cannot start or cannot go on (options, endpoint, workers)."""


class TrialRunner(Protocol):
    """Runs trials somewhere and hands their rows back to the driver as they finish."""

    name: str

    def run(
        self,
        specs: Sequence[TrialSpec],
        settings: TrialSettings,
        out_root: Path,
        on_done: OnDone,
    ) -> None: ...


def die_with_parent(parent_pid: int) -> None:
    """Ask Linux to SIGKILL this process when its parent dies; exit if it already has."""
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):  # not Linux: workers may outlive a killed driver
        return
    if os.getppid() != parent_pid:
        os._exit(1)


def quiet_worker() -> None:
    """Worker logging: nothing to the terminal (`run_trial` logs into the trial folder)."""
    root = logging.getLogger()
    for handler in list(root.handlers):
        root.removeHandler(handler)
    root.addHandler(logging.NullHandler())
    root.setLevel(logging.WARNING)


def _init_worker(parent_pid: int) -> None:
    die_with_parent(parent_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the driver's to handle
    quiet_worker()
    from curiousbot.sim.gl import configure_gl

    configure_gl()


class LocalRunner:
    """`workers` spawned processes on this machine, one trial at a time each."""

    name = "workers"

    def __init__(self, workers: int = 2) -> None:
        if workers < 1:
            raise BenchError(f"--workers {workers}: give 1 or more worker processes (0: none)")
        self.workers = workers

    def run(
        self,
        specs: Sequence[TrialSpec],
        settings: TrialSettings,
        out_root: Path,
        on_done: OnDone,
    ) -> None:
        if not specs:
            return
        context = multiprocessing.get_context("spawn")
        pool = ProcessPoolExecutor(
            max_workers=min(self.workers, len(specs)),
            mp_context=context,
            initializer=_init_worker,
            initargs=(os.getpid(),),
        )
        try:
            self._run(pool, specs, settings, out_root, on_done)
        except BaseException:
            # Interrupted (Ctrl-C) or failed: no queued trial starts; the running ones end
            # with this process (their workers die with it).
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=True)

    @staticmethod
    def _run(
        pool: ProcessPoolExecutor,
        specs: Sequence[TrialSpec],
        settings: TrialSettings,
        out_root: Path,
        on_done: OnDone,
    ) -> None:
        pending: dict[Future[dict[str, Any]], TrialSpec] = {
            pool.submit(run_trial, spec, settings, str(out_root)): spec for spec in specs
        }
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                spec = pending.pop(future)
                try:
                    row = future.result()
                except BrokenProcessPool:
                    raise BenchError(
                        f"a worker process died during {spec.trial_id} (killed, or out of "
                        "memory); the finished trials are kept: run the same command again "
                        "to finish the rest"
                    ) from None
                on_done(spec, row)


class InlineRunner:
    """Every trial in this process, one after the other (a debugger sees them; no worker
    starts)."""

    name = "inline"

    def run(
        self,
        specs: Sequence[TrialSpec],
        settings: TrialSettings,
        out_root: Path,
        on_done: OnDone,
    ) -> None:
        for spec in specs:
            on_done(spec, run_trial(spec, settings, str(out_root)))
