"""What a host hides stays hidden from the start: nothing pokes through a cloth, and a table
apron hides what is under it from a standing robot (seen in the segmentation)."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

from curiousbot.categories import SMALL_OBJECTS
from curiousbot.errors import SceneError
from curiousbot.sim.objects import CATEGORY_DEFAULTS
from curiousbot.sim.objects.cloth import CLOTH_MAX_COVER_HEIGHT_M
from curiousbot.sim.scene import load_scene
from curiousbot.sim.world import FRONT_CAMERA, SimWorld

pytestmark = pytest.mark.sim

# five cloths in view of the robot's start, in two rows
CLOTH_SPOTS = [(2.4, 1.3), (2.4, 2.5), (2.4, 3.7), (3.4, 1.9), (3.4, 3.1)]


def _cloth_scene(tmp_path: Path, categories: list[str]) -> Path:
    cloths = "\n".join(
        f"  - {{name: cloth_{i}, category: cloth, pose: {{x: {x}, y: {y}}}}}"
        for i, (x, y) in enumerate(CLOTH_SPOTS[: len(categories)])
    )
    hidden = "\n".join(
        f"  - {{name: hidden_{c}, category: {c}, under: cloth_{i}}}"
        for i, c in enumerate(categories)
    )
    path = tmp_path / "cloths.yaml"
    path.write_text(
        textwrap.dedent(
            """\
            name: cloths
            room: {size_m: [4.5, 5.0]}
            robot: {start: {x: 0.8, y: 2.5}}
            objects:
            """
        )
        + cloths
        + "\nhidden:\n"
        + hidden
        + "\n"
    )
    return path


def test_a_cloth_rejects_what_it_cannot_cover(tmp_path):
    tall = [c for c in SMALL_OBJECTS if CATEGORY_DEFAULTS[c].size_m[2] > CLOTH_MAX_COVER_HEIGHT_M]
    assert tall == ["bottle"]
    with pytest.raises(
        SceneError,
        match=r"'hidden_bottle' \(bottle, 0.24 m tall\) does not fit"
        r" under 'cloth_0' \(cloth",
    ):
        load_scene(_cloth_scene(tmp_path, ["bottle"]))


def test_nothing_under_a_cloth_shows_from_the_start_view(tmp_path):
    coverable = [c for c in SMALL_OBJECTS if c != "bottle"]
    scene = load_scene(_cloth_scene(tmp_path, coverable), seed=0)
    with SimWorld.from_scene(scene) as world:
        world.settle(0.5)  # drape a while longer than loading does
        view = world.render(FRONT_CAMERA, 320, 240)
        by_name = {name: i for i, name in view.segment_names.items()}
        for index, category in enumerate(coverable):
            assert (view.segmentation == by_name[f"cloth_{index}"]).sum() > 200, category
            assert (view.segmentation == by_name[f"hidden_{category}"]).sum() == 0, category
        assert np.isfinite(world.data.qacc).all()


def _toy_pixels(robot, world, toy: str) -> int:
    frame = robot.observe()
    ids = [i for i, name in world.segment_names.items() if name == toy]
    return int(np.isin(frame.truth.segmentation, ids).sum())


def test_the_toy_under_the_coffee_table_shows_sitting_and_through_the_gap_from_afar():
    """The coffee table's apron leaves a 0.22 m gap (the toy, 0.12 m tall, comes out under
    it): standing within 1.0 m of the toy (camera to toy) the apron hides it, sitting
    1.6 m away the robot sees it under the apron, and from 1.6 m and further a standing
    robot sees it through the gap too (a ray from the 0.55 m camera passes under a
    0.22 m edge 1 m away down to 0.12 m at the toy). Three headings round the start's."""
    from curiousbot.robots.base import SE2Pose
    from curiousbot.robots.sim import SimRobot, SimRobotConfig
    from curiousbot.sim.robot_model import FRONT_CAMERA_POS_M

    scene = load_scene("household", seed=0)
    toy = scene.object("toy")
    start = scene.robot_start
    towards_start = math.atan2(start.y - toy.pose.y, start.x - toy.pose.x)
    with SimWorld.from_scene(scene) as world:
        config = SimRobotConfig.noiseless(width=320, height=240, hand_camera=False)
        robot = SimRobot(world, config, np.random.default_rng(0))
        for offset_rad in (-0.5, 0.0, 0.5):
            side = towards_start + offset_rad
            for distance_m in (2.2, 1.6, 1.0, 0.8):
                reach = distance_m + FRONT_CAMERA_POS_M[0]  # camera ahead of the base center
                goal = SE2Pose(
                    toy.pose.x + reach * math.cos(side),
                    toy.pose.y + reach * math.sin(side),
                    side + math.pi,  # facing the toy
                )
                assert robot.move_base(goal).success, (offset_rad, distance_m)
                standing = _toy_pixels(robot, world, "toy")
                if distance_m <= 1.0:
                    assert standing == 0, (offset_rad, distance_m)
                else:
                    assert standing > 20, (offset_rad, distance_m)
                if distance_m == 1.6:
                    assert robot.sit().success
                    assert _toy_pixels(robot, world, "toy") > standing, offset_rad
                    assert robot.stand().success
