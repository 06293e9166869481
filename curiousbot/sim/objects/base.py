"""What every object builder shares: the build context, the result type, geometry helpers.

A builder turns one `PlacedObject` into MjSpec bodies. Naming: the object's root body is
its scene name; a part's body is `<object>/<part>` (`cabinet/door`, `cabinet/door/handle`).
Every body the builder creates belongs to exactly one *segment* (the object or one of its
parts), which is how segmentation images get one id per object and per part.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import mujoco
import numpy as np

if TYPE_CHECKING:
    from curiousbot.sim.scene import PlacedObject

Vec3 = tuple[float, float, float]


@dataclass
class Segment:
    """An object or a part as the segmentation sees it."""

    name: str  # scene name: `cabinet` or `cabinet/door/handle`
    label: str  # category or part label (curiousbot.categories)
    bodies: list[str] = field(default_factory=list)
    flexes: list[str] = field(default_factory=list)


@dataclass
class SimObject:
    """What the world knows about one built object (names into the compiled model)."""

    name: str
    category: str
    body: str  # root body
    free_joint: str | None = None  # the freejoint of a movable object
    joints: list[str] = field(default_factory=list)  # articulated joints (hinge, slide)
    graspable: list[str] = field(default_factory=list)  # bodies the gripper may weld to
    segments: list[Segment] = field(default_factory=list)  # [0] is the object itself
    segment_ids: dict[str, int] = field(default_factory=dict)  # filled by the world
    geom_ids: list[int] = field(default_factory=list)  # filled by the world (compiled model)

    @property
    def parts(self) -> list[Segment]:
        return self.segments[1:]


class BuildContext:
    """The spec under construction plus cached materials (one per colour)."""

    def __init__(self, spec: mujoco.MjSpec, rng: np.random.Generator) -> None:
        self.spec = spec
        self.rng = rng
        self._materials: dict[tuple[str, tuple[float, ...]], str] = {}
        self._textures: set[str] = set()

    def _texture(self, kind: str) -> str:
        """A procedural grey texture with random marks (features for RGB-D odometry)."""
        name = f"tex_{kind}"
        if name in self._textures:
            return name
        tex = self.spec.add_texture()
        tex.name = name
        # planes take 2D textures; boxes map a cube texture per face (2D ones streak)
        cube = mujoco.mjtTexture.mjTEXTURE_CUBE
        tex.type = mujoco.mjtTexture.mjTEXTURE_2D if kind == "floor" else cube
        # a cube texture stretches over each face: coarse texels keep furniture marks visible
        tex.width = tex.height = 256 if kind in ("floor", "wall") else 64
        if kind == "floor":
            tex.builtin = mujoco.mjtBuiltin.mjBUILTIN_CHECKER
            tex.rgb1 = [0.95, 0.95, 0.95]
            tex.rgb2 = [0.75, 0.75, 0.75]
            tex.random = 0.03
        else:
            tex.builtin = mujoco.mjtBuiltin.mjBUILTIN_FLAT
            tex.rgb1 = [1.0, 1.0, 1.0]
            tex.rgb2 = [1.0, 1.0, 1.0]
            tex.random = 0.015 if kind == "wall" else 0.06
        tex.mark = mujoco.mjtMark.mjMARK_RANDOM
        tex.markrgb = [0.35, 0.35, 0.35]
        self._textures.add(name)
        return name

    def material(self, rgb: Vec3, kind: str = "wood", repeat: float = 4.0) -> str:
        """A textured material tinted `rgb`; `kind` is floor, wall, wood, fabric or plain."""
        key = (kind, tuple(round(float(c), 3) for c in rgb))
        if key in self._materials:
            return self._materials[key]
        name = f"mat_{kind}_{len(self._materials)}"
        mat = self.spec.add_material()
        mat.name = name
        mat.rgba = [*rgb, 1.0]
        mat.specular = 0.1
        mat.shininess = 0.1
        mat.reflectance = 0.0
        if kind != "plain":
            textures = [""] * 10
            textures[int(mujoco.mjtTextureRole.mjTEXROLE_RGB)] = self._texture(kind)
            mat.textures = textures
            mat.texuniform = kind == "floor"
            mat.texrepeat = [repeat, repeat]
        self._materials[key] = name
        return name


def scaled_rgb(rgb: Vec3, factor: float) -> Vec3:
    """A lighter (factor > 1) or darker shade of a colour, clipped to [0, 1]."""
    r, g, b = (min(1.0, max(0.0, c * factor)) for c in rgb)
    return (r, g, b)


def yaw_quat(yaw: float) -> list[float]:
    """Unit quaternion (w, x, y, z) of a rotation by `yaw` radians about +z."""
    return [math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0)]


def add_box(
    body: mujoco.MjsBody,
    ctx: BuildContext,
    half_size_m: Vec3,
    pos: Vec3,
    rgb: Vec3,
    *,
    mass_kg: float | None = None,
    kind: str = "wood",
    name: str = "",
    friction: float = 1.0,
) -> mujoco.MjsGeom:
    """A box geom; `mass_kg` None leaves the mass to density (1000 kg/m3)."""
    geom = body.add_geom()
    if name:
        geom.name = name
    geom.type = mujoco.mjtGeom.mjGEOM_BOX
    geom.size = list(half_size_m)
    geom.pos = list(pos)
    geom.material = ctx.material(rgb, kind)
    geom.friction = [friction, 0.005, 0.0001]
    if mass_kg is not None:
        geom.mass = mass_kg
    return geom


def add_geom(
    body: mujoco.MjsBody,
    ctx: BuildContext,
    geom_type: mujoco.mjtGeom,
    size: list[float],
    pos: Vec3,
    rgb: Vec3,
    *,
    mass_kg: float | None = None,
    kind: str = "plain",
    quat: list[float] | None = None,
    fromto: list[float] | None = None,
) -> mujoco.MjsGeom:
    """Any primitive geom (sphere, capsule, cylinder, ellipsoid) with a material."""
    geom = body.add_geom()
    geom.type = geom_type
    geom.size = [*size, *([0.0] * (3 - len(size)))]
    if fromto is not None:
        geom.fromto = fromto
    else:
        geom.pos = list(pos)
    if quat is not None:
        geom.quat = quat
    geom.material = ctx.material(rgb, kind)
    if mass_kg is not None:
        geom.mass = mass_kg
    return geom


def object_body(
    ctx: BuildContext, obj: PlacedObject, z_m: float = 0.0, *, free: bool = False
) -> tuple[mujoco.MjsBody, str | None]:
    """The object's root body at its pose (origin at the footprint center on its support)."""
    body = ctx.spec.worldbody.add_body()
    body.name = obj.name
    body.pos = [obj.pose.x, obj.pose.y, z_m]
    body.quat = yaw_quat(obj.pose.yaw)
    joint_name = None
    if free:
        joint = body.add_freejoint()
        joint_name = f"{obj.name}/free"
        joint.name = joint_name
    return body, joint_name


def single_segment(
    obj: PlacedObject, free_joint: str | None = None, *, graspable: bool = False
) -> SimObject:
    """What a one-body object without parts is: one segment, optionally free and graspable."""
    return SimObject(
        name=obj.name,
        category=obj.category,
        body=obj.name,
        free_joint=free_joint,
        graspable=[obj.name] if graspable else [],
        segments=[Segment(obj.name, obj.category, [obj.name])],
    )
