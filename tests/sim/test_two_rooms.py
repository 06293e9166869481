"""The two-room scene: a doorway a Spot-sized robot drives through, seeds that build and
settle, and a host in the far room that no look-around from the start can see."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from curiousbot.sim.ground_truth import reveals
from curiousbot.sim.scene import list_scenes, load_scene, read_scene_file

from .test_ground_truth import _simulated_bounds

SEEDS = range(10)


def _doorway_m(scene_file) -> tuple[float, float]:
    """The gap (y range) between the two partition segments along x = 4 m."""
    (low, high) = sorted(scene_file.room.partitions, key=lambda w: w.start[1])
    assert low.start[0] == low.end[0] == high.start[0] == high.end[0]
    return max(low.start[1], low.end[1]), min(high.start[1], high.end[1])


def test_two_rooms_is_built_in_and_its_doorway_fits_the_robot_with_margin():
    from curiousbot.sim.robot_model import BODY_SIZE_M

    assert "two_rooms" in list_scenes()
    scene_file = read_scene_file("two_rooms")
    bottom, top = _doorway_m(scene_file)
    width_m = top - bottom
    # the legs stand 0.04 m outside the body's sides, capsules of radius 0.04
    robot_width_m = BODY_SIZE_M[1] + 2 * (0.04 + 0.04)
    assert width_m >= robot_width_m + 2 * 0.3  # 0.3 m on each side
    # wide enough to turn in: the footprint's diagonal (legs included) fits
    assert width_m > math.hypot(BODY_SIZE_M[0], robot_width_m)
    for seed in SEEDS:
        scene = load_scene("two_rooms", seed=seed)
        start = scene.robot_start
        assert start.x < 4.0  # the robot starts in the west room
        by_room = {h: scene.object(h.split("/")[0]).pose.x > 4.0 for h in reveals(scene)}
        assert set(by_room.values()) == {True, False}  # something hidden in each room


@pytest.mark.sim
def test_every_seed_builds_settles_and_matches_its_ground_truth():
    from curiousbot.sim.world import SimWorld

    for seed in SEEDS:
        with SimWorld.from_scene(load_scene("two_rooms", seed=seed)) as world:
            model, data = world.model, world.data
            for obj in world.objects.values():
                if obj.free_joint is not None:
                    dof = model.joint(obj.free_joint).dofadr[0]
                    assert np.abs(data.qvel[dof : dof + 6]).max() < 0.02, (seed, obj.name)
            graph = world.ground_truth()
            for obj in world.objects.values():
                for segment in obj.segments:
                    points = _simulated_bounds(world, obj.segment_ids[segment.name], segment.flexes)
                    node = graph.node(segment.name)
                    error = max(
                        np.abs(points.min(axis=0) - node.bounds_min).max(),
                        np.abs(points.max(axis=0) - node.bounds_max).max(),
                    )
                    assert error < 0.05, (seed, segment.name, error)


@pytest.mark.sim
def test_no_look_around_from_the_start_sees_the_east_room_host():
    """Turning on the spot through 8 headings (the 87 degree views overlap), the robot sees
    the crate (west room) at its start heading and never the low table, the cup on it or
    the toy under it."""
    from curiousbot.sim.world import FRONT_CAMERA, SimWorld

    east = {"low_table", "cup", "toy"}
    for seed in SEEDS:
        with SimWorld.from_scene(load_scene("two_rooms", seed=seed)) as world:
            model, data = world.model, world.data
            yaw = model.joint("robot/base_yaw").qposadr[0]
            for k in range(8):
                data.qpos[yaw] = k * math.tau / 8
                mujoco.mj_forward(model, data)
                view = world.render(FRONT_CAMERA, 320, 240)
                seen = {view.segment_names[i] for i in np.unique(view.segmentation) if i >= 0}
                assert not seen & east, (seed, k, seen & east)
                if k == 0:
                    assert "crate" in seen, seed
