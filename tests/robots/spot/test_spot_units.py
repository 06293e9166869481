"""The Spot backend's pure parts: frame conventions, decoding, credentials (no robot)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation


def test_hand_to_gripper_maps_the_approach_and_closing_axes():
    from curiousbot.robots.spot.frames import HAND_R_GRIPPER, hand_T_gripper

    assert np.allclose(HAND_R_GRIPPER.T @ HAND_R_GRIPPER, np.eye(3))
    assert np.isclose(np.linalg.det(HAND_R_GRIPPER), 1.0)
    # gripper z (approach) is hand x; gripper y (closing) is hand z (the claw's jaw)
    assert np.allclose(HAND_R_GRIPPER @ [0, 0, 1], [1, 0, 0])
    assert np.allclose(HAND_R_GRIPPER @ [0, 1, 0], [0, 0, 1])
    offset = hand_T_gripper(0.05)
    assert np.allclose(offset[:3, 3], [0.05, 0.0, 0.0])


@settings(max_examples=50, deadline=None)
@given(
    st.lists(st.floats(-np.pi, np.pi), min_size=3, max_size=3),
    st.lists(st.floats(-5, 5), min_size=3, max_size=3),
)
def test_pose_messages_round_trip(angles, position):
    from curiousbot.robots.spot.frames import matrix_from_proto, proto_from_matrix

    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_euler("xyz", angles).as_matrix()
    pose[:3, 3] = position
    assert np.allclose(matrix_from_proto(proto_from_matrix(pose)), pose, atol=1e-9)


def test_depth_encoding_is_millimetres_and_decodes_back():
    from bosdyn.api import image_pb2

    from curiousbot.robots.spot.images import decode_depth_m
    from curiousbot.robots.spot_emulator.images import depth_to_u16

    depth = np.array([[0.0, 0.5004, 1.2346], [np.nan, 70.0, 3.0]], dtype=np.float32)
    encoded = depth_to_u16(depth)
    assert encoded.tolist() == [[0, 500, 1235], [0, 65535, 3000]]
    image = image_pb2.Image(
        rows=2,
        cols=3,
        format=image_pb2.Image.FORMAT_RAW,
        pixel_format=image_pb2.Image.PIXEL_FORMAT_DEPTH_U16,
        data=encoded.astype("<u2").tobytes(),
    )
    assert np.allclose(decode_depth_m(image, 1000.0), encoded / 1000.0)


def test_decoding_refuses_what_it_cannot_read():
    from bosdyn.api import image_pb2

    from curiousbot.errors import RobotError
    from curiousbot.robots.spot.images import decode_depth_m, decode_rgb, intrinsics_of

    short = image_pb2.Image(
        rows=2,
        cols=2,
        format=image_pb2.Image.FORMAT_RAW,
        pixel_format=image_pb2.Image.PIXEL_FORMAT_RGB_U8,
        data=b"\x00" * 5,
    )
    with pytest.raises(RobotError, match="expected 12"):
        decode_rgb(short)
    with pytest.raises(RobotError, match="PIXEL_FORMAT_DEPTH_U16"):
        decode_depth_m(short, 1000.0)
    with pytest.raises(RobotError, match="no pinhole model"):
        intrinsics_of(image_pb2.ImageSource(name="frontleft_fisheye_image"))


def test_credentials_come_from_arguments_then_environment_then_a_prompt(monkeypatch):
    from curiousbot.robots.spot import SpotAuthError, resolve_credentials

    monkeypatch.setenv("BOSDYN_CLIENT_USERNAME", "env-user")
    monkeypatch.setenv("BOSDYN_CLIENT_PASSWORD", "env-pass")
    assert resolve_credentials("me", "mine") == ("me", "mine")
    assert resolve_credentials(None, None) == ("env-user", "env-pass")
    monkeypatch.delenv("BOSDYN_CLIENT_PASSWORD")
    assert resolve_credentials(None, None, prompt=lambda: ("x", "asked")) == ("env-user", "asked")
    monkeypatch.setattr("sys.stdin.isatty", lambda: False)
    with pytest.raises(SpotAuthError, match="BOSDYN_CLIENT_PASSWORD"):
        resolve_credentials(None, None)


def test_the_backend_never_imports_the_simulator():
    import ast
    from pathlib import Path

    import curiousbot.robots.spot as spot

    forbidden = ("curiousbot.sim", "curiousbot.robots.sim", "curiousbot.robots.spot_emulator")
    offending = []
    for path in Path(spot.__file__).parent.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            offending += [
                f"{path.name}: {n}" for n in names if n.startswith((*forbidden, "mujoco"))
            ]
    assert not offending
