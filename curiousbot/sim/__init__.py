"""The MuJoCo world: scene files, object categories, built-in scenes, rendering, ground truth.

Importing this package picks a headless OpenGL backend (EGL, then OSMesa) before anything
imports `mujoco`.
"""

from curiousbot.sim.gl import configure_gl

configure_gl()

from curiousbot.sim.scene import Scene, list_scenes, load_scene  # noqa: E402

__all__ = ["Scene", "list_scenes", "load_scene"]
