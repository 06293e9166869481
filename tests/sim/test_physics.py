"""Physics of the world's objects: drawers slide, boxes flip, cloth lifts, chairs slide, and
each action reveals what was hidden (seen in the segmentation, never read from the state).

Forces are applied with `xfrc_applied` on the body a gripper would hold; the robot's own
grasping is tested in tests/robots.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from curiousbot.sim.objects.cloth import grasp_body
from curiousbot.sim.reveal_state import host_states
from curiousbot.sim.scene import load_scene
from curiousbot.sim.world import FRONT_CAMERA, SimWorld

pytestmark = pytest.mark.sim

W, H = 160, 120


def pixels(world: SimWorld, name: str) -> int:
    """How many pixels of the front view show the segment `name`."""
    view = world.render(FRONT_CAMERA, W, H)
    (segment,) = [i for i, n in view.segment_names.items() if n == name]
    return int((view.segmentation == segment).sum())


def body_id(world: SimWorld, name: str) -> int:
    return mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_BODY, name)


def drive_to(
    world: SimWorld, body: int, target: np.ndarray, steps: int, gain: float, damping: float
) -> None:
    """Pull `body` towards `target` with a damped spring force (a hand holding it).

    The force is explicit: keep damping * timestep / body mass well below 1 (a cloth vertex
    weighs a few grams).
    """
    for _ in range(steps):
        error = target - world.data.xpos[body]
        world.data.xfrc_applied[body, :3] = gain * error - damping * world.data.cvel[body][3:]
        world.step()
    world.data.xfrc_applied[:] = 0.0


def revealed(world: SimWorld, host: str) -> bool:
    return host_states(world)[host].revealed


def test_drawer_stays_shut_then_slides_out_when_its_handle_is_pulled():
    with SimWorld.from_scene(load_scene("open_drawers", seed=0)) as world:
        host = world.scene.object("book").host  # the dresser drawer holding the book
        slide = world.model.joint(f"{host}/slide")
        address = slide.qposadr[0]
        world.step(500)
        assert abs(world.data.qpos[address]) < 1e-3
        assert pixels(world, "book") == 0
        assert not revealed(world, host)
        handle = body_id(world, f"{host}/handle")
        outward = world.body_pose("dresser")[:3, 0]
        world.data.xfrc_applied[handle, :3] = 40.0 * outward
        world.step(500)
        world.data.xfrc_applied[:] = 0.0
        world.step(100)
        upper = slide.range[1]
        assert world.data.qpos[address] > 0.9 * upper
        assert revealed(world, host)
        assert np.linalg.norm(world.body_pose("book")[:3, 3] - world.body_pose(host)[:3, 3]) < 0.3


@pytest.mark.parametrize("seed", [0, 1])
def test_box_flipped_over_shows_what_was_inside(seed):
    with SimWorld.from_scene(load_scene("flip_boxes", seed=seed)) as world:
        assert world.config.leg_collisions  # the robot's legs are solid
        host = world.scene.object("toy").host
        assert pixels(world, "toy") == 0
        assert not revealed(world, host)
        box = body_id(world, host)
        mass = world.model.body_subtreemass[box]
        # roll it over away from the robot (top towards the far side), not into its legs
        away = world.body_pose(host)[:2, 3] - world.camera_pose(FRONT_CAMERA)[:2, 3]
        away /= np.linalg.norm(away)
        roll_axis = np.cross([0.0, 0.0, 1.0], [away[0], away[1], 0.0])
        for _ in range(1000):  # lift one side and roll it over until it has turned past 100 deg
            if world.body_pose(host)[2, 2] < -0.2:
                break
            world.data.xfrc_applied[box, :3] = [0.0, 0.0, 0.8 * mass * 9.81]
            world.data.xfrc_applied[box, 3:] = 0.6 * roll_axis
            world.step()
        world.data.xfrc_applied[:] = 0.0
        world.step(1000)
        assert world.body_pose(host)[2, 2] < 0.5  # no longer upside down
        assert revealed(world, host)
        assert pixels(world, "toy") > 10


def test_lifting_the_cloth_shows_what_was_under_it():
    with SimWorld.from_scene(load_scene("lift_cloth", seed=0)) as world:
        host = world.scene.object("toy").host
        assert pixels(world, "toy") == 0 and pixels(world, host) > 100
        assert not revealed(world, host)
        grasp = body_id(world, grasp_body(host))
        start = world.data.xpos[grasp].copy()
        drive_to(world, grasp, start + np.array([0.0, 0.0, 0.7]), 500, gain=20.0, damping=0.4)
        drive_to(world, grasp, start + np.array([0.0, 0.6, 0.7]), 1000, gain=20.0, damping=0.4)
        assert world.data.xpos[grasp][2] > 0.5
        assert np.isfinite(world.data.qacc).all()
        assert revealed(world, host)
        assert pixels(world, "toy") > 10


def test_pushed_chair_moves_and_reveals_what_was_behind():
    with SimWorld.from_scene(load_scene("push_boxes", seed=0)) as world:
        assert pixels(world, "toy") == 0
        assert not revealed(world, "chair")
        chair = body_id(world, "chair")
        start = world.data.xpos[chair].copy()
        camera = world.camera_pose(FRONT_CAMERA)[:3, 3]
        away = start[:2] - camera[:2]
        sideways = np.array([-away[1], away[0], 0.0]) / np.linalg.norm(away)  # to the left
        drive_to(world, chair, start + 0.6 * sideways, 1500, gain=150.0, damping=7.5)
        world.step(250)
        moved = world.data.xpos[chair] - start
        assert np.linalg.norm(moved[:2]) > 0.4
        assert abs(moved[2]) < 0.05  # slid on the floor, not thrown
        assert revealed(world, "chair")
        assert not revealed(world, world.scene.object("shoe").host)  # the carton stayed
        assert pixels(world, "toy") > 10


def test_sitting_lowers_the_camera_so_the_object_under_the_table_shows():
    from curiousbot.robots.sim import SimRobot, SimRobotConfig

    with SimWorld.from_scene(load_scene("check_underneath", seed=0)) as world:
        robot = SimRobot(
            world, SimRobotConfig.noiseless(width=W, height=H), np.random.default_rng(0)
        )
        standing_z = world.camera_pose(FRONT_CAMERA)[2, 3]
        assert pixels(world, "ball") == 0
        assert not revealed(world, "table")
        assert robot.sit().success
        assert world.camera_pose(FRONT_CAMERA)[2, 3] < standing_z - 0.2
        assert revealed(world, "table")
        assert pixels(world, "ball") > 10


def test_sitting_reveals_the_table_only_near_it_and_facing_it():
    from curiousbot.robots.base import SE2Pose
    from curiousbot.robots.sim import SimRobot, SimRobotConfig
    from curiousbot.sim.reveal_state import RevealConfig

    with SimWorld.from_scene(load_scene("check_underneath", seed=0)) as world:
        robot = SimRobot(
            world, SimRobotConfig.noiseless(width=W, height=H), np.random.default_rng(0)
        )
        start = robot.odometry()
        assert robot.sit().success
        assert revealed(world, "table")
        far = host_states(world, RevealConfig(sit_within_m=0.5))["table"]
        assert not far.revealed and far.measure >= far.threshold and "m from 'ball'" in far.note
        assert robot.stand().success
        assert robot.move_base(SE2Pose(start.x, start.y, start.yaw + math.pi)).success
        assert robot.sit().success  # low, near, but looking away from the table
        assert not revealed(world, "table")
        state = host_states(world, RevealConfig(sit_within_m=5.0))["table"]
        assert state.measure >= state.threshold
        assert not state.revealed and "rad away from 'ball'" in state.note
        assert pixels(world, "ball") == 0


def test_cabinet_door_stays_shut_then_swings_open_when_its_handle_is_pulled():
    with SimWorld.from_scene(load_scene("cabinet_corner", seed=0)) as world:
        world.step(500)
        assert not revealed(world, "cabinet") and pixels(world, "bottle") == 0
        handle = body_id(world, "cabinet/door/handle")
        hinge = world.body_pose("cabinet/door")[:3, 3]
        for _ in range(750):  # pull along the arc: tangent to the circle about the hinge
            radial = world.data.xpos[handle] - hinge
            tangent = np.cross([0.0, 0.0, -1.0], radial)  # the hinge axis is -z
            world.data.xfrc_applied[handle, :3] = 15.0 * tangent / np.linalg.norm(tangent)
            world.step()
        world.data.xfrc_applied[:] = 0.0
        world.step(250)
        state = host_states(world)["cabinet"]
        assert state.revealed and state.measure < 2.0 + 1e-3  # within the joint limit
        assert pixels(world, "bottle") > 10
