"""How fast `curiousbot bench` runs trials: a small benchmark, timed, and the full one's
estimate.

Runs scenes x trials x planners with `curiousbot.eval.bench.run_bench` (worker processes,
a fresh `--out` each time unless given), prints a table per planner (trials, successes,
mean and longest trial wall time) and the benchmark's own last line

    trials=<n> minutes=<f> trials_per_minute=<f>

    MUJOCO_GL=egl .venv/bin/python benchmarks/bench_speed.py                    # 2 scenes x 2 x 3
    MUJOCO_GL=egl .venv/bin/python benchmarks/bench_speed.py --trials 10 \\
        --scenes flip_boxes,open_drawers,check_underneath,push_boxes,lift_cloth  # the full Table I
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from rich.console import Console
from rich.table import Table


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", default="flip_boxes,push_boxes")
    parser.add_argument("--trials", type=int, default=2)
    parser.add_argument("--planners", default="rule,heuristic,memoryless")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--camera", default="640x480")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()

    from curiousbot.eval.bench import bench_options, make_runner, run_bench
    from curiousbot.viz.bench_progress import BenchProgress

    out = args.out or Path(tempfile.mkdtemp(prefix="curiousbot-bench-speed-"))
    options = bench_options(
        scenes=[args.scenes], trials=args.trials, planners=[args.planners], camera=args.camera
    )
    console = Console(stderr=True)
    with BenchProgress(console, f"bench {out}") as progress:
        summary = run_bench(
            options, out, runner=make_runner(args.workers), progress=progress.update
        )
    table = Table(title=f"bench speed ({args.workers} workers, camera {args.camera}, {out})")
    for column in ("planner", "trials", "successes", "mean trial s", "max trial s"):
        table.add_column(column)
    for label in dict.fromkeys(r["planner_label"] for r in summary.rows):
        rows = [r for r in summary.rows if r["planner_label"] == label]
        walls = [float(r["wall_s"]) for r in rows]
        table.add_row(
            label,
            str(len(rows)),
            str(sum(1 for r in rows if r["success"])),
            f"{sum(walls) / len(walls):.1f}",
            f"{max(walls):.1f}",
        )
    Console().print(table)
    walls = [float(r["wall_s"]) for r in summary.rows]
    per_trial_min = sum(walls) / len(walls) / 60.0 / args.workers if walls else 0.0
    print(f"full_bench_estimate_min={150 * per_trial_min:.1f} (150 trials at this pace)")
    print(summary.speed_line())
    return 0


if __name__ == "__main__":
    sys.exit(main())
