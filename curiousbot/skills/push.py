"""`push`: come to a chair's or a carton's side and push it sideways, out of the way.

What hides behind an object is behind it *as seen from where the robot looked at it*, so
the push goes across that line of sight, along the face normal nearest to it (a flat face
against the robot's front slides straight instead of turning). Of the two sides, the
program takes the one where the object's footprint can slide furthest into free floor (no
other node's footprint, no wall or space beyond the room, no measured surface in the voxel
map) and where the robot itself has room to stand, then:

1. walks round the object (never through it) to a pose facing its side face from
   `look_gap_m`, far enough for the depth camera, and looks: the side face, seen from near,
   fixes the object's depth and the face's position (points from afar are sparse and only
   show its front);
2. drives straight through the object's centre line until the body front is `push_m`
   past where the face was (a base push: the front meets the face, then carries it on);
3. backs off and turns to face both where the object went and the floor it uncovered,
   so that the next look (the loop's, or its own when `notify_action` is given: then the
   graph updates the node in place and the program checks it moved) shows what was behind.

The program reads only the node's points, the voxel map and its own motions; the outcome
it reports (`pushed_m` from the base's travel past the face, `moved_m` from the node's
footprint before and after) is its own view, never ground truth.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.graph.node import NodeId
from curiousbot.graph.skill import Skill
from curiousbot.robots.base import MotionResult, SE2Pose
from curiousbot.skills.approach_pose import drive, pose_facing, route_around, travel_time_s
from curiousbot.skills.approach_shape import Footprint, footprint_of
from curiousbot.skills.approach_space import RobotBody, Space, obstacles_of
from curiousbot.skills.base import FailureReason, SkillContext, SkillResult

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]


class PushConfig(BaseModel):
    """How far and how to push. Distances in metres along the push direction."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    body: RobotBody = RobotBody()
    push_m: float = Field(0.5, gt=0.0)  # how far the body front carries the face
    min_push_m: float = Field(0.3, gt=0.0)  # less than this does not clear the view
    clearance_m: float = Field(0.1, ge=0.0)  # kept from whatever the object would meet
    look_gap_m: float = Field(0.65, gt=0.0)  # body front to the face while looking at it
    back_off_m: float = Field(0.4, ge=0.0)
    align_max_rad: float = Field(0.45, ge=0.0)  # push along a face normal this close
    fan_rad: float = Field(0.8, ge=0.0)  # directions tried off straight across ...
    fan_step_rad: float = Field(0.2, gt=0.0)  # ... in these steps
    behind_m: float = Field(0.35, gt=0.0)  # how far behind the object to look afterwards
    min_points: int = Field(20, ge=3)
    moved_min_m: float = Field(0.2, ge=0.0)  # the node must have moved this far (if checked)
    attempts: int = Field(2, ge=1)
    stroke_slack_s: float = Field(3.0, gt=0.0)


@dataclass(frozen=True)
class PushPlan:
    """A chosen push: unit `direction`, how far (`push_m`), where the robot looks from
    (`look_pose`, world frame), and the score it won by (lower is better)."""

    direction: FloatArray
    push_m: float
    look_pose: SE2Pose
    score: float
    free_m: float  # free floor ahead of the object along `direction`
    lateral: float  # share of the push across the line of sight
    stand_blocked: float  # share of the robot's standing floor taken (objects, walls)


def _perp(vector: FloatArray) -> FloatArray:
    return np.array([-vector[1], vector[0]])


def _rotated(vector: FloatArray, angle: float) -> FloatArray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]])


def candidate_directions(
    footprint: Footprint, sight: FloatArray, config: PushConfig
) -> list[FloatArray]:
    """Push directions to weigh: across the line of sight `sight` both ways, turned by up
    to `fan_rad` in `fan_step_rad` steps (when straight across is blocked), and the face
    normals within `align_max_rad` of straight across (a face square to the robot's front
    slides without turning)."""
    out: list[FloatArray] = []
    steps = round(config.fan_rad / config.fan_step_rad)
    for sign in (1.0, -1.0):
        sideways = sign * _perp(sight)
        for k in range(-steps, steps + 1):
            out.append(_rotated(sideways, k * config.fan_step_rad))
        normal, angle = footprint.face_normal_near(sideways)
        if angle <= config.align_max_rad:
            out.append(normal)
    return out


def plan_push(
    footprint: Footprint,
    viewer_xy: FloatArray,
    space: Space,
    config: PushConfig,
    here: SE2Pose | None = None,
) -> PushPlan:
    """The best push of `footprint` out of the line of sight from `viewer_xy`.

    Each candidate direction is scored by how far across the line of sight the object
    would travel (limited by the free floor ahead of it, less `clearance_m`), whether the
    robot has room to stand behind it (objects and walls there rule a side out; unseen
    space counts against it), how square it is to the sight line, and the walk there.
    """
    away = footprint.centre - np.asarray(viewer_xy, dtype=np.float64)
    if float(np.linalg.norm(away)) < 1e-6:
        away = np.array([1.0, 0.0])
    sight = away / float(np.linalg.norm(away))
    body = config.body
    top = footprint.z_max_m
    z_range = (0.1, max(0.15, min(top, 0.6)))
    front = body.front_against(top)
    plans = []
    for direction in candidate_directions(footprint, sight, config):
        lateral = math.sqrt(max(0.0, 1.0 - float(direction @ sight) ** 2))
        free = space.free_length(
            footprint, direction, config.push_m + config.clearance_m, z_range_m=z_range
        )
        push = max(0.0, min(config.push_m, free - config.clearance_m))
        half = footprint.half_along(direction)
        look_pose = pose_facing(footprint.centre, direction, half + config.look_gap_m, front)
        stand = space.check(body.footprint(look_pose, 0.05), z_range_m=(0.1, 0.6))
        sweep = _sweep_blocked(space, body, look_pose, config.look_gap_m + push)
        score = 30.0 * max(stand.blocked, sweep) + 5.0 * stand.unknown
        score += 3.0 * (1.0 - lateral) - 4.0 * min(push * lateral, config.push_m)
        if push < config.min_push_m:
            score += 5.0 + 10.0 * (config.min_push_m - push)
        # Standing beyond the object (as seen from the viewer) means walking round it and
        # through the space it hides.
        beyond = float((np.array([look_pose.x, look_pose.y]) - footprint.centre) @ sight)
        score += 2.0 * max(0.0, beyond)
        if here is not None:
            score += 0.1 * travel_time_s(here, [look_pose])
        blocked = max(stand.blocked, sweep)
        log.debug(
            "push towards %s: %.2f m (free %.2f), lateral %.2f, stand %s, sweep %.3f: %.2f",
            np.round(direction, 2).tolist(),
            push,
            free,
            lateral,
            stand,
            sweep,
            score,
        )
        plans.append(PushPlan(direction, push, look_pose, score, free, lateral, blocked))
    return min(plans, key=lambda plan: plan.score)


def _sweep_blocked(space: Space, body: RobotBody, start: SE2Pose, length_m: float) -> float:
    """The largest share of the robot's floor taken by objects or walls (not the target,
    which `space` leaves out) as it drives `length_m` straight ahead from `start`."""
    worst = 0.0
    steps = max(1, math.ceil(length_m / 0.15))
    c, s = math.cos(start.yaw), math.sin(start.yaw)
    for i in range(steps + 1):
        t = length_m * i / steps
        pose = SE2Pose(start.x + c * t, start.y + s * t, start.yaw)
        report = space.check(body.footprint(pose, 0.02), z_range_m=(0.1, 0.5), levels=2)
        worst = max(worst, report.blocked)
    return worst


class PushProgram:
    """Pushes a chair or a carton sideways (see module docstring)."""

    skill = Skill.PUSH

    def __init__(self, config: PushConfig | None = None) -> None:
        self.config = config or PushConfig()

    def run(self, context: SkillContext, node_id: NodeId) -> SkillResult:
        cfg = self.config
        elapsed = 0.0

        def failed(reason: FailureReason, message: str, **extra: object) -> SkillResult:
            log.info("push %r failed: %s", node_id, message)
            return SkillResult.failed(
                Skill.PUSH, node_id, reason, message, duration_s=elapsed, **extra
            )

        footprint = self._footprint(context, node_id)
        if footprint is None:
            return failed(FailureReason.TARGET_LOST, self._lost_message(context, node_id))
        here = context.base_pose_world()
        body = cfg.body
        viewer = np.array([here.x, here.y]) + body.camera_ahead_m * np.array(
            [math.cos(here.yaw), math.sin(here.yaw)]
        )
        before = footprint
        known = frozenset(n.id for n in context.graph.nodes)
        pushed_total, moved_m, attempts = 0.0, None, 0
        measures: dict[str, float] = {}
        for attempt in range(1, cfg.attempts + 1):
            attempts = attempt
            obstacles = obstacles_of(context.graph, ignore=(node_id,), viewer_xy=viewer)
            space = Space(obstacles, context.space_map)
            plan = plan_push(footprint.completed(viewer), viewer, space, cfg, here)
            log.info(
                "push %r: direction %s, %.2f m (free %.2f m, score %.2f)",
                node_id,
                np.round(plan.direction, 2).tolist(),
                plan.push_m,
                plan.free_m,
                plan.score,
            )
            avoid = [footprint.completed(viewer), *(o.footprint for o in obstacles)]
            route = route_around(here, plan.look_pose, avoid, body)
            motion = drive(context, route)
            elapsed += motion.duration_s
            if not motion.success and motion.position_error_m > 0.15:
                return failed(
                    FailureReason.UNREACHABLE,
                    f"cannot reach the side of the object: {motion.message}",
                    attempts=attempt,
                )
            frame = context.look()
            body = body.with_camera_from(frame, context.robot.odometry())
            near = self._footprint(context, node_id, known)
            if near is None:
                return failed(
                    FailureReason.TARGET_LOST,
                    "the object was not seen from its side",
                    attempts=attempt,
                )
            stroke = self._stroke(context, near, plan, body)
            elapsed += stroke.duration_s
            pushed_total = max(pushed_total, stroke.pushed_m)
            elapsed += self._back_off(context, plan, near, stroke.pushed_m, sight_from=viewer)
            measures = {
                "pushed_m": round(stroke.pushed_m, 3),
                "free_m": round(plan.free_m, 3),
                "direction_x": round(float(plan.direction[0]), 3),
                "direction_y": round(float(plan.direction[1]), 3),
            }
            if not stroke.reached and stroke.pushed_m < cfg.min_push_m:
                return failed(
                    FailureReason.BLOCKED,
                    f"the push stopped {stroke.pushed_m:.2f} m past the face ({stroke.message})",
                    attempts=attempt,
                    moved=(node_id,) if stroke.pushed_m > 0.05 else (),
                    measures=measures,
                )
            if context.notify_action is None:
                break  # a look now could drop the moved node as "seen through": leave it
            context.notify_action(Skill.PUSH, node_id)
            context.look()
            after = self._footprint(context, node_id, known)
            if after is None:
                moved_m = None
                break
            moved_m = float(np.linalg.norm(after.centre - before.centre))
            measures["moved_m"] = round(moved_m, 3)
            if moved_m >= cfg.moved_min_m:
                break
            log.info("push %r: the node moved only %.2f m; again", node_id, moved_m)
            footprint, here = after, context.base_pose_world()
        if moved_m is not None and moved_m < cfg.moved_min_m:
            return failed(
                FailureReason.BLOCKED,
                f"pushed {pushed_total:.2f} m but the object moved {moved_m:.2f} m",
                attempts=attempts,
                measures=measures,
            )
        return SkillResult(
            Skill.PUSH,
            node_id,
            True,
            message=f"pushed {pushed_total:.2f} m",
            moved=(node_id,),
            duration_s=elapsed,
            attempts=attempts,
            measures=measures,
        )

    # -- steps ---------------------------------------------------------------------------
    def _footprint(
        self, context: SkillContext, node_id: NodeId, known: frozenset[NodeId] = frozenset()
    ) -> Footprint | None:
        """The node's footprint; with `known` (the ids before the skill's own looks), the
        points of new nodes of the same label touching it count too: a face first seen
        from near can become a node of its own before perception merges it."""
        if node_id not in context.graph:
            return None
        node = context.graph.node(node_id)
        if len(node.points) < self.config.min_points:
            return None
        footprint = footprint_of(node.points)
        if footprint is None or not known:
            return footprint
        extra = [
            other.points
            for other in context.graph.non_root_nodes()
            if other.id not in known
            and other.label == node.label
            and len(other.points) >= 3
            and float(footprint.distance_to(other.points[:, :2]).min()) < 0.1
        ]
        if not extra:
            return footprint
        log.info(
            "push %r: %d new %s node(s) touch it; their points count",
            node_id,
            len(extra),
            node.label,
        )
        return footprint_of(np.concatenate([node.points, *extra]))

    def _lost_message(self, context: SkillContext, node_id: NodeId) -> str:
        if node_id not in context.graph:
            return f"no node {node_id!r} in the graph"
        count = len(context.graph.node(node_id).points)
        return f"node {node_id!r} has {count} points (need {self.config.min_points})"

    def _stroke(
        self, context: SkillContext, near: Footprint, plan: PushPlan, body: RobotBody
    ) -> _Stroke:
        """Drive through the object's centre line until the front is `push_m` past the
        face; returns how far past the face the front got."""
        direction = plan.direction
        half = near.half_along(direction)
        front = body.front_against(near.z_max_m)
        face = float(near.centre @ direction) - half  # the near face along the push
        end = near.centre + direction * (plan.push_m - half - front)
        yaw = math.atan2(direction[1], direction[0])
        here = context.base_pose_world()
        offset = np.array([here.x, here.y]) - near.centre
        total = 0.0
        if abs(float(offset @ _perp(direction))) > 0.05:  # line up with the centre first
            line_up = near.centre + direction * float(offset @ direction)
            start = SE2Pose(float(line_up[0]), float(line_up[1]), yaw)
            total += self._move(context, start, 0.3).duration_s
        goal = SE2Pose(float(end[0]), float(end[1]), yaw)
        distance = float((end - np.array([here.x, here.y])) @ direction)
        motion = self._move(context, goal, max(distance, 0.0) / 0.5 + self.config.stroke_slack_s)
        total += motion.duration_s
        now = context.base_pose_world()
        pushed = float(np.array([now.x, now.y]) @ direction) + front - face
        return _Stroke(motion.success, max(0.0, pushed), total, motion.message)

    def _move(self, context: SkillContext, goal_world: SE2Pose, timeout_s: float) -> MotionResult:
        goal = SE2Pose.from_matrix(context.to_odom(goal_world.matrix()))
        return context.robot.move_base(goal, timeout_s)

    def _back_off(
        self,
        context: SkillContext,
        plan: PushPlan,
        near: Footprint,
        pushed_m: float,
        sight_from: FloatArray,
    ) -> float:
        """Back off along the push, then turn to face the object's new place and the floor
        it uncovered (behind its old place as seen from `sight_from`)."""
        cfg = self.config
        here = context.base_pose_world()
        direction = plan.direction
        back = np.array([here.x, here.y]) - direction * cfg.back_off_m
        yaw = math.atan2(direction[1], direction[0])
        total = self._move(context, SE2Pose(float(back[0]), float(back[1]), yaw), 4.0).duration_s
        sight = near.centre - sight_from
        sight = sight / max(float(np.linalg.norm(sight)), 1e-6)
        uncovered = near.centre + sight * (near.half_along(sight) + cfg.behind_m)
        moved_to = near.centre + direction * pushed_m
        camera = back + direction * cfg.body.camera_ahead_m
        yaw_uncovered = math.atan2(*(uncovered - camera)[::-1])
        yaw_moved = math.atan2(*(moved_to - camera)[::-1])
        between = math.remainder(yaw_moved - yaw_uncovered, math.tau)
        face = yaw_uncovered + math.copysign(min(abs(between) / 2.0, 0.6), between)
        turn = SE2Pose(float(back[0]), float(back[1]), face)
        total += self._move(context, turn, 4.0).duration_s
        return total


@dataclass(frozen=True)
class _Stroke:
    reached: bool
    pushed_m: float
    duration_s: float
    message: str
