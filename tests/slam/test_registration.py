"""Registration of rendered frames: accuracy from an odometry guess, and its gates."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from curiousbot.robots.base import Frame
from curiousbot.slam import RegistrationConfig, se3
from curiousbot.slam.registration import _downsample_depth, constraint_ratio, prepare, register

pytestmark = pytest.mark.sim
CONFIG = RegistrationConfig()


def pair(frames: list[Frame], source: int, target: int) -> tuple[np.ndarray, np.ndarray]:
    """(true, odometry) target_T_source."""
    s, t = frames[source], frames[target]
    return (
        se3.relative(t.truth.world_T_camera_true, s.truth.world_T_camera_true),
        se3.relative(t.world_T_camera_odom, s.world_T_camera_odom),
    )


def test_registration_corrects_the_odometry_guess(room_sequence: list[Frame]) -> None:
    source, target = prepare(room_sequence[12], CONFIG), prepare(room_sequence[8], CONFIG)
    true, odometry = pair(room_sequence, 12, 8)
    guess = odometry.copy()
    guess[:3, 3] += [0.02, -0.01, 0.01]  # a worse guess than odometry gives
    result = register(source, target, guess, odometry, CONFIG)
    assert result.reliable, result.reason
    error = se3.relative(true, result.target_T_source)
    assert se3.translation_m(error) < 0.003
    assert se3.rotation_rad(error) < np.radians(0.2)
    assert result.overlap > 0.5


def test_a_result_far_from_odometry_is_refused(room_sequence: list[Frame]) -> None:
    source, target = prepare(room_sequence[12], CONFIG), prepare(room_sequence[8], CONFIG)
    _, odometry = pair(room_sequence, 12, 8)
    claimed = odometry.copy()
    claimed[:3, 3] += [0.2, 0.0, 0.0]  # odometry "says" 20 cm more than the images show
    result = register(source, target, odometry, claimed, CONFIG)
    assert not result.reliable
    assert "disagrees with odometry" in result.reason
    np.testing.assert_array_equal(result.target_T_source, odometry)  # the guess, unchanged


def test_no_depth_is_refused_before_registering(room_sequence: list[Frame]) -> None:
    blind = replace(room_sequence[12], depth_m=np.zeros_like(room_sequence[12].depth_m))
    source, target = prepare(blind, CONFIG), prepare(room_sequence[8], CONFIG)
    _, odometry = pair(room_sequence, 12, 8)
    result = register(source, target, odometry, odometry, CONFIG)
    assert not result.reliable
    assert "valid depth" in result.reason


def test_blank_wall_is_degenerate_and_a_room_is_not(room_sequence: list[Frame]) -> None:
    frame = room_sequence[0]
    wall = replace(
        frame, rgb=np.full_like(frame.rgb, 128), depth_m=np.full_like(frame.depth_m, 1.5)
    )
    assert constraint_ratio(prepare(wall, CONFIG)) < CONFIG.min_constraint_ratio / 10
    assert constraint_ratio(prepare(frame, CONFIG)) > CONFIG.min_constraint_ratio


def test_downsampling_keeps_the_pinhole_geometry(room_sequence: list[Frame]) -> None:
    """A point seen at full resolution projects onto the same block at half resolution."""
    frame = room_sequence[0]
    prepared = prepare(frame, RegistrationConfig(downsample=2))
    k_full, k_half = frame.intrinsics.matrix, prepared.k_matrix
    point = np.array([0.3, -0.2, 2.0])
    u_full = (k_full @ point)[:2] / point[2]
    u_half = (k_half @ point)[:2] / point[2]
    np.testing.assert_allclose(u_half, (u_full - 0.5) / 2.0, atol=1e-9)
    assert prepared.depth_m.shape == (frame.intrinsics.height // 2, frame.intrinsics.width // 2)


def with_holes(frame: Frame, fraction: float, seed: int) -> Frame:
    """Depth missing at random pixels, like the scattered dropouts of a stereo sensor."""
    rng = np.random.default_rng(seed)
    holes = rng.random(frame.depth_m.shape) < fraction
    return replace(frame, depth_m=np.where(holes, 0.0, frame.depth_m).astype(np.float32))


def test_scattered_missing_depth_keeps_registration(room_sequence: list[Frame]) -> None:
    """5 % of the depth pixels missing: blocks average their valid pixels, nothing is lost."""
    clean = prepare(room_sequence[12], CONFIG)
    source = prepare(with_holes(room_sequence[12], 0.05, seed=1), CONFIG)
    target = prepare(with_holes(room_sequence[8], 0.05, seed=2), CONFIG)
    assert source.valid_depth_fraction > clean.valid_depth_fraction - 0.01
    true, odometry = pair(room_sequence, 12, 8)
    result = register(source, target, odometry, odometry, CONFIG)
    assert result.reliable, result.reason
    assert result.overlap > 0.5
    error = se3.relative(true, result.target_T_source)
    assert se3.translation_m(error) < 0.003
    assert se3.rotation_rad(error) < np.radians(0.2)


def test_downsampling_does_not_mix_depths_across_an_edge() -> None:
    """A block straddling a depth edge is dropped; one with a hole averages the rest."""
    depth = np.array([[1.0, 1.0, 1.0, 2.0], [1.0, 0.0, 1.0, 2.0]], dtype=np.float32)
    np.testing.assert_allclose(_downsample_depth(depth, 2), [[1.0, 0.0]])
    assert _downsample_depth(np.zeros((2, 2), np.float32), 2)[0, 0] == 0.0
