"""The simple estimators, the factory, the ATE metric and the SE(3) helpers (no rendering)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from curiousbot.components import BUILTIN
from curiousbot.errors import CuriousbotError
from curiousbot.robots.base import CameraIntrinsics, Frame
from curiousbot.robots.sim import SIM_COMPONENTS, SimTruth
from curiousbot.slam import (
    ESTIMATOR_NAMES,
    PoseEstimator,
    SlamConfig,
    SlamError,
    absolute_trajectory_error,
    make_pose_estimator,
    se3,
)

K = CameraIntrinsics.from_fov(64, 48, math.radians(60))


def build(config: str | SlamConfig) -> PoseEstimator:
    """Any named estimator, the sim backend's `ground_truth` included."""
    config = SlamConfig(estimator=config) if isinstance(config, str) else config  # type: ignore[arg-type]
    return (BUILTIN | SIM_COMPONENTS).build_pose_estimator(config)


def random_pose(rng: np.random.Generator) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = Rotation.random(random_state=rng.integers(1 << 31)).as_matrix()
    pose[:3, 3] = rng.uniform(-2, 2, size=3)
    return pose


def make_frame(odom: np.ndarray, true: np.ndarray | None = None) -> Frame:
    return Frame(
        rgb=np.zeros((48, 64, 3), np.uint8),
        depth_m=np.ones((48, 64), np.float32),
        intrinsics=K,
        t=0.0,
        world_T_camera_odom=odom,
        truth=SimTruth(world_T_camera_true=true),
    )


@pytest.mark.parametrize("name", ESTIMATOR_NAMES)
def test_factory_builds_each_named_estimator(name: str) -> None:
    estimator = build(name)
    assert isinstance(estimator, PoseEstimator)
    assert estimator.name == name
    assert build(SlamConfig(estimator=name)).name == name


def test_factory_default_is_rgbd() -> None:
    assert make_pose_estimator().name == "rgbd"


def test_unknown_estimator_names_the_choices() -> None:
    with pytest.raises(SlamError, match=r"'slam9'.*odometry, rgbd, ground_truth"):
        make_pose_estimator("slam9")
    assert issubclass(SlamError, CuriousbotError)


def test_odometry_and_ground_truth_return_their_pose() -> None:
    rng = np.random.default_rng(0)
    odom, true = random_pose(rng), random_pose(rng)
    frame = make_frame(odom, true)
    np.testing.assert_array_equal(make_pose_estimator("odometry").estimate(frame), odom)
    np.testing.assert_array_equal(build("ground_truth").estimate(frame), true)


def test_ground_truth_refuses_real_robot_frames() -> None:
    with pytest.raises(SlamError, match=r"ground_truth.*simulator"):
        build("ground_truth").estimate(make_frame(np.eye(4)))
    with pytest.raises(SlamError, match=r"ground_truth.*simulator"):
        build("ground_truth").estimate(replace(make_frame(np.eye(4)), truth=None))


def test_ground_truth_is_built_by_the_sim_backend_only() -> None:
    with pytest.raises(SlamError, match=r"'ground_truth'.*curiousbot\.robots\.sim\.true_pose"):
        make_pose_estimator("ground_truth")


def test_ate_is_zero_on_identical_and_exact_on_shifted_trajectories() -> None:
    rng = np.random.default_rng(1)
    truth = [random_pose(rng) for _ in range(20)]
    zero = absolute_trajectory_error(truth, truth)
    assert zero.rmse_m == pytest.approx(0.0, abs=1e-12)
    assert zero.rmse_rad == pytest.approx(0.0, abs=1e-6)
    shifted = [p.copy() for p in truth]
    for p in shifted:
        p[:3, 3] += [0.03, 0.04, 0.0]  # 5 cm everywhere
    error = absolute_trajectory_error(shifted, truth)
    assert error.rmse_m == pytest.approx(0.05)
    assert error.max_m == pytest.approx(0.05)
    assert error.frames == 20


def test_ate_rejects_mismatched_lengths() -> None:
    with pytest.raises(SlamError, match="3 and 2"):
        absolute_trajectory_error([np.eye(4)] * 3, [np.eye(4)] * 2)


def test_se3_inverse_relative_and_angles() -> None:
    rng = np.random.default_rng(2)
    for _ in range(20):
        a, b = random_pose(rng), random_pose(rng)
        np.testing.assert_allclose(se3.inverse(a) @ a, np.eye(4), atol=1e-12)
        np.testing.assert_allclose(a @ se3.relative(a, b), b, atol=1e-12)
    turn = np.eye(4)
    turn[:3, :3] = Rotation.from_rotvec([0.0, 0.3, 0.0]).as_matrix()
    turn[:3, 3] = [0.0, 3.0, 4.0]
    assert se3.rotation_rad(turn) == pytest.approx(0.3)
    assert se3.translation_m(turn) == pytest.approx(5.0)


@pytest.mark.parametrize("name", ["odometry", "rgbd"])
def test_non_finite_odometry_pose_is_a_clear_error(name: str) -> None:
    bad = np.eye(4)
    bad[0, 3] = np.nan
    with pytest.raises(SlamError, match="world_T_camera_odom must be a finite 4x4"):
        make_pose_estimator(name).estimate(make_frame(bad))


def test_missing_open3d_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    """No Open3D (ImportError) or no libusb (OSError from dlopen): say what to install."""
    import builtins
    import sys

    from curiousbot.errors import MissingDependencyError

    monkeypatch.setitem(sys.modules, "curiousbot.slam.rgbd", None)  # import fails
    with pytest.raises(MissingDependencyError, match="open3d-cpu") as info:
        make_pose_estimator("rgbd")
    for hint in ("libusb-1.0-0", "'odometry'"):
        assert hint in str(info.value)

    real_import = builtins.__import__

    def no_libusb(name: str, *args: object, **kwargs: object) -> object:
        if name == "curiousbot.slam.rgbd":
            raise OSError("libusb-1.0.so.0: cannot open shared object file")
        return real_import(name, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.delitem(sys.modules, "curiousbot.slam.rgbd")
    monkeypatch.setattr(builtins, "__import__", no_libusb)
    with pytest.raises(MissingDependencyError, match=r"libusb-1\.0\.so\.0"):
        make_pose_estimator(SlamConfig(estimator="rgbd"))
    assert isinstance(make_pose_estimator("odometry"), PoseEstimator)  # the alternative works
