"""The exploration loop's perception half: observe, localise, detect, update, plan.

`Explorer` gets a `Robot` (never a concrete backend), a detector, a pose estimator, a
graph constructor and a planner; `curiousbot.factory.build_explorer` wires them from one
`ExplorerConfig`. This module holds what runs today: one perception step (`perceive`), a
look-around from where the robot stands (`survey`) and the choice of the next step
(`plan`). Executing that step with the skills closes the loop once the skill library lands.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.perception.constructor import GraphConstructor, UpdateStats
from curiousbot.perception.detection import Detector
from curiousbot.planning.base import (
    ExecutedStep,
    FrameDetection,
    PlanContext,
    Planner,
    PlanStep,
)
from curiousbot.robots.base import Frame, Matrix4, Robot, SE2Pose
from curiousbot.slam.base import PoseEstimator

log = logging.getLogger(__name__)


class SurveyConfig(BaseModel):
    """How the robot looks around from where it stands before it plans."""

    model_config = ConfigDict(extra="forbid")

    headings: int = Field(5, ge=1, le=36)  # views, centered on the current heading
    step_rad: float = Field(0.35, gt=0.0, le=math.pi)  # turn between views (~20 degrees)
    return_to_start: bool = True


@dataclass
class PerceptionStep:
    """What one `perceive` call saw and changed."""

    frame: Frame
    stats: UpdateStats
    detections: list[FrameDetection] = field(default_factory=list)  # this frame's, 3D
    world_T_camera: Matrix4 | None = None  # the pose estimator's camera pose for the frame


@dataclass
class Explorer:
    """Wires robot, detector, SLAM, graph constructor and planner into one loop."""

    robot: Robot
    detector: Detector
    pose_estimator: PoseEstimator
    constructor: GraphConstructor
    planner: Planner
    survey_config: SurveyConfig = field(default_factory=SurveyConfig)
    history: list[ExecutedStep] = field(default_factory=list)
    frames_seen: int = 0
    last_step: PerceptionStep | None = None

    @property
    def graph(self) -> ObjectGraph:
        return self.constructor.graph

    def perceive(self) -> PerceptionStep:
        """Observe once, estimate the camera pose, detect and fuse into the graph."""
        frame = self.robot.observe()
        world_T_camera = self.pose_estimator.estimate(frame)
        detections = self.detector.detect(frame.rgb, frame)
        stats = self.constructor.update(frame, world_T_camera, detections)
        self.frames_seen += 1
        self.last_step = PerceptionStep(
            frame, stats, _frame_detections(stats), world_T_camera=world_T_camera
        )
        log.info(
            "frame %d: %d detections, %d new nodes, %.1f ms",
            self.frames_seen,
            stats.num_detections,
            len(stats.created),
            stats.total_ms,
        )
        return self.last_step

    def survey(
        self,
        config: SurveyConfig | None = None,
        on_view: Callable[[int, PerceptionStep], None] | None = None,
    ) -> list[PerceptionStep]:
        """Turn in place through `headings` views and perceive at each (settings: `config`,
        else the explorer's `survey_config`).

        A failed turn is logged and the view is taken from wherever the robot stopped.
        """
        config = config or self.survey_config
        start = self.robot.odometry()
        steps: list[PerceptionStep] = []
        for index in range(config.headings):
            offset = (index - (config.headings - 1) / 2.0) * config.step_rad
            result = self.robot.move_base(SE2Pose(start.x, start.y, start.yaw + offset))
            if not result.success:
                log.warning("survey turn %d failed: %s", index, result.message)
            step = self.perceive()
            steps.append(step)
            if on_view is not None:
                on_view(index, step)
        if config.return_to_start and config.headings > 1:
            self.robot.move_base(start)
        return steps

    def world_T_odom(self) -> Matrix4:
        """The latest SLAM correction (4x4, world <- odometry); identity before any frame.

        What skills need to command the robot, which takes poses in its odometry frame, at
        places the graph gives in the world frame (`SkillContext.world_T_odom`).
        """
        last = self.last_step
        if last is None or last.world_T_camera is None:
            return np.eye(4)
        odom_T_camera = np.asarray(last.frame.world_T_camera_odom, dtype=np.float64)
        return np.asarray(last.world_T_camera, dtype=np.float64) @ np.linalg.inv(odom_T_camera)

    def plan(self, task: str = "explore") -> PlanStep:
        """The planner's next step on the current graph, nearest-first from the robot.

        The planner renders the graph text itself; the last frame's image and 3D
        detections go along for the baselines that plan from the current view only.
        """
        pose = self.robot.odometry()
        last = self.last_step
        context = PlanContext(
            robot_xy_m=(pose.x, pose.y),
            task=task,  # type: ignore[arg-type]
            rgb=None if last is None else last.frame.rgb,
            detections=None if last is None else last.detections,
        )
        return self.planner.plan(self.graph, None, self.history, context)


def _frame_detections(stats: UpdateStats) -> list[FrameDetection]:
    """The update's detections in 3D, without graph memory (for memoryless planners): its
    observations, so that a frame is back-projected once."""
    result = []
    for observation in stats.observations:
        low, high = observation.bounds_m
        result.append(
            FrameDetection(
                label=observation.label,
                score=float(observation.detection.score),
                centroid_m=tuple(float(v) for v in observation.center_m),  # type: ignore[arg-type]
                bounds_min_m=tuple(float(v) for v in low),  # type: ignore[arg-type]
                bounds_max_m=tuple(float(v) for v in high),  # type: ignore[arg-type]
            )
        )
    return result
