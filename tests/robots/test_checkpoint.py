"""Checkpoints of the sim robot and its world: a restored run continues exactly as the
original (physics, grasp welds, odometry drift, depth noise, contact records), files are
written atomically, and a checkpoint from another world or config is refused."""

from __future__ import annotations

import os

import numpy as np
import pytest

from curiousbot.robots.base import SE2Pose

from .helpers import SCENES, approach_pose


def _robot(scene: str, rng_seed: int, **config):
    from curiousbot.robots.sim import SimRobot, SimRobotConfig
    from curiousbot.sim import load_scene
    from curiousbot.sim.world import SimWorld

    world = SimWorld.from_scene(load_scene(SCENES / f"{scene}.yaml", seed=0))
    config = SimRobotConfig(width=64, height=48, **config)  # depth noise and drift on
    return world, SimRobot(world, config, np.random.default_rng(rng_seed))


def _grasp_toy(robot, world) -> np.ndarray:
    assert robot.move_base(SE2Pose(1.4, 1.5, 0.0)).success
    toy = world.body_pose("toy")
    height = world.scene.object("toy").size_m[2]
    grasp = approach_pose(toy[:3, 3] + [0.0, 0.0, 0.6 * height], np.array([0, 0, -1.0]), toy[:3, 0])
    pre = grasp.copy()
    pre[:3, 3] -= 0.15 * grasp[:3, 2]
    robot.ready_arm()
    robot.open_gripper()
    robot.move_arm(pre)
    robot.move_arm(grasp)
    assert robot.close_gripper().holding  # the weld is active in the checkpoint
    robot.observe()
    return grasp


def _carry(robot, grasp: np.ndarray):
    """The M steps after the checkpoint: lift, drive (drift), look (noise)."""
    lifted = grasp.copy()
    lifted[:3, 3] += [0.0, 0.0, 0.3]
    results = [robot.move_arm(lifted), robot.move_base(SE2Pose(1.4, 2.2, 0.3))]
    frame = robot.observe()
    data = robot.world.data
    return {
        "results": results,
        "qpos": data.qpos.copy(),
        "qvel": data.qvel.copy(),
        "time": float(data.time),
        "odometry": robot.odometry(),
        "depth": frame.depth_m,
        "pose": frame.world_T_camera_odom,
        "held": robot.held_body(),
        "contacts": list(robot.contacts.events),
        "next_draw": robot._rng.random(),
    }


@pytest.mark.sim
def test_a_restored_robot_continues_exactly_as_the_original(tmp_path):
    world, robot = _robot("pick", rng_seed=7)
    grasp = _grasp_toy(robot, world)
    path = robot.save_checkpoint(tmp_path / "run" / "sim.npz")
    original = _carry(robot, grasp)
    assert original["held"] == "toy" and original["results"][1].success

    from curiousbot.robots.sim.checkpoint import load_checkpoint

    # a fresh world from the same scene and seed; another generator seed, overwritten
    fresh_world, fresh = _robot("pick", rng_seed=12345)
    assert fresh.held_body() is None
    load_checkpoint(fresh, path)
    assert fresh.held_body() == "toy"
    resumed = _carry(fresh, grasp)
    assert resumed["results"] == original["results"]
    for key in ("qpos", "qvel", "depth", "pose"):
        assert np.array_equal(resumed[key], original[key]), key
    for key in ("time", "odometry", "held", "contacts", "next_draw"):
        assert resumed[key] == original[key], key
    # and the drift and the noise are really on (so the equality above means something)
    true = fresh.true_base_pose()
    assert resumed["odometry"] != true
    assert resumed["depth"][resumed["depth"] > 0].std() > 0
    world.close()
    fresh_world.close()


@pytest.mark.sim
def test_a_cloth_world_restores_bit_for_bit():
    from curiousbot.sim import load_scene
    from curiousbot.sim.checkpoint import world_from_bytes, world_to_bytes
    from curiousbot.sim.world import SimWorld

    scene = load_scene(SCENES / "cloth.yaml", seed=0)
    with SimWorld.from_scene(scene) as world, SimWorld.from_scene(scene) as other:
        world.data.ctrl[:3] = [0.4, 0.1, 0.3]  # the base servos drive the robot
        world.step(100)
        blob = world_to_bytes(world)
        world.step(150)
        assert other.data.time != world.data.time
        world_from_bytes(other, blob)
        other.step(150)
        assert other.data.time == world.data.time
        assert np.array_equal(other.data.qpos, world.data.qpos)  # cloth vertices included
        assert np.array_equal(other.data.flexvert_xpos, world.data.flexvert_xpos)


@pytest.mark.sim
def test_restore_refuses_a_checkpoint_of_another_world_or_config():
    from curiousbot.sim.checkpoint import CheckpointError

    _, robot = _robot("pick", rng_seed=0)
    blob = robot.checkpoint()
    _, door = _robot("door", rng_seed=0)
    with pytest.raises(
        CheckpointError, match=r"another world.*scene: checkpoint .robot_test_pick."
    ):
        door.restore(blob)
    _, small = _robot("pick", rng_seed=0, hand_camera=False)
    with pytest.raises(CheckpointError, match=r"another robot config.*hand_camera"):
        small.restore(blob)
    from curiousbot.robots.base import Robot, SupportsCheckpoint

    assert isinstance(robot, Robot) and isinstance(robot, SupportsCheckpoint)
    assert not isinstance(object(), SupportsCheckpoint)
    with pytest.raises(CheckpointError, match="not a curiousbot checkpoint"):
        robot.restore(b"not a checkpoint")
    from curiousbot.sim.checkpoint import world_to_bytes

    with pytest.raises(CheckpointError, match="not a sim robot checkpoint"):
        robot.restore(world_to_bytes(robot.world))


def test_checkpoint_files_are_replaced_atomically(tmp_path, monkeypatch):
    from curiousbot.sim.checkpoint import write_atomic

    path = tmp_path / "ckpt" / "state.npz"
    write_atomic(path, b"first")
    assert path.read_bytes() == b"first"
    write_atomic(path, b"second")
    assert path.read_bytes() == b"second"

    def killed(src, dst):
        raise KeyboardInterrupt  # the process dies between writing and renaming

    monkeypatch.setattr(os, "replace", killed)
    with pytest.raises(KeyboardInterrupt):
        write_atomic(path, b"third, never seen")
    assert path.read_bytes() == b"second"  # the old file, whole
    assert sorted(p.name for p in path.parent.iterdir()) == ["state.npz"]  # no leftovers
