"""What the closed loop's simulator support costs, per built-in scene.

Per scene (seed 0, the robot at its start): the size of a sim-robot checkpoint, the time
to take one (`SimRobot.checkpoint`) and to restore it into a fresh world, the wall time of
one 10 ms control tick (physics and the contact monitor: what `SimRobot` does), the
monitor's share of it, and the time of one reveal-tracker sample (what every `observe()`
adds). Medians over repeats.

    MUJOCO_GL=egl .venv/bin/python benchmarks/sim_support.py [--ticks 300] [--repeats 20]

The last line reads `checkpoint_kb_max=… checkpoint_ms_max=… restore_ms_max=…
monitor_overhead_pct_max=… reveal_ms_max=…` (the worst scene for each).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from collections.abc import Callable

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from curiousbot.robots.sim import SimRobot, SimRobotConfig
from curiousbot.sim.scene import list_scenes, load_scene
from curiousbot.sim.world import SimWorld


def _median_ms(action: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        action()
        times.append(time.perf_counter() - start)
    return 1000.0 * statistics.median(times)


def measure(name: str, ticks: int, repeats: int) -> dict[str, float]:
    scene = load_scene(name, seed=0)
    config = SimRobotConfig(width=64, height=48)
    with SimWorld.from_scene(scene) as world, SimWorld.from_scene(scene) as fresh_world:
        robot = SimRobot(world, config, np.random.default_rng(0))
        fresh = SimRobot(fresh_world, config, np.random.default_rng(1))
        blob = robot.checkpoint()
        checkpoint_ms = _median_ms(robot.checkpoint, repeats)
        restore_ms = _median_ms(lambda: fresh.restore(blob), repeats)
        reveal_ms = _median_ms(robot.reveals.update, repeats)
        tick_ms = _median_ms(robot._tick, ticks)
        monitor_ms = _median_ms(robot.contacts.update, ticks)
    return {
        "checkpoint_kb": len(blob) / 1024.0,
        "checkpoint_ms": checkpoint_ms,
        "restore_ms": restore_ms,
        "tick_ms": tick_ms,
        "monitor_us": 1000.0 * monitor_ms,
        "overhead_pct": 100.0 * monitor_ms / tick_ms,
        "reveal_ms": reveal_ms,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=20)
    args = parser.parse_args()
    rows = {name: measure(name, args.ticks, args.repeats) for name in list_scenes()}
    print(
        f"{'scene':<18} {'ckpt kB':>8} {'ckpt ms':>8} {'restore ms':>10} {'tick ms':>8}"
        f" {'monitor us':>10} {'monitor %':>9} {'reveal ms':>9}"
    )
    for name, r in rows.items():
        print(
            f"{name:<18} {r['checkpoint_kb']:>8.1f} {r['checkpoint_ms']:>8.2f}"
            f" {r['restore_ms']:>10.2f} {r['tick_ms']:>8.3f} {r['monitor_us']:>10.1f}"
            f" {r['overhead_pct']:>9.1f} {r['reveal_ms']:>9.3f}"
        )

    def worst(key: str) -> float:
        return max(r[key] for r in rows.values())

    print(
        f"checkpoint_kb_max={worst('checkpoint_kb'):.1f} checkpoint_ms_max="
        f"{worst('checkpoint_ms'):.2f} restore_ms_max={worst('restore_ms'):.2f}"
        f" monitor_overhead_pct_max={worst('overhead_pct'):.1f}"
        f" reveal_ms_max={worst('reveal_ms'):.3f}"
    )


if __name__ == "__main__":
    main()
