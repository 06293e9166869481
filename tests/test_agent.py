"""The exploration loop's perception step: each frame goes through the stages once."""

from __future__ import annotations

import numpy as np

from curiousbot.agent import Explorer
from curiousbot.mapping import VoxelMap
from curiousbot.perception import Detection, GraphConstructor
from curiousbot.planning import make_planner
from curiousbot.robots.base import CameraIntrinsics, Frame, SE2Pose
from curiousbot.slam import make_pose_estimator

K = CameraIntrinsics.from_fov(32, 24, np.deg2rad(80.0))


class WallRobot:
    """Stands at (1, 2), 0.5 m up, looking along +z at a wall 2 m away."""

    def observe(self, camera: str = "front") -> Frame:
        odom_T_camera = np.eye(4)
        odom_T_camera[:3, 3] = [1.0, 2.0, 0.5]
        return Frame(
            rgb=np.zeros((24, 32, 3), np.uint8),
            depth_m=np.full((24, 32), 2.0, np.float32),
            intrinsics=K,
            t=0.0,
            world_T_camera_odom=odom_T_camera,
        )

    def odometry(self) -> SE2Pose:
        return SE2Pose(1.0, 2.0, 0.0)


class OneBox:
    """Detects a box in the middle of every image."""

    def detect(self, rgb: np.ndarray, frame: Frame | None = None) -> list[Detection]:
        mask = np.zeros(rgb.shape[:2], bool)
        mask[8:16, 10:22] = True
        return [Detection("box", 0.9, mask)]


class CountingConstructor(GraphConstructor):
    """Counts back-projections (`observe` is the stage that does them)."""

    observed = 0

    def observe(self, frame, world_T_camera, detections):  # type: ignore[no-untyped-def]
        self.observed += 1
        return super().observe(frame, world_T_camera, detections)


def test_perceive_back_projects_a_frame_once_and_reports_the_same_detections() -> None:
    constructor = CountingConstructor()
    constructor.space_map = VoxelMap()
    explorer = Explorer(
        robot=WallRobot(),  # type: ignore[arg-type]
        detector=OneBox(),
        pose_estimator=make_pose_estimator("odometry"),
        constructor=constructor,
        planner=make_planner("memoryless"),
    )
    step = explorer.perceive()
    assert constructor.observed == 1  # was 2: once in update, once more for the planners
    (detection,) = step.detections
    (node,) = explorer.graph.non_root_nodes()
    assert (detection.label, detection.score) == ("box", 0.9)
    np.testing.assert_allclose(detection.centroid_m, node.centroid, atol=1e-4)
    np.testing.assert_allclose(detection.bounds_min_m, node.bounds_min)
    np.testing.assert_allclose(detection.bounds_max_m, node.bounds_max)
    assert 2.4 < detection.centroid_m[2] < 2.6  # the wall 2 m ahead along +z (at z = 0.5)
