"""Simulator speed per built-in scene: render time and physics real-time factor.

Render: median ms per 640x480 front-camera frame with RGB + depth + segmentation (what
`SimRobot.observe` needs). Physics: MuJoCo steps per second with the robot holding still
and objects at rest after settling, and the real-time factor (simulated s per wall s).

    MUJOCO_GL=egl .venv/bin/python benchmarks/sim_speed.py [--frames 20] [--steps 2000]

The last line reads `render_fps=<min over scenes> physics_rtf_cloth=<min> physics_rtf=<min>`
(cloth scenes and the others separately). Targets on a 2-core laptop CPU: render_fps >= 10,
physics_rtf_cloth >= 1, physics_rtf >= 10.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("MUJOCO_GL", "egl")

from curiousbot.sim.scene import list_scenes, load_scene
from curiousbot.sim.world import FRONT_CAMERA, SimWorld


def measure(name: str, frames: int, steps: int, seed: int) -> dict[str, float]:
    with SimWorld.from_scene(load_scene(name, seed=seed)) as world:
        world.render(FRONT_CAMERA, 640, 480)  # warm-up: context and texture upload
        times = []
        for _ in range(frames):
            start = time.perf_counter()
            world.render(FRONT_CAMERA, 640, 480)
            times.append(time.perf_counter() - start)
        render_ms = 1000.0 * statistics.median(times)
        start = time.perf_counter()
        world.step(steps)
        wall_s = time.perf_counter() - start
        steps_per_s = steps / wall_s
        return {
            "render_ms": render_ms,
            "render_fps": 1000.0 / render_ms,
            "steps_per_s": steps_per_s,
            "rtf": steps_per_s * world.model.opt.timestep,
            "cloth": float(world.model.nflex > 0),
            "bodies": float(world.model.nbody),
        }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rows = {name: measure(name, args.frames, args.steps, args.seed) for name in list_scenes()}
    print(
        f"{'scene':<18} {'cloth':>5} {'bodies':>6} {'render ms':>10} {'fps':>6} "
        f"{'steps/s':>9} {'rtf':>7}"
    )
    for name, row in rows.items():
        print(
            f"{name:<18} {'yes' if row['cloth'] else 'no':>5} {row['bodies']:>6.0f} "
            f"{row['render_ms']:>10.1f} {row['render_fps']:>6.1f} {row['steps_per_s']:>9.0f} "
            f"{row['rtf']:>7.1f}"
        )
    fps = min(r["render_fps"] for r in rows.values())
    cloth = [r["rtf"] for r in rows.values() if r["cloth"]]
    rigid = [r["rtf"] for r in rows.values() if not r["cloth"]]
    print(
        f"render_fps={fps:.1f} physics_rtf_cloth={min(cloth) if cloth else float('nan'):.1f}"
        f" physics_rtf={min(rigid) if rigid else float('nan'):.1f}"
    )


if __name__ == "__main__":
    main()
