"""`PathNavigator`: base motion around what the robot knows (the `Navigator` of the skills).

Each `go_to` builds the floor grid from the current voxel map and graph
(`curiousbot.mapping.floor_grid`), plans a path for the footprint
(`curiousbot.mapping.path_search`) and drives it with `Robot.move_base`, segment by
segment: turn in place towards the segment, drive it (long segments in steps of at most
`max_step_m`), and at the end turn to the goal heading. Plans are in the SLAM world frame;
every command goes to the robot in its odometry frame through the latest correction
(`world_T_odom`, as `SkillContext.to_odom` does).

Every motion gets a timeout proportional to what it has to do (`timeout_factor` times the
time at the expected speed, plus `timeout_slack_s`), so a base that pushes against
something it cannot move stops soon instead of at its own long timeout. A step that ends
more than `reached_m` short of its end marks a small obstacle just beyond the robot's
front (the map did not know it), perceives once if the navigator was given a `perceive`
callable, and replans from where the robot stands; after `max_replans` the navigation
fails as blocked. The result is a `NavigationResult`: a `MotionResult` that also carries a
`FailureReason` (`unreachable`, `blocked`, `timeout`), the path length and the replans.

The navigator also answers the questions the skills and the loop ask of the same map:
`facing_pose` (a reachable base pose facing a point from a distance range),
`next_viewpoint` (frontier exploration) and `coverage`.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.mapping.errors import VoxelMapError
from curiousbot.mapping.floor_grid import FloorGrid, FloorGridConfig
from curiousbot.mapping.footprint import Footprint
from curiousbot.mapping.frontiers import (
    Coverage,
    FrontierConfig,
    Viewpoint,
    coverage,
    next_viewpoint,
)
from curiousbot.mapping.path_search import (
    PathConfig,
    PathFailure,
    PlannedPath,
    cost_to_go,
    first_plannable,
    plan_path,
    pose_free,
)
from curiousbot.mapping.viewpoints import ViewpointConfig, facing_poses
from curiousbot.mapping.voxel_map import VoxelMap
from curiousbot.perception.constructor import GraphConstructor
from curiousbot.robots.base import Matrix4, MotionResult, Robot, SE2Pose
from curiousbot.skills.base import FailureReason

log = logging.getLogger(__name__)


class MotionConfig(BaseModel):
    """How planned segments become base motions (defaults: the sim robot's speeds)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    speed_mps: float = Field(0.5, gt=0.0)  # expected base speed
    yaw_rate_rps: float = Field(0.8, gt=0.0)  # expected turn rate
    timeout_factor: float = Field(2.0, ge=1.0)
    timeout_slack_s: float = Field(2.0, ge=0.0)
    max_step_m: float = Field(1.5, gt=0.0)  # longer segments are driven in checked steps
    reached_m: float = Field(0.10, gt=0.0)  # a step ending farther off stopped short
    turn_skip_rad: float = Field(0.1, ge=0.0)  # smaller turns happen during the drive
    max_replans: int = Field(3, ge=0)
    bump_radius_m: float = Field(0.15, gt=0.0)  # obstacle marked where a step stopped short
    max_visited: int = Field(500, ge=1)  # poses remembered as floor the body has covered


class NavigationConfig(BaseModel):
    """Everything `PathNavigator` needs; the footprint defaults to a Spot-sized body."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    footprint: Footprint = Footprint()
    floor: FloorGridConfig = FloorGridConfig()
    path: PathConfig = PathConfig()
    viewpoints: ViewpointConfig = ViewpointConfig()
    frontiers: FrontierConfig = FrontierConfig()
    motion: MotionConfig = MotionConfig()
    # When the footprint's margin leaves no way to the goal, plan once more keeping only
    # this much beside the body on the way (a gap 0.9 m wide, a shoe beside the coffee
    # table, takes the 0.66 m body with 0.12 m each side but not with the full margin);
    # the goal pose keeps the full margin. None: never.
    tight_margin_m: float | None = Field(0.05, gt=0.0)


@dataclass(frozen=True)
class NavigationResult(MotionResult):
    """A `MotionResult` with the failure reason, the path driven and the replans.

    `goal` is the world pose the path ended at (the requested goal, or the nearest
    reachable pose within the tolerance); `position_error_m` is measured to it.
    """

    reason: FailureReason | None = None
    path_length_m: float = 0.0
    replans: int = 0
    goal: SE2Pose | None = None


def _source(value: object) -> Callable[[], object]:
    return value if callable(value) else (lambda: value)


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class _Stopped(Exception):
    """A motion ended short of its end or ran out of time (internal control flow)."""

    def __init__(self, reason: FailureReason, message: str, heading: float) -> None:
        super().__init__(message)
        self.reason, self.message, self.heading = reason, message, heading


class PathNavigator:
    """Plans on the floor grid of the current map and graph and drives the robot.

    `voxel_map` and `graph` are the objects or zero-argument callables returning the
    current ones; `world_T_odom` returns the latest SLAM correction (4 x 4, world <-
    odometry); `perceive`, if given, is called once before each replan.
    """

    def __init__(
        self,
        robot: Robot,
        world_T_odom: Callable[[], Matrix4],
        voxel_map: VoxelMap | Callable[[], VoxelMap],
        graph: ObjectGraph | Callable[[], ObjectGraph] | None = None,
        config: NavigationConfig | None = None,
        perceive: Callable[[], object] | None = None,
    ) -> None:
        self.robot = robot
        self.world_T_odom = world_T_odom
        self._voxel_map = _source(voxel_map)
        self._graph = _source(graph)
        self.config = config or NavigationConfig()
        self.perceive = perceive
        self.last_path: PlannedPath | None = None
        self.viewpoints_given: list[SE2Pose] = []
        self.last_viewpoint: Viewpoint | None = None
        self.visited: list[SE2Pose] = []  # where the body has been (world frame)

    @classmethod
    def from_constructor(
        cls,
        robot: Robot,
        constructor: GraphConstructor,
        world_T_odom: Callable[[], Matrix4],
        config: NavigationConfig | None = None,
        perceive: Callable[[], object] | None = None,
    ) -> PathNavigator:
        """A navigator on a graph constructor's voxel map (`space_map`) and graph, read
        afresh at every query."""

        def voxel_map() -> VoxelMap:
            space_map = constructor.space_map
            if not isinstance(space_map, VoxelMap):
                raise VoxelMapError(
                    f"the graph constructor's space_map is {type(space_map).__name__}, "
                    "not a VoxelMap: the navigator plans on the voxel map"
                )
            return space_map

        return cls(robot, world_T_odom, voxel_map, lambda: constructor.graph, config, perceive)

    # -- frames ------------------------------------------------------------------------
    def pose_world(self) -> SE2Pose:
        """The base pose in the world frame (odometry corrected by SLAM)."""
        return SE2Pose.from_matrix(self.world_T_odom() @ self.robot.odometry().matrix())

    def _to_odom(self, pose_world: SE2Pose) -> SE2Pose:
        odom_T_world = np.linalg.inv(self.world_T_odom())
        return SE2Pose.from_matrix(odom_T_world @ pose_world.matrix())

    # -- the map -----------------------------------------------------------------------
    def floor_grid(
        self,
        ignore: Sequence[NodeId] = (),
        obstacles_xy_r: Sequence[tuple[float, float, float]] = (),
    ) -> FloorGrid:
        """The floor grid of the current map and graph, for the robot where it is (the floor
        under its body wherever it has been counts as free)."""
        graph = self._graph()
        voxel_map = self._voxel_map()
        assert isinstance(voxel_map, VoxelMap)
        here = self.pose_world()
        self._visit(here)
        return FloorGrid.build(
            voxel_map,
            graph if isinstance(graph, ObjectGraph) else None,
            footprint=self.config.footprint,
            config=self.config.floor,
            robot_pose=here,
            ignore=ignore,
            obstacles_xy_r=obstacles_xy_r,
            visited=self.visited,
        )

    def _visit(self, pose: SE2Pose, drove_from: SE2Pose | None = None) -> None:
        """Remember where the body is; after a straight drive from `drove_from`, also the
        poses along it (at most 0.4 m apart: the body rectangles overlap)."""
        if drove_from is not None:
            gap = math.hypot(pose.x - drove_from.x, pose.y - drove_from.y)
            steps = math.ceil(gap / 0.4)
            for k in range(1, steps):
                t = k / steps
                x = drove_from.x + t * (pose.x - drove_from.x)
                y = drove_from.y + t * (pose.y - drove_from.y)
                self.visited.append(SE2Pose(x, y, pose.yaw))
        last = self.visited[-1] if self.visited else None
        if (
            last is None
            or math.hypot(pose.x - last.x, pose.y - last.y) > 0.05
            or abs(_wrap(pose.yaw - last.yaw)) > 0.1
        ):
            self.visited.append(pose)
        del self.visited[: -self.config.motion.max_visited]

    def plan(self, goal: SE2Pose, ignore: Sequence[NodeId] = ()) -> PlannedPath | PathFailure:
        """A path from where the robot is to a world-frame goal, without moving."""
        return plan_path(self.floor_grid(ignore), self.pose_world(), goal, self.config.path)

    def path_lengths_m(
        self, goals: Sequence[SE2Pose], *, ignore: Sequence[NodeId] = ()
    ) -> list[float | None]:
        """How far the robot would drive to each world-frame goal (None: `go_to` would
        fail to plan), on one floor grid of the current map, without moving.

        A goal that `go_to` would move (within the goal tolerance, to where the body
        fits) counts with its path to the moved goal plus the move: the skills use this to
        rank places to stand by the way there the navigator will actually take.
        """
        if not goals:
            return []
        grid = self.floor_grid(ignore)
        here = self.pose_world()
        out: list[float | None] = []
        for goal in goals:
            plan = plan_path(grid, here, goal, self.config.path)
            out.append(None if isinstance(plan, PathFailure) else plan.length_m + plan.goal_moved_m)
        return out

    def facing_pose(
        self,
        target_xy: tuple[float, float],
        distance_m: tuple[float, float],
        *,
        direction_rad: float | None = None,
        max_angle_rad: float = math.pi,
        ignore: Sequence[NodeId] = (),
    ) -> SE2Pose | None:
        """The best reachable world pose facing `target_xy` from `distance_m` = (min, max)
        metres (base center to target), optionally within `max_angle_rad` of the bearing
        `direction_rad` from the target (a door's outward normal); None if none fits."""
        grid = self.floor_grid(ignore)
        here = self.pose_world()
        costs = cost_to_go(grid, (here.x, here.y), self.config.path)
        poses = facing_poses(
            grid,
            target_xy,
            distance_m,
            costs,
            direction_rad=direction_rad,
            max_angle_rad=max_angle_rad,
            config=self.config.viewpoints,
        )
        found = first_plannable(grid, here, [p.pose for p in poses], self.config.path)
        return None if found is None else poses[found[0]].pose

    def next_viewpoint(self, avoid: Sequence[SE2Pose] = ()) -> SE2Pose | None:
        """The next frontier viewpoint (world frame), or None when the room is covered
        (see `curiousbot.mapping.frontiers`); `last_viewpoint` keeps its gain and frontier.

        A viewpoint is handed out once: later calls skip candidates near the ones returned
        before and facing the same way (and those near `avoid`), since the loop has been
        there and looked, or could not get there. `forget_viewpoints` clears that memory.
        """
        viewpoint = next_viewpoint(
            self.floor_grid(),
            self.pose_world(),
            self.config.frontiers,
            self.config.path,
            avoid=[*self.viewpoints_given, *avoid],
        )
        self.last_viewpoint = viewpoint
        if viewpoint is None:
            return None
        self.viewpoints_given.append(viewpoint.pose)
        return viewpoint.pose

    def forget_viewpoints(self) -> None:
        self.viewpoints_given.clear()

    def coverage(self) -> Coverage:
        """Covered fraction of the reachable floor (see `curiousbot.mapping.frontiers`)."""
        here = self.pose_world()
        return coverage(self.floor_grid(), (here.x, here.y))

    # -- driving -----------------------------------------------------------------------
    def go_to(
        self, goal: SE2Pose, *, ignore: tuple[NodeId, ...] = (), timeout_s: float = 60.0
    ) -> NavigationResult:
        """Drive to a world-frame goal along a planned path (see the module docstring).

        `timeout_s` bounds the robot time of the whole navigation, replans included.
        """
        motion = self.config.motion
        bumps: list[tuple[float, float, float]] = []
        replans, elapsed, driven = 0, [0.0], [0.0]  # robot seconds and metres so far
        while True:
            here = self.pose_world()
            plan = self._plan_tight_if_needed(self.floor_grid(ignore, bumps), here, goal)
            if isinstance(plan, PathFailure):
                reason = (
                    FailureReason.BLOCKED
                    if plan.reason == "start_blocked"
                    else FailureReason.UNREACHABLE
                )
                return NavigationResult(
                    False,
                    f"{reason.value}: {plan.message}",
                    math.hypot(goal.x - here.x, goal.y - here.y),
                    elapsed[0],
                    reason=reason,
                    path_length_m=driven[0],
                    replans=replans,
                )
            self.last_path = plan
            log.info(
                "path to (%.2f, %.2f): %d segment(s), %.2f m%s",
                plan.goal.x,
                plan.goal.y,
                len(plan.waypoints),
                plan.length_m,
                f", goal moved {plan.goal_moved_m:.2f} m" if plan.goal_moved_m > 0 else "",
            )
            try:
                self._drive(plan, elapsed, driven, timeout_s)
            except _Stopped as stop:
                at = self.pose_world()
                error = math.hypot(plan.goal.x - at.x, plan.goal.y - at.y)
                if stop.reason is FailureReason.TIMEOUT or replans >= motion.max_replans:
                    reason = stop.reason
                    return NavigationResult(
                        False,
                        f"{reason.value}: {stop.message}"
                        + (f" after {replans} replan(s)" if replans else ""),
                        error,
                        elapsed[0],
                        reason=reason,
                        path_length_m=driven[0],
                        replans=replans,
                        goal=plan.goal,
                    )
                replans += 1
                foot = self.config.footprint
                slant = stop.heading - at.yaw  # motion direction in the body frame
                reach = (
                    abs(math.cos(slant)) * foot.length_m / 2.0
                    + abs(math.sin(slant)) * foot.width_m / 2.0
                    + motion.bump_radius_m
                )
                bumps.append(
                    (
                        at.x + reach * math.cos(stop.heading),
                        at.y + reach * math.sin(stop.heading),
                        motion.bump_radius_m,
                    )
                )
                log.info("replanning (%d): %s", replans, stop.message)
                if self.perceive is not None:
                    self.perceive()
                continue
            at = self.pose_world()
            error = math.hypot(plan.goal.x - at.x, plan.goal.y - at.y)
            return NavigationResult(
                True,
                "reached"
                if plan.goal_moved_m == 0
                else f"reached, {plan.goal_moved_m:.2f} m "
                "from the requested goal (the nearest reachable pose)",
                error,
                elapsed[0],
                path_length_m=driven[0],
                replans=replans,
                goal=plan.goal,
            )

    def _plan_tight_if_needed(
        self, grid: FloorGrid, here: SE2Pose, goal: SE2Pose
    ) -> PlannedPath | PathFailure:
        """A path with the footprint's margin, else (no way to the goal, the start free)
        one with `tight_margin_m` beside the body on the way, to a goal pose that keeps the
        full margin (a place to act from is not squeezed against a wall); the first
        failure if neither finds one."""
        plan = plan_path(grid, here, goal, self.config.path)
        tight = self.config.tight_margin_m
        foot = grid.footprint
        if (
            not isinstance(plan, PathFailure)
            or plan.reason == "start_blocked"
            or tight is None
            or tight >= foot.margin_m
        ):
            return plan
        narrow = replace(grid, footprint=foot.model_copy(update={"margin_m": tight}))
        again = plan_path(narrow, here, goal, self.config.path)
        if isinstance(again, PathFailure) or not pose_free(
            grid, again.goal.x, again.goal.y, again.goal.yaw
        ):
            return plan
        log.info("no way with a %.2f m margin; planned with %.2f m", foot.margin_m, tight)
        return again

    def _drive(
        self, plan: PlannedPath, elapsed: list[float], driven: list[float], timeout_s: float
    ) -> None:
        """Drive the plan's segments, then turn to its goal heading, adding up robot time
        and metres driven. Raises `_Stopped` when a step stops short or time runs out."""
        motion = self.config.motion
        for waypoint in plan.waypoints:
            here = self.pose_world()
            self._turn(here, waypoint.yaw, elapsed, timeout_s)
            start = np.array([here.x, here.y])
            end = np.array([waypoint.x, waypoint.y])
            length = float(np.linalg.norm(end - start))
            if length < 1e-6:
                continue
            direction = math.atan2(end[1] - start[1], end[0] - start[0])
            steps = max(1, math.ceil(length / motion.max_step_m))
            for index in range(1, steps + 1):
                target = start + (end - start) * index / steps
                step_pose = SE2Pose(float(target[0]), float(target[1]), waypoint.yaw)
                before = self.pose_world()
                step_m = math.hypot(target[0] - before.x, target[1] - before.y)
                timeout = motion.timeout_factor * step_m / motion.speed_mps + motion.timeout_slack_s
                result = self._move(step_pose, timeout, elapsed, timeout_s, direction)
                after = self.pose_world()
                self._visit(after, drove_from=before)
                driven[0] += math.hypot(after.x - before.x, after.y - before.y)
                short = math.hypot(target[0] - after.x, target[1] - after.y)
                if short > motion.reached_m:
                    raise _Stopped(
                        FailureReason.BLOCKED,
                        f"a step to ({target[0]:.2f}, {target[1]:.2f}) stopped {short:.2f} m "
                        f"short ({result.message})",
                        direction,
                    )
        here = self.pose_world()
        self._turn(here, plan.goal.yaw, elapsed, timeout_s, final=True)

    def _turn(
        self,
        here: SE2Pose,
        yaw: float,
        elapsed: list[float],
        timeout_s: float,
        final: bool = False,
    ) -> None:
        motion = self.config.motion
        delta = abs(_wrap(yaw - here.yaw))
        if delta <= (0.03 if final else motion.turn_skip_rad):
            return
        timeout = motion.timeout_factor * delta / motion.yaw_rate_rps + motion.timeout_slack_s
        result = self._move(SE2Pose(here.x, here.y, yaw), timeout, elapsed, timeout_s, here.yaw)
        after = self.pose_world()
        if not result.success and abs(_wrap(yaw - after.yaw)) > max(0.1, motion.turn_skip_rad):
            raise _Stopped(
                FailureReason.BLOCKED,
                f"a turn to {yaw:.2f} rad stopped at {after.yaw:.2f} rad ({result.message})",
                here.yaw,
            )

    def _move(
        self,
        goal_world: SE2Pose,
        timeout: float,
        elapsed: list[float],
        timeout_s: float,
        heading: float,
    ) -> MotionResult:
        remaining = timeout_s - elapsed[0]
        if remaining <= 0:
            raise _Stopped(
                FailureReason.TIMEOUT, f"the navigation ran out of its {timeout_s:.1f} s", heading
            )
        result = self.robot.move_base(self._to_odom(goal_world), min(timeout, remaining))
        elapsed[0] += result.duration_s
        if not result.success and elapsed[0] >= timeout_s:
            raise _Stopped(
                FailureReason.TIMEOUT, f"the navigation ran out of its {timeout_s:.1f} s", heading
            )
        return result
