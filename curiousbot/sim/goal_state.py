"""Does an object rest on the blanket? Read from the physics state (evaluation only).

The retrieval goal (`--goal "collect toy"`) is met when the object lies on a blanket: its
center inside the blanket's footprint, touching the blanket, at rest and no longer held
by the gripper. The target is a scene object's name or a category label (any object of
that label counts).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import mujoco
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from curiousbot import categories as cat
from curiousbot.errors import SceneError
from curiousbot.sim.robot_model import grasp_weld_name
from curiousbot.sim.scene import Scene
from curiousbot.sim.world import SimWorld

# Words a goal text may carry around the object: "collect the toy", "bring a ball".
_GOAL_WORDS = {"collect", "find", "fetch", "bring", "get", "put", "pick", "up", "the", "a", "an"}


class GoalConfig(BaseModel):
    """When an object counts as resting on the blanket."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    rest_speed_mps: float = Field(0.05, gt=0.0)  # linear speed of the object
    rest_spin_rps: float = Field(0.5, gt=0.0)  # angular speed of the object


@dataclass(frozen=True)
class GoalState:
    """The goal's state: `satisfied` when `object` rests on `blanket`.

    For a label the candidate reported is one that satisfies the goal, else the one
    nearest a blanket. `note` says what is missing.
    """

    target: str
    satisfied: bool
    object: str | None
    blanket: str | None
    inside_footprint: bool
    touching: bool
    at_rest: bool
    held: bool
    distance_m: float  # object center to blanket center, horizontally
    note: str = ""


def goal_target(goal: str, scene: Scene) -> str:
    """The object a goal text names: a scene object name or a category label.

    "collect toy", "collect the toy" and "toy" all give `toy`; an unknown object raises a
    `SceneError` listing the valid names and labels.
    """
    words = [w for w in re.split(r"[\s,.]+", goal.strip().lower()) if w]
    words = [w for w in words if w not in _GOAL_WORDS]
    names = {o.name for o in scene.objects}
    labels = {o.category for o in scene.objects}
    candidates = ["_".join(words), *reversed(words)]
    for candidate in candidates:
        if candidate in names or candidate in labels:
            return candidate
    valid = sorted(n for n in names | labels if n in labels or not n.startswith("distractor_"))
    raise SceneError(
        f"goal {goal!r} names no object of scene {scene.name!r}; valid: {', '.join(valid)}"
    )


def _body_geoms(world: SimWorld, name: str) -> set[int]:
    return set(world.objects[name].geom_ids)


def _touching(world: SimWorld, a: set[int], b: set[int]) -> bool:
    data = world.data
    if not data.ncon:
        return False
    geoms = data.contact.geom[: data.ncon]
    first = np.isin(geoms[:, 0], list(a)) & np.isin(geoms[:, 1], list(b))
    second = np.isin(geoms[:, 1], list(a)) & np.isin(geoms[:, 0], list(b))
    return bool((first | second).any())


def _held(world: SimWorld, name: str) -> bool:
    eq_id = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_EQUALITY, grasp_weld_name(name))
    return eq_id >= 0 and bool(world.data.eq_active[eq_id])


def _state(world: SimWorld, target: str, name: str, blanket: str, config: GoalConfig) -> GoalState:
    obj_pose = world.body_pose(name)
    blanket_pose = world.body_pose(blanket)
    width, depth, _ = world.scene.object(blanket).size_m
    local = np.linalg.inv(blanket_pose) @ obj_pose[:, 3]
    inside = bool(abs(local[0]) <= depth / 2.0 and abs(local[1]) <= width / 2.0)
    touching = _touching(world, _body_geoms(world, name), _body_geoms(world, blanket))
    joint = world.objects[name].free_joint
    at_rest = True
    if joint is not None:
        dof = world.model.joint(joint).dofadr[0]
        velocity = world.data.qvel[dof : dof + 6]
        at_rest = (
            float(np.linalg.norm(velocity[:3])) < config.rest_speed_mps
            and float(np.linalg.norm(velocity[3:])) < config.rest_spin_rps
        )
    held = _held(world, name)
    distance = math.hypot(*(obj_pose[:2, 3] - blanket_pose[:2, 3]))
    missing = [
        text
        for ok, text in (
            (inside, "outside the blanket's footprint"),
            (touching, "not touching the blanket"),
            (at_rest, "still moving"),
            (not held, "still held by the gripper"),
        )
        if not ok
    ]
    note = f"{name!r}: " + ", ".join(missing) if missing else ""
    satisfied = not missing
    return GoalState(
        target, satisfied, name, blanket, inside, touching, at_rest, held, distance, note
    )


def goal_state(world: SimWorld, target: str, config: GoalConfig | None = None) -> GoalState:
    """Whether `target` (an object name, or any object of a label) rests on a blanket."""
    config = config or GoalConfig()
    scene = world.scene
    names = {o.name for o in scene.objects}
    objects = (
        [target] if target in names else [o.name for o in scene.objects if o.category == target]
    )
    if not objects:
        raise SceneError(
            f"no object named or labelled {target!r} in scene {scene.name!r}; valid:"
            f" {', '.join(sorted(names | {o.category for o in scene.objects}))}"
        )
    blankets = [o.name for o in scene.objects if o.category == cat.BLANKET]
    if not blankets:
        return GoalState(
            target,
            False,
            objects[0],
            None,
            False,
            False,
            False,
            False,
            math.inf,
            f"scene {scene.name!r} has no blanket",
        )
    states = [_state(world, target, o, b, config) for o in objects for b in blankets]
    return min(states, key=lambda s: (not s.satisfied, s.distance_m))
