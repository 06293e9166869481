import numpy as np
import pytest

from curiousbot.errors import CuriousbotError, FrameError
from curiousbot.robots.base import CameraIntrinsics, Frame, SE2Pose
from curiousbot.robots.sim import SimTruth

K = CameraIntrinsics.from_fov(8, 6, np.deg2rad(87.0))


def frame(**overrides) -> Frame:
    fields = dict(
        rgb=np.zeros((6, 8, 3), np.uint8),
        depth_m=np.ones((6, 8), np.float32),
        intrinsics=K,
        t=0.0,
        world_T_camera_odom=np.eye(4),
    )
    fields.update(overrides)
    return Frame(**fields)


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"rgb": np.zeros((6, 8, 3), np.float32)}, "rgb must be uint8 6x8x3"),
        ({"rgb": np.zeros((6, 8), np.uint8)}, "rgb must be uint8"),
        ({"depth_m": np.ones((6, 8), np.float64)}, "depth_m must be float32 6x8"),
        ({"depth_m": np.ones((8, 6), np.float32)}, r"got float32 \(8, 6\)"),
        ({"world_T_camera_odom": np.eye(3)}, "world_T_camera_odom must be a 4x4"),
        ({"truth": SimTruth(world_T_camera_true=np.eye(3))}, "world_T_camera_true must be a 4x4"),
        (
            {"truth": SimTruth(segmentation=np.zeros((6, 8), np.float32))},
            "segmentation must be integer",
        ),
        ({"truth": SimTruth(segmentation=np.zeros((8, 6), np.int32))}, "integer 6x8"),
    ],
)
def test_bad_frames_raise_a_frame_error(overrides, message) -> None:
    with pytest.raises(FrameError, match=message) as caught:
        frame(**overrides)
    assert isinstance(caught.value, CuriousbotError)


def test_sanitized_zeroes_nan_inf_and_negative_depth() -> None:
    depth = np.ones((6, 8), np.float32)
    depth[0, :3] = [np.nan, np.inf, -1.0]
    clean = frame(depth_m=depth).sanitized()
    assert clean.depth_m[0, :3].tolist() == [0.0, 0.0, 0.0]
    assert clean.valid_depth_fraction == pytest.approx(45 / 48)
    good = frame()
    assert good.sanitized() is good


def test_intrinsics_and_se2_helpers() -> None:
    assert K.fx == pytest.approx(4 / np.tan(np.deg2rad(87.0) / 2))
    assert K.matrix[0, 2] == pytest.approx(3.5)
    pose = SE2Pose(1.0, -2.0, 0.7)
    back = SE2Pose.from_matrix(pose.matrix())
    assert (back.x, back.y, back.yaw) == pytest.approx((1.0, -2.0, 0.7))
