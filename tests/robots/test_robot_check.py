"""check_robot: SimRobot passes the Robot contract; a backend that breaks it is caught."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from curiousbot.errors import RobotError
from curiousbot.robots.check import check_robot

pytestmark = pytest.mark.sim


def test_sim_robot_passes_check_robot_with_noise_on(cabinet_world):
    from curiousbot.robots.sim import SimRobot, SimRobotConfig

    robot = SimRobot(cabinet_world, SimRobotConfig(width=80, height=60), np.random.default_rng(3))
    ran = check_robot(robot)
    assert {"observe", "move_base", "move_arm", "gripper", "sit_stand", "stow_arm"} <= set(ran)


class _MillimetreDepth:
    """A wrapper whose depth is in millimetres and whose sit does nothing: two violations."""

    def __init__(self, robot) -> None:
        self._robot = robot

    def __getattr__(self, name):
        return getattr(self._robot, name)

    def cameras(self):
        return self._robot.cameras()

    def observe(self, camera="front"):
        frame = self._robot.observe(camera)
        return replace(frame, depth_m=(frame.depth_m * 1000.0).astype(np.float32))

    def odometry(self):
        return self._robot.odometry()

    def move_base(self, goal, timeout_s=20.0):
        return self._robot.move_base(goal, timeout_s)

    def move_arm(self, world_T_gripper, timeout_s=10.0):
        return self._robot.move_arm(world_T_gripper, timeout_s)

    def stow_arm(self):
        return self._robot.stow_arm()

    def open_gripper(self):
        return self._robot.open_gripper()

    def close_gripper(self):
        return self._robot.close_gripper()

    def sit(self):
        return self._robot.stand()  # broken on purpose

    def stand(self):
        return self._robot.stand()

    def gripper_pose(self):
        return self._robot.gripper_pose()


def test_check_robot_names_every_violation(cabinet_world):
    from .helpers import noiseless_robot

    broken = _MillimetreDepth(noiseless_robot(cabinet_world, width=80, height=60))
    with pytest.raises(RobotError) as info:
        check_robot(broken)
    message = str(info.value)
    assert "not metres" in message
    assert "sit() must lower the main camera" in message


def test_check_robot_refuses_non_robots():
    with pytest.raises(RobotError, match="does not implement the Robot protocol"):
        check_robot(object())


def _builtin_scenes() -> list[str]:
    from curiousbot.sim import list_scenes

    return list_scenes()


@pytest.mark.parametrize("scene_name", _builtin_scenes())
def test_sim_robot_passes_check_robot_in_every_builtin_scene(scene_name):
    from curiousbot.robots.sim import SimRobot, SimRobotConfig
    from curiousbot.sim import load_scene
    from curiousbot.sim.world import SimWorld

    with SimWorld.from_scene(load_scene(scene_name, seed=0)) as world:
        robot = SimRobot(world, SimRobotConfig(width=64, height=48), np.random.default_rng(0))
        check_robot(robot)
