"""The `rgbd` estimator on a short rendered sequence with drifting odometry."""

from __future__ import annotations

import logging
from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from curiousbot.robots.base import CameraIntrinsics, Frame
from curiousbot.slam import (
    LoopClosureConfig,
    SlamConfig,
    SlamError,
    absolute_trajectory_error,
    make_pose_estimator,
    se3,
)
from curiousbot.slam.config import RelocalizationConfig
from curiousbot.slam.rgbd import RgbdSlam, open3d_threads

pytestmark = pytest.mark.sim


def run(estimator, frames: list[Frame]) -> list[np.ndarray]:
    return [estimator.estimate(f) for f in frames]


def truth(frames: list[Frame]) -> list[np.ndarray]:
    return [f.truth.world_T_camera_true for f in frames]


def test_rgbd_beats_odometry(room_sequence: list[Frame]) -> None:
    odometry = absolute_trajectory_error(
        run(make_pose_estimator("odometry"), room_sequence), truth(room_sequence)
    )
    slam = make_pose_estimator("rgbd")
    rgbd = absolute_trajectory_error(run(slam, room_sequence), truth(room_sequence))
    assert odometry.rmse_m > 0.015  # the drift is real
    assert rgbd.rmse_m < odometry.rmse_m / 3
    assert rgbd.rmse_rad < odometry.rmse_rad / 3
    assert rgbd.rmse_m < 0.01
    assert isinstance(slam, RgbdSlam)
    assert slam.stats.fallbacks == 0
    assert slam.stats.keyframes >= 5
    assert slam.stats.loop_closures >= 1  # the path comes back to its start


def test_first_pose_is_the_odometry_pose(room_sequence: list[Frame]) -> None:
    first = room_sequence[0]
    np.testing.assert_array_equal(
        make_pose_estimator("rgbd").estimate(first), first.world_T_camera_odom
    )


def blank_wall(frame: Frame) -> Frame:
    """No texture, no structure: a flat grey wall 1.5 m ahead fills the view."""
    return replace(
        frame,
        rgb=np.full_like(frame.rgb, 128),
        depth_m=np.full_like(frame.depth_m, 1.5),
    )


def no_depth(frame: Frame) -> Frame:
    return replace(frame, rgb=np.zeros_like(frame.rgb), depth_m=np.zeros_like(frame.depth_m))


def test_bad_frames_fall_back_to_odometry(
    room_sequence: list[Frame], caplog: pytest.LogCaptureFixture
) -> None:
    bad = {30: no_depth, 31: no_depth, 32: no_depth, 50: blank_wall, 51: blank_wall}
    frames = [bad[i](f) if i in bad else f for i, f in enumerate(room_sequence)]
    slam = RgbdSlam()
    with caplog.at_level(logging.DEBUG, logger="curiousbot.slam"):
        poses = run(slam, frames)
    assert slam.stats.fallbacks >= len(bad)
    fallbacks = [r for r in caplog.records if "using odometry" in r.getMessage()]
    assert len(fallbacks) == slam.stats.fallbacks  # every one logged ...
    warnings = [r.getMessage() for r in fallbacks if r.levelno == logging.WARNING]
    assert len(warnings) == 2  # ... but one warning per stretch (30-32, 50-51)
    assert any("t=6.00s" in w for w in warnings) and any("t=10.00s" in w for w in warnings)
    resumed = [r.getMessage() for r in caplog.records if "tracking resumed" in r.getMessage()]
    assert any("after 3 frames" in m for m in resumed), resumed
    for i in bad:  # each bad frame: previous estimate + the odometry increment
        increment = se3.relative(frames[i - 1].world_T_camera_odom, frames[i].world_T_camera_odom)
        np.testing.assert_allclose(poses[i], poses[i - 1] @ increment, atol=1e-9)
    odometry = absolute_trajectory_error([f.world_T_camera_odom for f in frames], truth(frames))
    rgbd = absolute_trajectory_error(poses, truth(frames))
    assert rgbd.rmse_m < odometry.rmse_m / 2  # tracking recovers after the bad frames


def test_still_frames_reuse_the_last_estimate(room_sequence: list[Frame]) -> None:
    slam = RgbdSlam()
    poses = run(slam, room_sequence[:10])
    for _ in range(3):
        np.testing.assert_allclose(slam.estimate(room_sequence[9]), poses[-1], atol=1e-12)
    assert slam.stats.still_frames == 3
    assert slam.stats.registrations == 9


def test_other_camera_gets_the_stream_correction(room_sequence: list[Frame]) -> None:
    slam = RgbdSlam()
    poses = run(slam, room_sequence[:20])
    hand = replace(room_sequence[19], camera="hand")
    np.testing.assert_allclose(slam.estimate(hand), poses[-1], atol=1e-9)
    assert slam.stats.other_camera_frames == 1


def test_reset_reproduces_the_run(room_sequence: list[Frame]) -> None:
    slam = RgbdSlam()
    first = run(slam, room_sequence[:25])
    slam.reset()
    second = run(slam, room_sequence[:25])
    np.testing.assert_array_equal(np.array(first), np.array(second))  # one Open3D thread


def test_changed_intrinsics_are_refused(room_sequence: list[Frame]) -> None:
    slam = RgbdSlam()
    slam.estimate(room_sequence[0])
    f = room_sequence[1]
    k = f.intrinsics
    other = replace(
        f, intrinsics=CameraIntrinsics(k.width, k.height, k.fx * 1.1, k.fy * 1.1, k.cx, k.cy)
    )
    with pytest.raises(SlamError, match="one estimator per camera stream"):
        slam.estimate(other)


@pytest.fixture(scope="module")
def lap_with_a_blind_turn() -> list[Frame]:
    """A lap back to the start and on (130 frames); the first turn is blind and odometry
    picks up 2 degrees of heading error during it (like turning at a close obstacle)."""
    from synthetic_room import SyntheticRoom, frames

    room = SyntheticRoom(seed=0, width=320, height=240)
    try:
        lap = list(frames(room, n_frames=130, seed=0))
    finally:
        room.close()
    pivot = lap[23].world_T_camera_odom[:3, 3]
    error = np.eye(4)
    error[:3, :3] = Rotation.from_euler("z", 2.0, degrees=True).as_matrix()
    error[:3, 3] = pivot - error[:3, :3] @ pivot  # rotate about the camera at the turn
    out = []
    for i, f in enumerate(lap):
        if i >= 24:
            f = replace(f, world_T_camera_odom=error @ f.world_T_camera_odom)
        if 21 <= i <= 26:
            f = no_depth(f)
        out.append(f)
    return out


def lap_error(frames: list[Frame], loop_closure: bool, relocalization: bool):
    """ATE of the lap's last 10 frames, and the estimator (for its stats)."""
    config = SlamConfig().model_copy(
        update={
            "loop_closure": LoopClosureConfig(enabled=loop_closure),
            "relocalization": RelocalizationConfig(enabled=relocalization),
        }
    )
    slam = RgbdSlam(config)
    poses = run(slam, frames)
    return absolute_trajectory_error(poses[-10:], truth(frames)[-10:]).rmse_m, slam


def test_loop_closure_ties_a_drifted_estimate_back(lap_with_a_blind_turn: list[Frame]) -> None:
    """Back at the start, loop closure corrects what the blind turn left (off: it stays)."""
    on, slam = lap_error(lap_with_a_blind_turn, loop_closure=True, relocalization=False)
    off, _ = lap_error(lap_with_a_blind_turn, loop_closure=False, relocalization=False)
    assert slam.stats.loop_closures >= 1
    assert off > 0.02  # the heading error is real and tracking keeps it
    assert on < off / 3
    assert on < 0.015


def test_relocalization_alone_ties_the_estimate_back(lap_with_a_blind_turn: list[Frame]) -> None:
    """Keyframe loop closure off: ICP against the older keyframes' points re-anchors."""
    on, slam = lap_error(lap_with_a_blind_turn, loop_closure=False, relocalization=True)
    off, _ = lap_error(lap_with_a_blind_turn, loop_closure=False, relocalization=False)
    assert slam.stats.relocalizations == 1
    assert slam.stats.loop_closures == 0
    # ICP ran only where the view overlaps the older keyframes' points, not on every
    # keyframe after the stretch (most look at parts of the room not seen before it)
    assert 1 <= slam.stats.relocalization_attempts < slam.stats.keyframes // 2
    assert off > 0.02
    assert on < 0.01


def test_a_second_stretch_before_the_tie_keeps_the_old_references(
    lap_with_a_blind_turn: list[Frame],
) -> None:
    """Blind again before re-anchoring: the keyframes between the two stretches carry the
    first one's error, so they must not become references (the epoch stays)."""
    frames = [no_depth(f) if 40 <= i <= 44 else f for i, f in enumerate(lap_with_a_blind_turn)]
    config = SlamConfig().model_copy(update={"loop_closure": LoopClosureConfig(enabled=False)})
    slam = RgbdSlam(config)
    poses = run(slam, frames)
    epochs = [k.epoch for k in slam._keyframes]
    assert max(epochs) == 1  # both stretches in one epoch
    assert slam.stats.relocalizations == 1
    assert absolute_trajectory_error(poses[-10:], truth(frames)[-10:]).rmse_m < 0.01


def test_runs_with_relocalization_are_reproducible(lap_with_a_blind_turn: list[Frame]) -> None:
    first, slam = lap_error(lap_with_a_blind_turn, loop_closure=False, relocalization=True)
    second, _ = lap_error(lap_with_a_blind_turn, loop_closure=False, relocalization=True)
    assert slam.stats.relocalizations == 1
    assert first == second


def test_planar_motion_keeps_the_odometry_height_and_tilt(room_sequence: list[Frame]) -> None:
    """On: every estimate differs from odometry by a rotation about z and a shift in x, y."""
    deviations = {}
    for planar in (True, False):
        slam = RgbdSlam(SlamConfig(planar_motion=planar))
        drifts = [
            pose @ se3.inverse(f.world_T_camera_odom)
            for pose, f in zip(run(slam, room_sequence), room_sequence, strict=True)
        ]
        deviations[planar] = max(
            max(abs(d[2, 3]), float(np.linalg.norm(d[2, :3] - [0.0, 0.0, 1.0]))) for d in drifts
        )
    assert deviations[True] < 1e-9
    assert deviations[False] > 1e-4  # 6-DoF registration does tilt the estimates


def test_runs_are_reproducible(room_sequence: list[Frame]) -> None:
    """With one Open3D thread (the default) the same frames give bit-identical poses."""
    first = run(RgbdSlam(), room_sequence)
    second = run(RgbdSlam(), room_sequence)
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a, b)


def test_open3d_thread_limit_is_restored() -> None:
    import open3d as o3d

    before = o3d.utility.get_max_threads()
    with open3d_threads(1):
        assert o3d.utility.get_max_threads() == 1
    assert o3d.utility.get_max_threads() == before


def test_keyframes_made_early_in_a_stretch_join_its_epoch() -> None:
    """The epoch starts at the 3rd fallback frame; keyframes from the 1st and 2nd belong
    to the stretch too (they carry its error), not to the references before it."""
    from curiousbot.slam.rgbd import _Keyframe

    slam = RgbdSlam()
    slam._keyframes = [_Keyframe(0, None, np.eye(4)), _Keyframe(1, None, np.eye(4))]
    slam._log_fallback(1.0, "test")  # the stretch starts
    slam._keyframes.append(_Keyframe(2, None, np.eye(4)))  # made from a fallback frame
    slam._log_fallback(1.2, "test")
    assert [k.epoch for k in slam._keyframes] == [0, 0, 0]
    slam._log_fallback(1.4, "test")  # reanchor_after_fallbacks = 3: a new epoch
    assert [k.epoch for k in slam._keyframes] == [0, 0, 1]
    assert not slam._tied


def test_a_slam_with_its_fused_map_cached_pickles_for_a_checkpoint() -> None:
    import pickle

    from curiousbot.slam.config import SlamConfig
    from curiousbot.slam.relocalization import build_map
    from curiousbot.slam.rgbd import RgbdSlam

    slam = RgbdSlam()
    config = SlamConfig().relocalization
    rng = np.random.default_rng(0)
    points = rng.uniform(-1.0, 1.0, (5000, 3))
    point_map = build_map([(0, np.eye(4), points)], config)
    assert point_map is not None  # an Open3D point cloud inside
    slam._map = ((0, 0), point_map)
    restored = pickle.loads(pickle.dumps(slam))
    assert restored._map is None  # a cache: rebuilt from the keyframes when needed
    assert slam._map is not None  # the running estimator keeps its own
