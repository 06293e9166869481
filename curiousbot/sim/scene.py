"""Scene files: the YAML schema (pydantic), validation with clear errors, seeded randomisation.

A scene file describes a room, the robot's start, furniture and objects, and hidden objects
placed `inside` / `under` / `behind` a named host. `load_scene(name_or_path, seed)` reads a
built-in scene or a file, validates it, and draws the randomised initial conditions (pose
jitter, which host hides what, distractors) with `numpy.random.default_rng(seed)`.
The result, a `Scene`, is fully concrete: every pose fixed, every hidden object on one host.
See docs/scenes.md for the format and a worked example.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal, get_args

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from curiousbot import categories as cat
from curiousbot.errors import SceneError
from curiousbot.graph.relation import Relation
from curiousbot.inputs import load_yaml
from curiousbot.sim.objects import OBJECT_KINDS

SCENES_DIR = Path(__file__).parent / "scenes"

# The categories are the object kinds of curiousbot.sim.objects (a test checks that they
# are the shared vocabulary of curiousbot.categories); Literal types so that pydantic lists
# the valid choices in its errors.
CATEGORIES: tuple[str, ...] = tuple(OBJECT_KINDS)
SMALL_CATEGORIES: tuple[str, ...] = tuple(c for c, kind in OBJECT_KINDS.items() if kind.small)
if TYPE_CHECKING:
    Category = str
    SmallCategory = str
else:
    Category = Literal[CATEGORIES]
    SmallCategory = Literal[SMALL_CATEGORIES]
Task = Literal[
    "flip_boxes",
    "open_drawers",
    "check_underneath",
    "push_boxes",
    "lift_cloth",
    "household",
    "custom",
]
TASKS: tuple[str, ...] = get_args(Task)
# Which host categories may hide something, and how; which carry objects on their top.
HOSTS: dict[str, tuple[str, ...]] = {
    relation.value: tuple(c for c, kind in OBJECT_KINDS.items() if kind.hides is relation)
    for relation in (Relation.INSIDE, Relation.UNDER, Relation.BEHIND)
}
SUPPORTS: tuple[str, ...] = tuple(c for c, kind in OBJECT_KINDS.items() if kind.top_z_m)
# Scene-file settings of one kind each (`drawers`: drawer_unit) -> the kinds that read them.
KIND_SETTINGS: dict[str, tuple[str, ...]] = {
    name: tuple(c for c, kind in OBJECT_KINDS.items() if name in kind.settings)
    for name in sorted({name for kind in OBJECT_KINDS.values() for name in kind.settings})
}
MAX_NAME_CHARS = 48
MAX_SCENE_NAME_CHARS = 64
_NAME = re.compile(rf"^[a-z][a-z0-9_]{{0,{MAX_NAME_CHARS - 1}}}$")
SCENE_NAME = re.compile(rf"^[a-z0-9_]{{1,{MAX_SCENE_NAME_CHARS}}}$")
"""Scene names (the file's `name:` and the built-in names the CLI takes), docs/scenes.md."""
MIN_PARTITION_M = 0.05
"""Shortest partition wall (a shorter one is a typo, and MuJoCo refuses a zero length)."""
Vec3 = tuple[float, float, float]
Unit = Annotated[float, Field(ge=0.0, le=1.0)]
Rgb = tuple[Unit, Unit, Unit]
"""A colour: red, green, blue in [0, 1]."""


class _Model(BaseModel):
    # NaN and infinity are refused in every number (`.inf` in a yaw made math.cos fail).
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Pose2(_Model):
    """A planar pose on the floor: metres and radians in the world (room) frame."""

    x: float
    y: float
    yaw: float = 0.0


class Jitter(_Model):
    """Uniform randomisation around a pose: +- x_m, +- y_m, +- yaw_rad."""

    x_m: float = Field(0.0, ge=0.0)
    y_m: float = Field(0.0, ge=0.0)
    yaw_rad: float = Field(0.0, ge=0.0, le=math.pi)


class Wall(_Model):
    """An extra wall segment (partition) from `start` to `end` (metres, floor plane)."""

    start: tuple[float, float]
    end: tuple[float, float]
    thickness_m: float = Field(0.1, gt=0.0, le=0.5)


class Room(_Model):
    """The room spans [0, size_m[0]] x [0, size_m[1]] on the floor (z = 0)."""

    size_m: tuple[
        Annotated[float, Field(ge=1.5, le=20.0)], Annotated[float, Field(ge=1.5, le=20.0)]
    ]
    wall_height_m: float = Field(2.2, gt=0.2, le=4.0)
    walls: list[Literal["north", "south", "east", "west"]] = Field(
        default_factory=lambda: ["north", "south", "east", "west"]  # type: ignore[arg-type]
    )
    partitions: list[Wall] = Field(default_factory=list)
    floor_rgb: Rgb = (0.55, 0.45, 0.35)
    wall_rgb: Rgb = (0.82, 0.80, 0.74)
    layout: str = "custom"  # a name for the room layout (reports and listings)

    @field_validator("walls")
    @classmethod
    def _walls_once(cls, walls: list[str]) -> list[str]:
        twice = next((side for i, side in enumerate(walls) if side in walls[:i]), None)
        if twice is not None:
            raise ValueError(f"{twice!r} twice; name each of north, south, east, west once")
        return walls


class RobotStart(_Model):
    start: Pose2
    jitter: Jitter = Jitter()


class ObjectSpec(_Model):
    """A piece of furniture or an object in view.

    `pose` is the center of its footprint on the floor; its front (doors, drawers, handles)
    faces local +x, turned by `yaw`. `on_top_of` names a table (or shelf) it stands on instead.
    `size_m` (width along local y, depth along local x, height) defaults per category.
    """

    name: str
    category: Category
    pose: Pose2
    jitter: Jitter = Jitter()
    size_m: Vec3 | None = None
    mass_kg: float | None = Field(None, gt=0.0, le=200.0)
    rgb: Rgb | None = None
    on_top_of: str | None = None  # (not `on`: YAML 1.1 reads a bare `on` as true)
    # Settings of one kind each (`ObjectKind.settings`), refused on the others:
    drawers: int = Field(3, ge=1, le=5)  # drawer units
    upside_down: bool = True  # boxes: an open-top box lying over what it hides
    skirt_m: float = Field(0.0, ge=0.0, le=1.0)  # tables: apron depth below the top

    @field_validator("name")
    @classmethod
    def _check_name(cls, value: str) -> str:
        if not _NAME.match(value):
            raise ValueError(
                f"{_shown(value)} is not a valid name (a lowercase letter, then lowercase"
                f" letters, digits, _; at most {MAX_NAME_CHARS} characters)"
            )
        return value

    @field_validator("size_m")
    @classmethod
    def _check_size(cls, value: Vec3 | None) -> Vec3 | None:
        if value is not None and not all(0.02 <= v <= 5.0 for v in value):
            raise ValueError(f"every size must lie in [0.02, 5.0] m, got {list(value)}")
        return value

    @model_validator(mode="after")
    def _check_kind_settings(self) -> ObjectSpec:
        own = OBJECT_KINDS[self.category].settings
        for name in sorted(self.model_fields_set & KIND_SETTINGS.keys() - set(own)):
            raise ValueError(
                f"{name} is a setting of {' and '.join(KIND_SETTINGS[name])}, not of"
                f" {self.category}; remove it"
            )
        return self


class HiddenSpec(_Model):
    """A small object hidden `inside`, `under` or `behind` a host.

    Give exactly one of the three; a list of hosts means the seed picks one. A host may be
    a drawer by its part name (`dresser/drawer_1`); naming a drawer unit picks a drawer.
    """

    name: str
    category: SmallCategory
    inside: str | list[str] | None = None
    under: str | list[str] | None = None
    behind: str | list[str] | None = None
    rgb: Rgb | None = None

    @field_validator("name")
    @classmethod
    def _check_name(cls, value: str) -> str:
        return ObjectSpec._check_name(value)

    @model_validator(mode="after")
    def _one_placement(self) -> HiddenSpec:
        given = [r for r in ("inside", "under", "behind") if getattr(self, r) is not None]
        if len(given) != 1:
            raise ValueError(
                f"give exactly one of inside, under, behind (got {', '.join(given) or 'none'})"
            )
        hosts = getattr(self, given[0])
        if isinstance(hosts, list) and not hosts:
            raise ValueError(f"{given[0]}: the list of hosts is empty")
        return self

    @property
    def relation(self) -> str:
        return next(r for r in ("inside", "under", "behind") if getattr(self, r) is not None)

    @property
    def host_choices(self) -> list[str]:
        hosts = getattr(self, self.relation)
        return [hosts] if isinstance(hosts, str) else list(hosts)


class Distractors(_Model):
    """Small objects scattered on the free floor; `count` is drawn in [min, max]."""

    count: tuple[int, int] = (0, 0)
    categories: list[SmallCategory] = Field(
        default_factory=lambda: list(cat.SMALL_OBJECTS)  # type: ignore[arg-type]
    )

    @field_validator("count")
    @classmethod
    def _check_count(cls, value: tuple[int, int]) -> tuple[int, int]:
        if not 0 <= value[0] <= value[1] <= 10:
            raise ValueError(f"need 0 <= min <= max <= 10, got {list(value)}")
        return value


class SceneFile(_Model):
    """The document a scene YAML holds (before randomisation)."""

    name: str
    task: Task = "custom"
    description: str = ""
    room: Room
    robot: RobotStart
    objects: list[ObjectSpec] = Field(default_factory=list)
    hidden: list[HiddenSpec] = Field(default_factory=list)
    distractors: Distractors = Distractors()

    @field_validator("name")
    @classmethod
    def _check_scene_name(cls, value: str) -> str:
        if not SCENE_NAME.match(value):
            raise ValueError(
                f"{_shown(value)} is not a valid scene name (lowercase letters, digits, _;"
                f" at most {MAX_SCENE_NAME_CHARS} characters)"
            )
        return value

    @model_validator(mode="after")
    def _check_references(self) -> SceneFile:
        names: dict[str, str] = {}
        for index, obj in enumerate(self.objects):
            if obj.name in names:
                raise ValueError(f"objects[{index}].name: duplicate name {obj.name!r}")
            names[obj.name] = obj.category
        for index, hidden in enumerate(self.hidden):
            if hidden.name in names:
                raise ValueError(f"hidden[{index}].name: duplicate name {hidden.name!r}")
            names[hidden.name] = hidden.category
        sx, sy = self.room.size_m
        for index, wall in enumerate(self.room.partitions):
            where = f"room.partitions[{index}]"
            for end in ("start", "end"):
                x, y = getattr(wall, end)
                if not (0.0 <= x <= sx and 0.0 <= y <= sy):
                    raise ValueError(
                        f"{where}.{end}: ({x}, {y}) lies outside the room [0, {sx}] x [0, {sy}]"
                    )
            length = math.dist(wall.start, wall.end)
            if length < MIN_PARTITION_M:
                raise ValueError(
                    f"{where}: from {list(wall.start)} to {list(wall.end)} is {length:.3g} m long,"
                    f" shorter than {MIN_PARTITION_M} m"
                )
        for index, obj in enumerate(self.objects):
            where = f"objects[{index}]"
            if obj.on_top_of is not None:
                support = obj.on_top_of
                valid = [
                    o.name for o in self.objects if o.category in SUPPORTS and o.name != obj.name
                ]
                if support == obj.name:
                    raise ValueError(
                        f"{where}.on_top_of: {support!r} is the object itself; an object stands"
                        f" on another {' or '.join(SUPPORTS)}; valid: {valid}"
                    )
                if support not in names:
                    raise ValueError(
                        f"{where}.on_top_of: no {' or '.join(SUPPORTS)} named {support!r};"
                        f" valid: {valid}"
                    )
                if names[support] not in SUPPORTS:
                    raise ValueError(
                        f"{where}.on_top_of: {support!r} is a {names[support]}; only a"
                        f" {' or '.join(SUPPORTS)} can carry objects"
                    )
            if not (0.0 < obj.pose.x < sx and 0.0 < obj.pose.y < sy):
                raise ValueError(
                    f"{where}.pose: ({obj.pose.x}, {obj.pose.y}) lies outside the room"
                    f" [0, {sx}] x [0, {sy}]"
                )
        start = self.robot.start
        if not (0.0 < start.x < sx and 0.0 < start.y < sy):
            raise ValueError(f"robot.start: ({start.x}, {start.y}) lies outside the room")
        for index, hidden in enumerate(self.hidden):
            relation = hidden.relation
            for host in hidden.host_choices:
                where = f"hidden[{index}].{relation}"
                base = host.split("/")[0]
                if base not in names or base == hidden.name:
                    valid = [o.name for o in self.objects if o.category in HOSTS[relation]]
                    raise ValueError(f"{where}: no object named {host!r}; valid hosts: {valid}")
                category = names[base]
                if category not in HOSTS[relation]:
                    raise ValueError(
                        f"{where}: {host!r} is a {category}, which cannot hide things"
                        f" {relation} it; valid categories: {', '.join(HOSTS[relation])}"
                    )
                if "/" in host:
                    if category != cat.DRAWER_UNIT:
                        raise ValueError(
                            f"{where}: {host!r} names a drawer of {base!r}, but a {category}"
                            f" has no drawers; write {relation}: {base} (only a drawer_unit's"
                            " drawers can be named)"
                        )
                    match = re.fullmatch(r"drawer_(\d+)", host.split("/", 1)[1])
                    unit = next(o for o in self.objects if o.name == base)
                    if match is None or int(match[1]) >= unit.drawers:
                        valid = [f"{base}/drawer_{i}" for i in range(unit.drawers)]
                        raise ValueError(f"{where}: no part named {host!r}; valid: {valid}")
        return self


# -- the concrete scene ------------------------------------------------------------------


class PlacedObject(_Model):
    """One object with its pose drawn: what the world builder and ground truth read."""

    name: str
    category: str
    pose: Pose2
    z_m: float = 0.0  # height of the object's bottom (a table top, a drawer floor)
    size_m: Vec3
    mass_kg: float
    rgb: Vec3
    on: str | None = None  # the table/shelf it stands on
    drawers: int = 3
    upside_down: bool = True
    skirt_m: float = 0.0
    hidden: bool = False
    relation: str | None = None  # hidden objects: inside / under / behind
    host: str | None = None  # hidden objects: the host object or part name


class Scene(_Model):
    """A scene with every randomised choice made (poses, hosts, distractors)."""

    name: str
    task: str
    description: str
    seed: int
    room: Room
    robot_start: Pose2
    objects: list[PlacedObject]

    def object(self, name: str) -> PlacedObject:
        for obj in self.objects:
            if obj.name == name:
                return obj
        raise SceneError(
            f"scene {self.name!r} has no object {name!r}; known: {[o.name for o in self.objects]}"
        )

    @property
    def hidden_objects(self) -> list[PlacedObject]:
        return [o for o in self.objects if o.hidden]


def _field_path(loc: tuple[Any, ...]) -> str:
    path = ""
    for part in loc:
        if isinstance(part, int):
            path += f"[{part}]"
        elif isinstance(part, str) and (
            part.startswith(("str", "list[", "function-")) or part in ("tuple",)
        ):
            continue
        else:
            path += f".{part}" if path else str(part)
    return path  # empty for a model-level error, whose message names its own field


def parse_scene_file(data: Any, source: str = "<scene>") -> SceneFile:
    """Validate a parsed YAML document; errors name the field and the problem."""
    if not isinstance(data, dict):
        raise SceneError(
            f"{source}: expected a mapping at the top level, got {type(data).__name__}"
        )
    for section in ("objects", "hidden"):
        for index, item in enumerate(data.get(section) or []):
            if isinstance(item, dict) and any(isinstance(key, bool) for key in item):
                raise SceneError(
                    f"{source}: {section}[{index}]: a key reads as a boolean (YAML takes a bare"
                    " on/off/yes/no as true/false); write on_top_of: instead of on:"
                )
    try:
        return SceneFile.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        message = first["msg"].removeprefix("Value error, ")
        where = _field_path(first["loc"])
        scalar = isinstance(first.get("input"), str | int | float | bool)
        if first["type"] != "value_error" and scalar:
            message = f"{message}, got {first['input']!r}"
        if first["type"] == "extra_forbidden":
            message = "unknown field"
        elif first["type"] == "missing":
            message = "required field missing"
        location = f"{where}: " if where else ""
        raise SceneError(f"{source}: {location}{message}") from None


def _shown(value: object) -> str:
    """`repr` cut to a readable length, so that an error stays one short line."""
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:57]}... ({len(str(value))} characters)"


def list_scenes() -> list[str]:
    """Names of the built-in scenes."""
    return sorted(p.stem for p in SCENES_DIR.glob("*.yaml"))


def scene_path(name_or_path: str | Path) -> Path:
    """The file behind a built-in scene name or a path, without reading it.

    A `.yaml`/`.yml` name, a name with a folder in it and an existing file are paths;
    anything else is a built-in scene name, which follows the scene-name rule (lowercase
    letters, digits, _), so `../x` never resolves inside the built-in folder.
    """
    text = str(name_or_path)
    path = Path(name_or_path)
    looks_like_path = path.suffix in (".yaml", ".yml") or "/" in text or os.sep in text
    if not looks_like_path:
        try:
            looks_like_path = path.is_file()
        except (OSError, ValueError):
            looks_like_path = False
    if looks_like_path:
        return path
    if SCENE_NAME.match(text) and text in list_scenes():
        return SCENES_DIR / f"{text}.yaml"
    raise SceneError(
        f"unknown scene {_shown(text)}; built-in scenes: {', '.join(list_scenes())}"
        " (or give a path to a .yaml file)"
    )


def read_scene_file(name_or_path: str | Path) -> SceneFile:
    """Read and validate a built-in scene (by name) or a YAML file (by path); the YAML is
    read by `curiousbot.inputs.load_yaml` (duplicate keys and deep nesting refused)."""
    path = scene_path(name_or_path)
    return parse_scene_file(load_yaml(path, SceneError, "scene"), source=str(path))


def load_scene(name_or_path: str | Path, seed: int = 0) -> Scene:
    """A built-in scene name or a YAML path, with its random choices drawn from `seed`.

    Errors name the file: a bad seed, a bad document, the layout checks of
    `layout.realize` (overlaps, the robot's place, hidden objects that do not fit) and
    objects too small for their parts (`world.build_spec` is run once, without compiling:
    a few ms).
    """
    from curiousbot.sim.layout import realize
    from curiousbot.sim.world import build_spec

    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise SceneError(f"seed {seed!r}: a seed is an integer >= 0")
    path = scene_path(name_or_path)
    scene_file = read_scene_file(path)
    try:
        scene = realize(scene_file, np.random.default_rng(seed), int(seed))
        build_spec(scene)
    except SceneError as exc:
        raise SceneError(f"{path}: {exc}") from None
    return scene
