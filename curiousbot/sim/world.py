"""The simulated world: a `Scene` compiled into one MuJoCo model, stepped and rendered.

`SimWorld.from_scene(scene)` builds the room, every object (procedural MjSpec builders in
`curiousbot.sim.objects`), then the robot (`curiousbot.sim.robot_model.add_robot`), compiles
once and lets the scene settle (cloth drapes, objects come to rest). `render()` returns RGB,
depth along the optical axis and a segmentation with one id per object and per part.
"""

from __future__ import annotations

import logging
import math
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.errors import SceneError
from curiousbot.robots.base import CameraIntrinsics, SE2Pose
from curiousbot.sim.gl import missing_backend_error
from curiousbot.sim.objects import build_object
from curiousbot.sim.objects.base import BuildContext, SimObject
from curiousbot.sim.robot_model import FRONT_CAMERA, add_robot
from curiousbot.sim.scene import PlacedObject, Scene

if TYPE_CHECKING:
    from curiousbot.graph import ObjectGraph

log = logging.getLogger(__name__)


OVERVIEW_CAMERA = "world/overview"
# MuJoCo cameras look along -z with y up; OpenCV looks along +z with y down.
_MJ_T_CV = np.diag([1.0, -1.0, -1.0])


class WorldConfig(BaseModel):
    """Physics and rendering settings of the simulated world."""

    model_config = ConfigDict(extra="forbid")
    timestep_s: float = Field(0.002, gt=0.0, le=0.01)
    settle_s: float = Field(0.5, ge=0.0, le=5.0)  # let cloth drape and objects rest
    # Shadows, reflections and multisampling cost render time on a CPU (docs/scenes.md,
    # "Rendering"); multisampling also blends the id colours of the segmentation pass at
    # object edges into ids of other geoms. All off by default.
    shadows: bool = False
    reflections: bool = False
    multisamples: int = Field(0, ge=0, le=8)
    wall_thickness_m: float = Field(0.1, gt=0.0)
    # The robot's legs collide (push or stop at what it walks into); off lets it straddle
    # low objects as if they were not there.
    leg_collisions: bool = True
    # MuJoCo's sleeping: objects that have come to rest (boxes, chairs, a draped cloth)
    # are not simulated until something touches them or a weld ties them to the robot,
    # which never sleeps (actuated). Most of a run's physics is objects at rest: sleeping
    # cuts its cost several times (docs/scenes.md, "Physics").
    sleep: bool = True


@dataclass(frozen=True)
class RenderedView:
    """One rendered camera view (ground-truth segmentation included)."""

    rgb: np.ndarray  # uint8 HxWx3
    depth_m: np.ndarray  # float32 HxW, metres along the optical axis, 0 where nothing
    segmentation: np.ndarray  # int32 HxW segment id, -1 for none (floor, walls, robot)
    segment_labels: dict[int, str]  # segment id -> label (category or part name)
    segment_names: dict[int, str]  # segment id -> scene object/part name (eval only)


def _look_at_quat(eye: np.ndarray, target: np.ndarray) -> list[float]:
    """Orientation (w, x, y, z) of a MuJoCo camera at `eye` looking at `target`, z up."""
    forward = target - eye
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.column_stack([right, up, -forward]).reshape(-1))
    return list(quat)


def _add_room(ctx: BuildContext, scene: Scene, config: WorldConfig) -> None:
    spec, room = ctx.spec, scene.room
    sx, sy = room.size_m
    world = spec.worldbody
    floor = world.add_geom()
    floor.name = "world/floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [sx / 2.0 + 1.0, sy / 2.0 + 1.0, 0.1]
    floor.pos = [sx / 2.0, sy / 2.0, 0.0]
    floor.material = ctx.material(room.floor_rgb, "floor", repeat=2.0)
    floor.friction = [0.5, 0.005, 0.0001]  # a wooden floor; MuJoCo takes the max of a pair
    t, h = config.wall_thickness_m, room.wall_height_m
    segments = {
        "south": ((-t, -t), (sx + t, -t)),
        "north": ((-t, sy + t), (sx + t, sy + t)),
        "west": ((-t, -t), (-t, sy + t)),
        "east": ((sx + t, -t), (sx + t, sy + t)),
    }
    walls = [(f"world/wall_{side}", *segments[side], t) for side in room.walls]
    walls += [
        (f"world/partition_{i}", p.start, p.end, p.thickness_m / 2.0)
        for i, p in enumerate(room.partitions)
    ]
    material = ctx.material(room.wall_rgb, "wall", repeat=1.5)
    for name, start, end, half_t in walls:
        (x0, y0), (x1, y1) = start, end
        length = math.hypot(x1 - x0, y1 - y0)
        geom = world.add_geom()
        geom.name = name
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = [length / 2.0, half_t, h / 2.0]
        geom.pos = [(x0 + x1) / 2.0, (y0 + y1) / 2.0, h / 2.0]
        yaw = math.atan2(y1 - y0, x1 - x0)
        geom.quat = [math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0)]
        geom.material = material
    for i, (x, y) in enumerate([(0.3 * sx, 0.3 * sy), (0.7 * sx, 0.7 * sy)]):
        light = world.add_light()
        light.name = f"world/light_{i}"
        light.pos = [x, y, h + 1.5]
        light.dir = [0.0, 0.0, -1.0]
        light.diffuse = [0.45, 0.45, 0.45]
        light.specular = [0.05, 0.05, 0.05]
        light.castshadow = config.shadows
    eye = np.array([-0.05 * sx, -0.05 * sy, h + 1.2])
    target = np.array([0.55 * sx, 0.55 * sy, 0.2])
    camera = world.add_camera()
    camera.name = OVERVIEW_CAMERA
    camera.pos = list(eye)
    camera.quat = _look_at_quat(eye, target)
    camera.fovy = 70.0


def build_spec(
    scene: Scene, config: WorldConfig | None = None
) -> tuple[mujoco.MjSpec, dict[str, SimObject]]:
    """The scene as an uncompiled MjSpec, and what was built for each object."""
    config = config or WorldConfig()
    spec = mujoco.MjSpec()
    spec.modelname = scene.name
    spec.compiler.degree = False  # every angle in radians
    spec.option.timestep = config.timestep_s
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    if config.sleep:
        spec.option.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    spec.visual.quality.shadowsize = 0 if not config.shadows else 2048
    spec.visual.quality.offsamples = config.multisamples
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.35, 0.35, 0.35]
    spec.visual.map.znear = 0.01
    spec.visual.map.zfar = 50.0
    ctx = BuildContext(spec, np.random.default_rng(scene.seed))
    _add_room(ctx, scene, config)
    objects: dict[str, SimObject] = {}
    for placed in scene.objects:
        first_geom = len(spec.geoms)
        objects[placed.name] = build_object(ctx, placed)
        _check_geom_sizes(spec.geoms[first_geom:], placed)
    start = SE2Pose(scene.robot_start.x, scene.robot_start.y, scene.robot_start.yaw)
    graspable = [body for obj in objects.values() for body in obj.graspable]
    add_robot(spec, start, graspable, leg_collisions=config.leg_collisions)
    return spec, objects


_SIZES_USED = {
    mujoco.mjtGeom.mjGEOM_BOX: 3,
    mujoco.mjtGeom.mjGEOM_ELLIPSOID: 3,
    mujoco.mjtGeom.mjGEOM_SPHERE: 1,
    mujoco.mjtGeom.mjGEOM_CAPSULE: 2,
    mujoco.mjtGeom.mjGEOM_CYLINDER: 2,
}
"""How many of a geom's sizes its type uses (each must be positive for MuJoCo)."""


def _check_geom_sizes(geoms: list[mujoco.MjsGeom], placed: PlacedObject) -> None:
    """A `SceneError` naming the object when a part it built has a size MuJoCo refuses
    (an object within the schema's sizes but too small for its parts: MuJoCo's own error
    names neither the object nor the field)."""
    for geom in geoms:
        used = _SIZES_USED.get(geom.type, 0)
        if geom.type in (mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_CYLINDER):
            used = 1 if np.isfinite(geom.fromto).all() else used  # fromto gives the length
        sizes = [float(v) for v in list(geom.size)[:used]]
        if any(not v > 0.0 for v in sizes):
            raise SceneError(
                f"object {placed.name!r} ({placed.category}, size_m {list(placed.size_m)}) is"
                f" too small to build: one of its parts would have size {sizes}; use a larger"
                " size_m"
            )


class SimWorld:
    """A compiled scene: MuJoCo model and data, objects by name, renderers per image size."""

    def __init__(
        self,
        scene: Scene,
        spec: mujoco.MjSpec,
        objects: dict[str, SimObject],
        config: WorldConfig,
    ) -> None:
        self.scene = scene
        self.spec = spec
        self.config = config
        try:
            self.model: mujoco.MjModel = spec.compile()
        except ValueError as exc:
            raise SceneError(f"scene {scene.name!r} does not compile: {exc}") from None
        self.data = mujoco.MjData(self.model)
        self.objects = objects
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}
        self._assign_segments()
        mujoco.mj_forward(self.model, self.data)

    @classmethod
    def from_scene(cls, scene: Scene, config: WorldConfig | None = None) -> SimWorld:
        config = config or WorldConfig()
        spec, objects = build_spec(scene, config)
        world = cls(scene, spec, objects, config)
        world.settle(config.settle_s)
        return world

    # -- physics ---------------------------------------------------------------------
    @property
    def time_s(self) -> float:
        return float(self.data.time)

    def step(self, n: int = 1) -> None:
        """Advance physics by `n` timesteps, then bring poses, contacts and forces up to
        the new state (`mj_step` leaves them as they were before its last integration).

        So readers see the present, and a world restored from a checkpoint (state only,
        then `mj_forward`) reads exactly what the original read: `mj_forward` does not
        change the state, and the next step recomputes everything from it.
        """
        mujoco.mj_step(self.model, self.data, nstep=n)
        mujoco.mj_forward(self.model, self.data)

    def settle(self, duration_s: float) -> None:
        """Step for `duration_s` seconds (cloth drapes, objects come to rest)."""
        steps = round(duration_s / self.model.opt.timestep)
        if steps:
            self.step(steps)

    # -- segments --------------------------------------------------------------------
    def _assign_segments(self) -> None:
        labels: dict[int, str] = {}
        names: dict[int, str] = {}
        geom_segment = np.full(self.model.ngeom + 1, -1, dtype=np.int32)
        flex_segment = np.full(max(self.model.nflex, 1) + 1, -1, dtype=np.int32)
        next_id = 0
        for obj in self.objects.values():
            for segment in obj.segments:
                segment_id = next_id
                next_id += 1
                labels[segment_id] = segment.label
                names[segment_id] = segment.name
                obj.segment_ids[segment.name] = segment_id
                for body_name in segment.bodies:
                    body_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, body_name)
                    if body_id < 0:
                        raise SceneError(f"object {obj.name!r}: no body named {body_name!r}")
                    in_body = self.model.geom_bodyid == body_id
                    geom_segment[:-1][in_body] = segment_id
                    obj.geom_ids.extend(int(i) for i in np.flatnonzero(in_body))
                for flex_name in segment.flexes:
                    flex_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_FLEX, flex_name)
                    if flex_id < 0:
                        raise SceneError(f"object {obj.name!r}: no flex named {flex_name!r}")
                    flex_segment[flex_id] = segment_id
        self.segment_labels = labels
        self.segment_names = names
        self._geom_segment = geom_segment  # last entry (index -1) maps "no geom" to -1
        self._flex_segment = flex_segment

    # -- cameras and rendering -------------------------------------------------------
    def _camera_id(self, camera: str) -> int:
        camera_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if camera_id < 0:
            valid = [self.model.camera(i).name for i in range(self.model.ncam)]
            raise SceneError(f"no camera named {camera!r}; valid: {', '.join(valid)}")
        return camera_id

    def camera_pose(self, camera: str = FRONT_CAMERA) -> np.ndarray:
        """world_T_camera (4x4, metres) with OpenCV axes: x right, y down, z forward."""
        camera_id = self._camera_id(camera)
        pose = np.eye(4)
        pose[:3, :3] = self.data.cam_xmat[camera_id].reshape(3, 3) @ _MJ_T_CV
        pose[:3, 3] = self.data.cam_xpos[camera_id]
        return pose

    def intrinsics(
        self, camera: str = FRONT_CAMERA, width: int = 640, height: int = 480
    ) -> CameraIntrinsics:
        """Pinhole intrinsics of `camera` rendered at width x height."""
        camera_id = self._camera_id(camera)
        sensor = self.model.cam_sensorsize[camera_id]
        if sensor[0] > 0 and sensor[1] > 0:
            focal = self.model.cam_intrinsic[camera_id]
            fx = focal[0] / sensor[0] * width
            fy = focal[1] / sensor[1] * height
            return CameraIntrinsics(width, height, fx, fy, (width - 1) / 2.0, (height - 1) / 2.0)
        fovy = math.radians(float(self.model.cam_fovy[camera_id]))
        fy = (height / 2.0) / math.tan(fovy / 2.0)
        return CameraIntrinsics(width, height, fy, fy, (width - 1) / 2.0, (height - 1) / 2.0)

    def _renderer(self, width: int, height: int) -> mujoco.Renderer:
        key = (width, height)
        if key not in self._renderers:
            if width > self.model.vis.global_.offwidth or height > self.model.vis.global_.offheight:
                self.model.vis.global_.offwidth = max(width, self.model.vis.global_.offwidth)
                self.model.vis.global_.offheight = max(height, self.model.vis.global_.offheight)
            try:
                renderer = mujoco.Renderer(self.model, height=height, width=width)
            except Exception as exc:  # GL errors come as several types
                backend = os.environ.get("MUJOCO_GL", "") or "unset"
                raise missing_backend_error(
                    f"creating a {width}x{height} renderer with MUJOCO_GL={backend} failed ({exc})"
                ) from None
            flags = renderer.scene.flags
            flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self.config.shadows
            flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = self.config.reflections
            flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = False
            self._renderers[key] = renderer
        return self._renderers[key]

    def render(
        self, camera: str = FRONT_CAMERA, width: int = 640, height: int = 480
    ) -> RenderedView:
        """RGB, depth (metres along the optical axis, 0 where nothing) and segmentation."""
        self._camera_id(camera)
        renderer = self._renderer(width, height)
        renderer.update_scene(self.data, camera=camera)
        flags = renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self.config.shadows
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = self.config.reflections
        rgb = renderer.render().copy()
        depth, segmentation = self._depth_and_segments(renderer)
        return RenderedView(
            rgb, depth, segmentation, dict(self.segment_labels), dict(self.segment_names)
        )

    def _depth_and_segments(self, renderer: mujoco.Renderer) -> tuple[np.ndarray, np.ndarray]:
        """Depth (metres) and segment ids from ONE flat-colour pass.

        `mujoco.Renderer` renders once for depth and once more for segmentation; both read
        the same id-colour pass, so we render it once and read both buffers (about a third
        of the frame time on a CPU). Follows mujoco/rendering/classic/renderer.py.
        """
        scene, context, rect = renderer.scene, renderer._mjr_context, renderer._rect
        flags = scene.flags
        saved = flags.copy()
        flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = True
        flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = True
        try:
            if renderer._gl_context:
                renderer._gl_context.make_current()
            mujoco.mjr_render(rect, scene, context)
            ids_rgb = np.empty((renderer.height, renderer.width, 3), dtype=np.uint8)
            z_buffer = np.empty((renderer.height, renderer.width), dtype=np.float32)
            mujoco.mjr_readPixels(ids_rgb, z_buffer, rect, context)
        finally:
            flags[:] = saved
        ids_rgb, z_buffer = np.flipud(ids_rgb), np.flipud(z_buffer)
        # depth: undo the reversed-Z perspective projection (float64 for precision)
        extent = self.model.stat.extent
        near = np.float32(self.model.vis.map.znear * extent)
        far = np.float32(self.model.vis.map.zfar * extent)
        c_coef = np.float32(-0.5) * (-(far + near) / (far - near)) - np.float32(0.5)
        d_coef = np.float32(-0.5) * (-(np.float32(2) * far * near) / (far - near))
        depth = (d_coef / (z_buffer.astype(np.float64) + c_coef)).astype(np.float32)
        depth[(depth >= 0.99 * far) | ~np.isfinite(depth)] = 0.0
        # segments: id colour -> scene geom (segid + 1, 0 = background) -> our segment id
        segid = (
            ids_rgb[..., 0].astype(np.int32)
            | (ids_rgb[..., 1].astype(np.int32) << 8)
            | (ids_rgb[..., 2].astype(np.int32) << 16)
        )
        lut = np.full(scene.ngeom + 2, -1, dtype=np.int32)
        geom_type, flex_type = int(mujoco.mjtObj.mjOBJ_GEOM), int(mujoco.mjtObj.mjOBJ_FLEX)
        for index in range(scene.ngeom):
            geom = scene.geoms[index]
            if geom.segid < 0 or geom.objid < 0:
                continue
            if geom.objtype == geom_type:
                lut[geom.segid + 1] = self._geom_segment[geom.objid]
            elif geom.objtype == flex_type and geom.objid < self.model.nflex:
                lut[geom.segid + 1] = self._flex_segment[geom.objid]
        segmentation = lut[np.minimum(segid, scene.ngeom + 1)]
        return depth, segmentation

    # -- ground truth ------------------------------------------------------------------
    def ground_truth(self) -> ObjectGraph:
        """The scene's true object graph (derived from the scene, not from the state)."""
        from curiousbot.sim.ground_truth import ground_truth

        return ground_truth(self.scene)

    def body_pose(self, body: str) -> np.ndarray:
        """world_T_body (4x4) of a named body (sim and evaluation only)."""
        body_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, body)
        if body_id < 0:
            raise SceneError(f"no body named {body!r}")
        pose = np.eye(4)
        pose[:3, :3] = self.data.xmat[body_id].reshape(3, 3)
        pose[:3, 3] = self.data.xpos[body_id]
        return pose

    def close(self) -> None:
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers.clear()

    def __enter__(self) -> SimWorld:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
