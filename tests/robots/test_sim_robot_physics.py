"""Interactions with physics, scripted through the Robot methods only.

The scripts read object poses from the simulator to know where to reach (a perfect
perception stand-in); everything that happens after that is physics: contact-gated grasps,
actuated joints, gravity. Scenes are small files in tests/robots/scenes.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from curiousbot.robots.base import SE2Pose

from .helpers import SCENES, approach_pose, noiseless_robot

pytestmark = pytest.mark.sim


@pytest.fixture
def world_for():
    from curiousbot.sim import load_scene
    from curiousbot.sim.world import SimWorld

    worlds = []

    def make(name: str):
        worlds.append(SimWorld.from_scene(load_scene(SCENES / f"{name}.yaml", seed=0)))
        return worlds[-1]

    yield make
    for world in worlds:
        world.close()


def _pixels(robot, label: str) -> int:
    """How many pixels of the front camera's segmentation show objects labelled `label`."""
    frame = robot.observe()
    ids = [i for i, name in frame.truth.segment_labels.items() if name == label]
    return int(np.isin(frame.truth.segmentation, ids).sum())


def _grasp(robot, grasp: np.ndarray, back_m: float = 0.12):
    """Ready pose, open, pre-grasp `back_m` behind along the approach, grasp, close."""
    pre = grasp.copy()
    pre[:3, 3] -= back_m * grasp[:3, 2]
    assert robot.ready_arm().success
    robot.open_gripper()
    assert robot.move_arm(pre).success
    assert robot.move_arm(grasp).success
    return robot.close_gripper()


def test_drawer_slides_out_when_its_handle_is_pulled(world_for):
    world = world_for("drawer")
    robot = noiseless_robot(world)
    assert robot.move_base(SE2Pose(2.5, 1.5, 0.0)).success
    handle = world.body_pose("dresser/drawer_2/handle")
    bar = (handle @ np.array([0.035, 0.0, 0.0, 1.0]))[:3]
    # A horizontal bar: approach the dresser, fingers close vertically.
    grasp = approach_pose(bar, -handle[:3, 0], np.array([0.0, 0.0, 1.0]))
    assert _grasp(robot, grasp).holding
    pull = grasp.copy()
    pull[:3, 3] -= 0.30 * grasp[:3, 2]
    assert robot.move_arm(pull).success
    robot.open_gripper()
    slide = world.data.qpos[world.model.joint("dresser/drawer_2/slide").qposadr[0]]
    others = [
        world.data.qpos[world.model.joint(f"dresser/drawer_{i}/slide").qposadr[0]] for i in (0, 1)
    ]
    assert slide == pytest.approx(0.30, abs=0.03)
    assert max(abs(v) for v in others) < 0.01  # only the grasped drawer moved
    # The hand camera, held above the open drawer, sees the cup inside.
    tray = world.body_pose("dresser/drawer_2")[:3, 3]
    above = tray + np.array([-0.28, 0.0, 0.42])
    assert robot.move_arm(
        approach_pose(above, np.array([0.6, 0.0, -1.0]), np.array([0, 1.0, 0]))
    ).success
    frame = robot.observe("hand")
    cup = [i for i, name in frame.truth.segment_labels.items() if name == "cup"]
    assert np.isin(frame.truth.segmentation, cup).sum() > 100


def test_flipped_box_shows_what_was_inside(world_for):
    world = world_for("box")
    robot = noiseless_robot(world)
    assert _pixels(robot, "toy") == 0  # under the upside-down box
    assert robot.move_base(SE2Pose(1.68, 1.5, 0.0)).success
    box = world.body_pose("box")
    near_top_edge = (box @ np.array([-0.14, 0.0, 0.215, 1.0]))[:3]
    # Reach down onto the near top edge at 45 degrees, pinch it, tip the box over its far
    # bottom edge; gravity finishes the flip.
    grasp = approach_pose(near_top_edge, np.array([1.0, 0.0, -1.0]), np.array([1.0, 0.0, 1.0]))
    assert _grasp(robot, grasp).holding
    pivot = (box @ np.array([0.16, 0.0, 0.0, 1.0]))[:3]
    for degrees in range(10, 70, 10):
        c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
        turn = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
        pose = np.eye(4)
        pose[:3, :3] = turn @ grasp[:3, :3]
        pose[:3, 3] = pivot + turn @ (grasp[:3, 3] - pivot)
        robot.move_arm(pose)
    robot.open_gripper()
    assert robot.stow_arm().success
    assert robot.move_base(SE2Pose(1.2, 1.5, 0.0)).success  # step back to see the floor
    tilt = math.degrees(math.acos(np.clip(world.body_pose("box")[2, 2], -1.0, 1.0)))
    assert tilt > 75.0  # on its side (or further), no longer over the toy
    assert _pixels(robot, "toy") > 20


def test_lifting_the_cloth_makes_the_hidden_toy_visible(world_for):
    world = world_for("cloth")
    robot = noiseless_robot(world)
    assert _pixels(robot, "toy") == 0
    assert robot.move_base(SE2Pose(1.7, 1.5, 0.0)).success
    center = world.body_pose("cloth/mesh_40")[:3, 3]  # the cloth's center vertex
    grasp = approach_pose(center, np.array([0.0, 0.0, -1.0]), np.array([0.0, 1.0, 0.0]))
    assert _grasp(robot, grasp, back_m=0.15).holding
    lifted = grasp.copy()
    lifted[:3, 3] = [center[0] - 0.1, center[1] + 0.35, 0.75]
    assert robot.move_arm(lifted).success
    assert world.body_pose("cloth/mesh_40")[2, 3] > 0.6  # the cloth came along
    assert robot.move_base(SE2Pose(1.2, 1.5, 0.0)).success
    assert _pixels(robot, "toy") > 20


def test_pushed_chair_moves_and_reveals_what_was_behind(world_for):
    world = world_for("chair")
    robot = noiseless_robot(world)
    assert _pixels(robot, "shoe") == 0
    chair_before = world.body_pose("chair")
    # Stand beside the chair, put the closed gripper against its near leg, walk sideways.
    assert robot.move_base(SE2Pose(1.95, 0.65, 0.0)).success
    assert robot.ready_arm().success
    robot.close_gripper()
    side = approach_pose(
        np.array([2.45, 1.2, 0.2]), np.array([0.0, 1.0, 0.0]), np.array([1.0, 0, 0])
    )
    assert robot.move_arm(side).success
    assert robot.move_base(SE2Pose(1.95, 1.35, 0.0)).success
    assert robot.stow_arm().success
    assert robot.move_base(SE2Pose(1.0, 1.5, 0.0)).success
    chair_after = world.body_pose("chair")
    assert chair_after[1, 3] - chair_before[1, 3] > 0.25  # pushed sideways
    assert chair_after[2, 2] > 0.95  # still upright
    assert _pixels(robot, "shoe") > 20


def test_sitting_lowers_the_camera_so_the_ball_under_the_table_shows(world_for):
    world = world_for("table")
    robot = noiseless_robot(world)
    assert _pixels(robot, "ball") == 0  # the apron hides it from a standing robot
    assert robot.sit().success
    assert _pixels(robot, "ball") > 20
    assert robot.stand().success
    assert _pixels(robot, "ball") == 0


def test_a_toy_picked_from_the_floor_can_be_placed_on_the_blanket(world_for):
    world = world_for("pick")
    robot = noiseless_robot(world)
    assert robot.move_base(SE2Pose(1.4, 1.5, 0.0)).success
    toy = world.body_pose("toy")
    height = world.scene.object("toy").size_m[2]
    grasp = approach_pose(toy[:3, 3] + [0.0, 0.0, 0.6 * height], np.array([0, 0, -1.0]), toy[:3, 0])
    assert _grasp(robot, grasp, back_m=0.15).holding
    lifted = grasp.copy()
    lifted[:3, 3] += [0.0, 0.0, 0.3]
    assert robot.move_arm(lifted).success
    assert world.body_pose("toy")[2, 3] > 0.25  # it came along
    assert robot.move_base(SE2Pose(1.4, 2.2, 0.0)).success  # carry it
    blanket = world.body_pose("blanket")[:3, 3]
    above = approach_pose(
        np.array([blanket[0], blanket[1], 0.3]), np.array([0, 0, -1.0]), toy[:3, 0]
    )
    assert robot.move_arm(above).success
    robot.open_gripper()
    assert robot.stow_arm().success
    placed = world.body_pose("toy")[:3, 3]
    assert np.linalg.norm(placed[:2] - blanket[:2]) < 0.2
    assert placed[2] < 0.05  # it fell onto the blanket and rests there
