"""The MuJoCo world: scene files, object categories, built-in scenes, rendering, ground truth.

Modules, in the order data flows through them:
- `scene`: the YAML schema (pydantic), `load_scene(name_or_path, seed)`, `list_scenes()`
- `layout`: the seeded draws that turn a scene file into a concrete `Scene`
- `objects/`: one procedural MjSpec builder per category family, with category defaults
- `world`: `SimWorld` (compile once, step, render RGB / depth / segmentation, cameras)
- `gl`: picks the headless OpenGL backend (EGL, then OSMesa) before `mujoco` is imported
- `ground_truth`: the true object graph and which skill reveals what (evaluation)
- `reveal_state`: whether a host has been acted on enough, read from physics, and the
  `RevealTracker` that samples it at every frame (evaluation)
- `goal_state`: whether an object rests on the blanket (evaluation)
- `contacts`: the robot's contact events with furniture, objects, walls (evaluation)
- `checkpoint`: the complete physics state to bytes and back; atomic files
- `snapshot`: image files of a view (`curiousbot render`)
- `robot_model`: the mobile manipulator (robot backend's half of the simulator)

Importing this package checks `MUJOCO_GL` and picks the GL backend first.
"""

from curiousbot.sim.gl import check_mujoco_gl, configure_gl

check_mujoco_gl()  # a one-line error for an unknown MUJOCO_GL, before MuJoCo's own
configure_gl()

from curiousbot.sim.scene import Scene, list_scenes, load_scene  # noqa: E402

__all__ = ["Scene", "list_scenes", "load_scene"]
