"""Contacts between the robot and the room, counted as distinct events (evaluation only).

The issue's rule: outside manipulation the robot touches no furniture. `ContactMonitor`
reads MuJoCo's contact list each time it is ticked (the sim robot ticks it with every
control tick) and turns touching into *events*: one event per robot part and thing
touched, from first contact until they have been apart for `debounce_s` (contacts flicker
while pressing or sliding; a flicker is not a new event). Robot parts are the arm (links,
gripper, fingers: what manipulates) and the base (body box and legs). What is touched is
classed by what it is:

| class | what | |
|---|---|---|
| `floor` | the floor plane | |
| `wall` | outer walls and partitions | fixed |
| `fixed_furniture` | cabinet, drawer unit, table, sofa, shelf, blanket, and their parts | fixed |
| `movable_furniture` | chair, large box (a base push may move them) | |
| `object` | small objects, boxes, cloth | |

Furniture is what each object kind's record says (`ObjectKind.furniture`).

`fixed` things do not give way: `SimRobot.move_base` stops when its base presses on one.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import asdict, dataclass
from enum import StrEnum
from typing import Any

import mujoco
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.sim.objects import OBJECT_KINDS
from curiousbot.sim.robot_model import BASE_BODY, PREFIX
from curiousbot.sim.world import SimWorld

ARM_ROOT_BODY = PREFIX + "link_sh0"  # every body from the shoulder on is the arm


class ContactClass(StrEnum):
    """What the robot touched (see the module docstring)."""

    FLOOR = "floor"
    WALL = "wall"
    FIXED_FURNITURE = "fixed_furniture"
    MOVABLE_FURNITURE = "movable_furniture"
    OBJECT = "object"

    @property
    def is_furniture(self) -> bool:
        """Furniture: fixed pieces and movable large objects (chair, carton)."""
        return self in (ContactClass.FIXED_FURNITURE, ContactClass.MOVABLE_FURNITURE)

    @property
    def is_fixed(self) -> bool:
        """Does not give way when pushed (walls, fixed furniture)."""
        return self in (ContactClass.WALL, ContactClass.FIXED_FURNITURE)


class RobotPart(StrEnum):
    """Which part of the robot touched: the arm (and gripper) or the base (body, legs)."""

    ARM = "arm"
    BASE = "base"


_FURNITURE_CLASS = {
    "fixed": ContactClass.FIXED_FURNITURE,
    "movable": ContactClass.MOVABLE_FURNITURE,
    None: ContactClass.OBJECT,
}


def contact_class(category: str) -> ContactClass:
    """The contact class of a scene object category: its object kind's `furniture`."""
    kind = OBJECT_KINDS.get(category)
    return _FURNITURE_CLASS[None if kind is None else kind.furniture]


class ContactConfig(BaseModel):
    """How contacts become events."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    # Apart for less than this, a part and a thing continue the same event.
    debounce_s: float = Field(0.3, ge=0.0)


@dataclass(frozen=True)
class ContactEvent:
    """One contact event: `part` touched `other` (an object's scene name, `floor` or a
    wall's geom name) from `start_s` to `end_s` (simulated seconds; the last moment seen
    touching), pressing with up to `peak_force_n` newtons along the contact normals."""

    part: RobotPart
    other: str
    other_class: ContactClass
    start_s: float
    end_s: float
    peak_force_n: float

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out["part"], out["other_class"] = self.part.value, self.other_class.value
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ContactEvent:
        return cls(
            RobotPart(data["part"]),
            str(data["other"]),
            ContactClass(data["other_class"]),
            float(data["start_s"]),
            float(data["end_s"]),
            float(data["peak_force_n"]),
        )


@dataclass(frozen=True)
class ContactSummary:
    """Event counts: per part and class, per thing touched (by part), and in total."""

    by_part_class: dict[str, dict[str, int]]
    by_other: dict[str, dict[str, int]]
    total: int

    def count(self, part: RobotPart | str, *classes: ContactClass | str) -> int:
        row = self.by_part_class.get(str(part), {})
        return sum(row.get(str(c), 0) for c in classes) if classes else sum(row.values())

    def to_dict(self) -> dict[str, Any]:
        return {"by_part_class": self.by_part_class, "by_other": self.by_other, "total": self.total}


def summarize(events: list[ContactEvent]) -> ContactSummary:
    """Count `events` per part and class and per thing touched."""
    by_part_class: dict[str, Counter[str]] = {p.value: Counter() for p in RobotPart}
    by_other: dict[str, Counter[str]] = {}
    for event in events:
        by_part_class[event.part.value][event.other_class.value] += 1
        by_other.setdefault(event.other, Counter())[event.part.value] += 1
    return ContactSummary(
        {part: dict(sorted(c.items())) for part, c in by_part_class.items()},
        {other: dict(sorted(c.items())) for other, c in sorted(by_other.items())},
        len(events),
    )


class ContactMonitor:
    """Counts contact events between the robot and everything else in one `SimWorld`."""

    def __init__(self, world: SimWorld, config: ContactConfig | None = None) -> None:
        self.world = world
        self.config = config or ContactConfig()
        model = world.model
        # Lookup tables with one extra entry at index -1 for "no geom" / "no flex".
        self._geom_part = np.full(model.ngeom + 1, -1, dtype=np.int64)
        self._geom_other = np.full(model.ngeom + 1, -1, dtype=np.int64)
        self._flex_other = np.full(model.nflex + 1, -1, dtype=np.int64)
        self._others: list[tuple[str, ContactClass]] = []
        index_of: dict[str, int] = {}

        def other(name: str, kind: ContactClass) -> int:
            if name not in index_of:
                index_of[name] = len(self._others)
                self._others.append((name, kind))
            return index_of[name]

        parts = (RobotPart.ARM, RobotPart.BASE)
        base, arm = model.body(BASE_BODY).id, model.body(ARM_ROOT_BODY).id
        for body in range(model.nbody):
            if _has_ancestor(model, body, arm):
                self._mark_body(body, parts.index(RobotPart.ARM))
            elif _has_ancestor(model, body, base):
                self._mark_body(body, parts.index(RobotPart.BASE))
        self._parts = parts
        for obj in world.objects.values():
            kind = contact_class(obj.category)
            self._geom_other[obj.geom_ids] = other(obj.name, kind)
            for segment in obj.segments:
                for flex in segment.flexes:
                    flex_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, flex)
                    self._flex_other[flex_id] = other(obj.name, kind)
        for geom in range(model.ngeom):
            if self._geom_part[geom] >= 0 or self._geom_other[geom] >= 0:
                continue
            body = int(model.geom_bodyid[geom])
            if body == 0:  # the world body: floor and walls
                name = model.geom(geom).name or f"geom_{geom}"
                kind = ContactClass.FLOOR if name.endswith("floor") else ContactClass.WALL
                self._geom_other[geom] = other(name.removeprefix("world/"), kind)
            else:  # a body no object claims (none today): count it as an object
                self._geom_other[geom] = other(model.body(body).name, ContactClass.OBJECT)
        self.events: list[ContactEvent] = []
        self._open: dict[tuple[int, int], int] = {}  # (part, other) -> index into events
        self._touching: dict[tuple[int, int], float] = {}  # at the last update: force
        self._force = np.zeros(6)

    def _mark_body(self, body: int, part: int) -> None:
        self._geom_part[:-1][self.world.model.geom_bodyid == body] = part

    # -- ticking ---------------------------------------------------------------------------
    def update(self) -> None:
        """Read the contacts at the world's current time and extend or open events."""
        model, data = self.world.model, self.world.data
        now = float(data.time)
        touching: dict[tuple[int, int], float] = {}
        if data.ncon:
            geoms = data.contact.geom[: data.ncon]
            parts = self._geom_part[geoms]
            robot_rows = np.flatnonzero((parts[:, 0] >= 0) != (parts[:, 1] >= 0))
            if robot_rows.size:
                flexes = data.contact.flex[: data.ncon]
                for row in robot_rows:
                    side = 0 if parts[row, 0] >= 0 else 1
                    geom, flex = int(geoms[row, 1 - side]), int(flexes[row, 1 - side])
                    other = self._geom_other[geom] if geom >= 0 else self._flex_other[flex]
                    if other < 0:
                        continue
                    mujoco.mj_contactForce(model, data, int(row), self._force)
                    key = (int(parts[row, side]), int(other))
                    touching[key] = max(touching.get(key, 0.0), abs(float(self._force[0])))
        for key, force in touching.items():
            index = self._open.get(key)
            if index is None:
                name, kind = self._others[key[1]]
                self._open[key] = len(self.events)
                self.events.append(ContactEvent(self._parts[key[0]], name, kind, now, now, force))
            else:
                event = self.events[index]
                self.events[index] = ContactEvent(
                    event.part,
                    event.other,
                    event.other_class,
                    event.start_s,
                    now,
                    max(event.peak_force_n, force),
                )
        for key, index in list(self._open.items()):
            if key not in touching and now - self.events[index].end_s > self.config.debounce_s:
                del self._open[key]
        self._touching = touching

    # -- queries -------------------------------------------------------------------------
    def touching(
        self, part: RobotPart | None = None, classes: tuple[ContactClass, ...] | None = None
    ) -> dict[str, float]:
        """What touched the robot (or one part) at the last update, with the largest
        normal force (N) per thing, optionally only things of the given classes."""
        out: dict[str, float] = {}
        for (part_index, other), force in self._touching.items():
            name, kind = self._others[other]
            if part is not None and self._parts[part_index] is not part:
                continue
            if classes is not None and kind not in classes:
                continue
            out[name] = max(out.get(name, 0.0), force)
        return out

    def classes(self) -> dict[str, ContactClass]:
        """The contact class of everything the robot can touch, by name."""
        return dict(self._others)

    def summary(self) -> ContactSummary:
        return summarize(self.events)

    # -- checkpoints ---------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue counting exactly (JSON-compatible)."""
        return {
            "events": [e.to_dict() for e in self.events],
            "open": [[p, o, i] for (p, o), i in self._open.items()],
            "touching": [[p, o, f] for (p, o), f in self._touching.items()],
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.events = [ContactEvent.from_dict(e) for e in state["events"]]
        self._open = {(int(p), int(o)): int(i) for p, o, i in state["open"]}
        self._touching = {(int(p), int(o)): float(f) for p, o, f in state["touching"]}


def _has_ancestor(model: mujoco.MjModel, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = int(model.body_parentid[body])
    return False


__all__ = [
    "ContactClass",
    "ContactConfig",
    "ContactEvent",
    "ContactMonitor",
    "ContactSummary",
    "RobotPart",
    "contact_class",
    "summarize",
]
