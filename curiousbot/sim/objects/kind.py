"""The record of one object kind: everything the simulator does differently per category.

Each kind lives in its own module under `curiousbot/sim/objects/` and defines
`KIND = ObjectKind(...)`: its defaults, its MjSpec builder, how it hides things (which
relation, which skill reveals them, where a hidden object goes, how much room there is),
its parts as ground truth sees them and how the physics state tells that it has been
acted on. The registry (`curiousbot.sim.objects.OBJECT_KINDS`) collects the records; the
scene schema, the layout draws, the world builder, the ground truth and the reveal checks
read them instead of branching on category names (docs/scenes.md, "Adding an object kind").
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np

from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import Skill

if TYPE_CHECKING:
    from curiousbot.sim.objects.base import BuildContext, SimObject
    from curiousbot.sim.reveal_state import RevealConfig
    from curiousbot.sim.scene import PlacedObject, Pose2, Scene
    from curiousbot.sim.world import SimWorld

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class CategoryDefaults:
    """Size (width along local y, depth along local x, height; metres), mass, colour."""

    size_m: Vec3
    mass_kg: float
    rgb: Vec3


@dataclass(frozen=True)
class HidingSpot:
    """Where a hidden object stands (world frame, metres) and what hides it (a part, say)."""

    x_m: float
    y_m: float
    z_m: float
    host: str


@dataclass(frozen=True)
class HidingRequest:
    """What a host's `place_hidden` decides from: the host, the host or part the scene named
    (`dresser` or `dresser/drawer_1`), where along the host's width this object goes (its
    slot among the objects hidden there), its size, the robot's start and the scene's rng."""

    host: PlacedObject
    host_name: str
    offset_m: float
    size_m: Vec3
    robot_start: Pose2
    rng: np.random.Generator


@dataclass(frozen=True)
class PartBox:
    """A part as the ground truth sees it: an axis-aligned box in its object's local frame
    (origin at the footprint center on the support, +x the front)."""

    name: str  # `<object>/door`, `<object>/drawer_0/handle`
    label: str  # curiousbot.categories
    parent: str  # the object or part it is `of`
    lo_m: Vec3
    hi_m: Vec3
    attributes: Mapping[str, object] = field(default_factory=dict)


@dataclass(frozen=True)
class RevealMeasure:
    """How far a host has been acted on (in `unit`) against the threshold that reveals; a
    `note` says why it does not reveal although the measure passes."""

    measure: float
    threshold: float
    unit: str
    note: str = ""


Builder = Callable[["BuildContext", "PlacedObject"], "SimObject"]
PlaceHidden = Callable[[HidingRequest], HidingSpot]
RevealCheck = Callable[["SimWorld", str, tuple[str, ...], "RevealConfig"], RevealMeasure]
"""(world, host or part name, what it hides, thresholds) -> the measure."""

BEHIND_GAP_M = 0.08  # clearance between a host and what hides behind it


@dataclass(frozen=True)
class ObjectKind:
    """Everything the simulator knows about one category (see the module docstring).

    A host (`hides` set) needs `revealed_by`, `place_hidden` and `reveal`; `inner_floor_m`
    and `headroom_m` bound what fits (None: no bound). `top_z_m` makes it a support that
    objects may stand on (`on_top_of`). `drop_clearance_m` marks a drape: it is dropped
    this far above the tallest object it hides, and `true_z_m` gives its settled height.
    `furniture` says what a robot contact with it counts as; `settings` names the
    scene-file fields only this kind reads.
    """

    category: str
    defaults: CategoryDefaults
    build: Builder
    small: bool = False  # may be hidden, scattered as a distractor and collected
    blocks_floor: bool = True  # False: lies flat (cloth, blanket), others may overlap it
    hides: Relation | None = None  # inside / under / behind
    revealed_by: Skill | None = None
    place_hidden: PlaceHidden | None = None
    inner_floor_m: Callable[[PlacedObject], tuple[float, float]] | None = None
    headroom_m: Callable[[PlacedObject], float] | None = None
    top_z_m: Callable[[PlacedObject], float] | None = None
    drop_clearance_m: float | None = None
    true_z_m: Callable[[PlacedObject, Scene], tuple[float, float] | None] | None = None
    parts: Callable[[PlacedObject], list[PartBox]] | None = None
    reveal: RevealCheck | None = None
    # Furniture the robot must not touch outside manipulation (`curiousbot.sim.contacts`):
    # fixed (does not give way: a base pressing on it is blocked) or movable (a push may
    # move it); None for what the robot may handle (small objects, boxes, cloth).
    furniture: Literal["fixed", "movable"] | None = None
    # The scene-file settings of `ObjectSpec` only this kind reads (`drawers`); the scene
    # schema refuses them on other kinds, which would ignore them.
    settings: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        host_fields = (self.hides, self.revealed_by, self.place_hidden, self.reveal)
        if any(f is None for f in host_fields) and any(f is not None for f in host_fields):
            raise ValueError(
                f"object kind {self.category!r}: a host needs hides, revealed_by, place_hidden"
                " and reveal together (or none of them)"
            )
        if self.revealed_by is not None and self.revealed_by.reveals is not self.hides:
            raise ValueError(
                f"object kind {self.category!r}: {self.revealed_by} reveals what lies"
                f" {self.revealed_by.reveals}, not {self.hides}"
            )

    def part_label(self, obj: PlacedObject, name: str) -> str:
        """The label of `name`: the category for the object itself, else its part's label."""
        if name == obj.name:
            return self.category
        for part in self.parts(obj) if self.parts is not None else []:
            if part.name == name:
                return part.label
        raise KeyError(f"{self.category} {obj.name!r} has no part {name!r}")


def local_to_world(obj: PlacedObject, dx: float, dy: float) -> tuple[float, float]:
    """A point of the object's local floor frame in world coordinates."""
    c, s = math.cos(obj.pose.yaw), math.sin(obj.pose.yaw)
    return obj.pose.x + c * dx - s * dy, obj.pose.y + s * dx + c * dy


def footprint_radius_m(obj: PlacedObject) -> float:
    return 0.5 * math.hypot(obj.size_m[0], obj.size_m[1])


def beneath(request: HidingRequest) -> HidingSpot:
    """On the floor beneath the host (a cloth, a table), at its offset along the width."""
    x, y = local_to_world(request.host, 0.0, request.offset_m)
    return HidingSpot(x, y, 0.0, request.host_name)


def behind(request: HidingRequest) -> HidingSpot:
    """On the floor on the far side of the host as seen from the robot's start."""
    host, start, size_m = request.host, request.robot_start, request.size_m
    away = np.array([host.pose.x - start.x, host.pose.y - start.y])
    norm = float(np.linalg.norm(away))
    direction = away / norm if norm > 1e-6 else np.array([1.0, 0.0])
    side = np.array([-direction[1], direction[0]])
    distance = footprint_radius_m(host) + 0.5 * max(size_m[0], size_m[1]) + BEHIND_GAP_M
    x, y = np.array([host.pose.x, host.pose.y]) + distance * direction + request.offset_m * side
    return HidingSpot(float(x), float(y), 0.0, request.host_name)


def top_z(obj: PlacedObject) -> float:
    """World height of an object's top (where things stand on a table or a shelf)."""
    return obj.z_m + obj.size_m[2]


def joint_position(world: SimWorld, joint: str) -> float:
    """A 1-DoF joint's position (rad or m) in the world's physics state."""
    return float(world.data.qpos[world.model.joint(joint).qposadr[0]])


def pushed_aside(
    world: SimWorld, host: str, hidden: tuple[str, ...], config: RevealConfig
) -> RevealMeasure:
    """How far a pushable host moved on the floor from where the scene placed it."""
    placed = world.scene.object(host).pose
    now = world.body_pose(host)[:2, 3]
    moved_m = math.hypot(now[0] - placed.x, now[1] - placed.y)
    return RevealMeasure(moved_m, config.pushed_m, "m")
