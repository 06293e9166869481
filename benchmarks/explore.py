"""The closed loop over scenes x seeds: success from the physics, Object Recovery, GED, time.

Each trial is `curiousbot explore SCENE --seed K` with the default pipeline (noisy sim
detector, `rgbd` SLAM, the rule planner unless `--planner`), run in its own process
(`--workers` at a time). Prints one table per scene (seed, success, failure, OR, GED,
steps, skills that failed, coverage, furniture contacts, wall and robot time, peak memory)
and a last line

    success_rate=<f> object_recovery=<f> ged=<f> trial_s_mean=<f> peak_rss_mb=<f>
    furniture_contacts=<n>

(means over every trial, the largest peak memory, the summed contacts), on one line.

Each finished trial is appended to `OUT/trials.jsonl` at once; run the same command again
after a crash or a kill and the trials recorded there (same scene, seed, planner and
goal) are taken from it instead of being run again.

    MUJOCO_GL=egl .venv/bin/python benchmarks/explore.py                       # 7 scenes x 10
    MUJOCO_GL=egl .venv/bin/python benchmarks/explore.py --scenes household --seeds 0 1
    MUJOCO_GL=egl .venv/bin/python benchmarks/explore.py --goal "collect toy" --scenes household
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

from rich.console import Console
from rich.table import Table

SCENES = (
    "flip_boxes",
    "open_drawers",
    "check_underneath",
    "push_boxes",
    "lift_cloth",
    "household",
    "two_rooms",
)


def trial(scene: str, seed: int, out: str, planner: str, goal: str | None) -> dict[str, Any]:
    """One run in this (worker) process; errors become a failed row, not a crash."""
    from curiousbot.sim.gl import configure_gl

    configure_gl()
    from curiousbot.eval.explore import run_explore

    started = time.perf_counter()
    try:
        metrics = run_explore(scene, Path(out), seed=seed, planner=planner, goal=goal, report=False)
    except Exception as exc:  # the benchmark reports every trial, broken ones too
        return {
            "scene": scene,
            "seed": seed,
            "success": False,
            "failure": f"crashed: {type(exc).__name__}: {exc}",
            "traceback": traceback.format_exc(),
            "trial_s": time.perf_counter() - started,
        }
    metrics["trial_s"] = time.perf_counter() - started
    # A finished trial's checkpoint (tens of MB of keyframes) is only for resuming it: a
    # 70-trial sweep would keep gigabytes. The run's other files stay.
    shutil.rmtree(Path(out) / "checkpoint", ignore_errors=True)
    return metrics


def recorded_trials(
    path: Path, planner: str, goal: str | None
) -> dict[tuple[str, int], dict[str, Any]]:
    """Trials an earlier run of this sweep finished, by (scene, seed); a torn last line
    (the sweep killed while writing it) is skipped."""
    if not path.exists():
        return {}
    found: dict[tuple[str, int], dict[str, Any]] = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            continue
        if row.get("planner") == planner and row.get("goal") == goal:
            found[(str(row["scene"]), int(row["seed"]))] = row
    return found


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", nargs="+", default=list(SCENES))
    parser.add_argument("--seeds", nargs="+", type=int, default=list(range(10)))
    parser.add_argument("--planner", default="rule")
    parser.add_argument("--goal", default=None)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("/tmp/curiousbot-bench-explore"))
    args = parser.parse_args()

    jobs = [(scene, seed) for scene in args.scenes for seed in args.seeds]
    args.out.mkdir(parents=True, exist_ok=True)
    log_path = args.out / "trials.jsonl"
    done = recorded_trials(log_path, args.planner, args.goal)
    rows: list[dict[str, Any]] = [done[job] for job in jobs if job in done]
    if rows:
        print(f"{len(rows)} trials taken from {log_path}", file=sys.stderr, flush=True)
    console = Console()
    started = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool, log_path.open("a") as log:
        futures = {
            pool.submit(
                trial, scene, seed, str(args.out / scene / str(seed)), args.planner, args.goal
            ): (scene, seed)
            for scene, seed in jobs
            if (scene, seed) not in done
        }
        for future in as_completed(futures):
            row = future.result()
            rows.append(row)
            record = {**row, "planner": args.planner, "goal": args.goal}
            log.write(json.dumps(record, default=str) + "\n")
            log.flush()
            mark = "ok" if row.get("success") else f"FAIL {row.get('failure', '')}"
            print(
                f"[{len(rows)}/{len(jobs)}] {row['scene']} seed {row['seed']}: {mark} "
                f"({row['trial_s']:.1f} s)",
                file=sys.stderr,
                flush=True,
            )
    total_min = (time.perf_counter() - started) / 60.0

    for scene in args.scenes:
        table = Table(title=f"{scene} ({args.planner}{', ' + args.goal if args.goal else ''})")
        for column in (
            "seed",
            "ok",
            "failure",
            "OR",
            "GED",
            "steps",
            "failed skills",
            "cover",
            "contacts",
            "wall s",
            "robot s",
            "rss MB",
        ):
            table.add_column(column)
        for row in sorted((r for r in rows if r["scene"] == scene), key=lambda r: r["seed"]):
            failed = [
                f"{s['skill']}:{s['reason']}" for s in row.get("skills", []) if not s["success"]
            ]
            table.add_row(
                str(row["seed"]),
                "yes" if row.get("success") else "no",
                str(row.get("failure", ""))[:60],
                f"{row.get('object_recovery', 0):.2f}",
                f"{row.get('ged', float('nan')):.0f}",
                str(row.get("steps", "")),
                " ".join(failed)[:50],
                f"{row.get('coverage') or 0:.2f}",
                str(row.get("furniture_contacts", "")),
                f"{row['trial_s']:.1f}",
                f"{row.get('robot_time_s', 0):.0f}",
                f"{row.get('peak_rss_mb', 0):.0f}",
            )
        console.print(table)

    crashed = [r for r in rows if "traceback" in r]
    for row in crashed[:3]:
        print(f"{row['scene']} seed {row['seed']} crashed:\n{row['traceback']}", file=sys.stderr)
    (args.out).mkdir(parents=True, exist_ok=True)
    (args.out / "results.json").write_text(
        json.dumps(rows, indent=1, default=str) + "\n", encoding="utf-8"
    )

    def mean(key: str) -> float:
        values = [float(r[key]) for r in rows if r.get(key) is not None]
        return sum(values) / len(values) if values else float("nan")

    success = sum(1 for r in rows if r.get("success")) / max(len(rows), 1)
    print(f"trials={len(rows)} minutes={total_min:.1f} workers={args.workers}", file=sys.stderr)
    print(
        f"success_rate={success:.3f} object_recovery={mean('object_recovery'):.3f} "
        f"ged={mean('ged'):.2f} trial_s_mean={mean('trial_s'):.1f} "
        f"peak_rss_mb={max((r.get('peak_rss_mb', 0) for r in rows), default=0):.0f} "
        f"furniture_contacts={sum(int(r.get('furniture_contacts') or 0) for r in rows)}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
