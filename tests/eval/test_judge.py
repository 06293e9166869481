"""Success judged from the physics: reveals sampled at every frame (a sit counts while
sitting), the goal object at rest on the blanket, contacts attributed to skills."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from curiousbot.errors import SceneError
from curiousbot.eval.judge import SkillWindow, TimedSkill, attribute_contacts, judge
from curiousbot.graph.skill import Skill
from curiousbot.robots.base import SE2Pose
from curiousbot.sim.contacts import ContactClass, ContactEvent, RobotPart, summarize
from curiousbot.sim.goal_state import goal_state, goal_target
from curiousbot.sim.scene import load_scene

SCENES_DIR = __import__("pathlib").Path(__file__).parents[1] / "robots" / "scenes"


def _robot(scene, width: int = 160, height: int = 120):
    from curiousbot.robots.sim import SimRobot, SimRobotConfig
    from curiousbot.sim.world import SimWorld

    world = SimWorld.from_scene(scene)
    config = SimRobotConfig.noiseless(width=width, height=height, hand_camera=False)
    return world, SimRobot(world, config, np.random.default_rng(0))


def _set_free_pose(world, name: str, xyz, quat=(1.0, 0.0, 0.0, 0.0)) -> None:
    joint = world.model.joint(world.objects[name].free_joint)
    adr, dof = joint.qposadr[0], joint.dofadr[0]
    world.data.qpos[adr : adr + 7] = [*xyz, *quat]
    world.data.qvel[dof : dof + 6] = 0.0


@pytest.mark.sim
def test_a_sit_in_the_far_room_counts_as_revealed_after_standing_up():
    """Drive through the doorway (touching nothing), sit facing the low table, look, stand,
    look: the tracker keeps the reveal the frame saw; the crate, untouched, is missing
    until it lies on its side."""
    scene = load_scene("two_rooms", seed=0)
    world, robot = _robot(scene)
    before = judge(robot)
    assert not before.success and before.hosts_revealed == 0
    assert before.reason == "not revealed: crate, low_table"

    for goal in (SE2Pose(3.0, 3.15, 0.0), SE2Pose(5.2, 3.15, 0.0)):
        assert robot.move_base(goal).success
    toy = world.body_pose("toy")[:2, 3]
    stand_off = 1.5 + 0.57  # camera 1.5 m from the toy, 0.57 m ahead of the base center
    assert robot.move_base(SE2Pose(toy[0], toy[1] + stand_off, -math.pi / 2)).success
    assert robot.sit().success
    frame = robot.observe()  # the tracker samples here
    toy_ids = [i for i, name in world.segment_names.items() if name == "toy"]
    assert np.isin(frame.truth.segmentation, toy_ids).sum() > 5  # the frame shows the toy
    assert robot.stand().success
    robot.observe()

    from curiousbot.sim.reveal_state import host_states

    assert not host_states(world)["low_table"].revealed  # standing: not now ...
    verdict = judge(robot)
    hosts = {h.host: h for h in verdict.hosts}
    assert hosts["low_table"].revealed  # ... but it was when the frame was taken
    assert hosts["low_table"].first_revealed_s is not None
    assert hosts["low_table"].best_measure >= hosts["low_table"].last.threshold
    assert not hosts["crate"].revealed and not verdict.success
    assert verdict.reason == "not revealed: crate"
    assert verdict.contacts.furniture_contacts == 0, verdict.contacts.offending
    assert verdict.contacts.summary.count(RobotPart.BASE) == 0  # through the doorway cleanly

    crate = world.body_pose("crate")[:3, 3]
    on_side = (math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0)  # 90 deg about x
    _set_free_pose(world, "crate", (crate[0], crate[1], 0.2), on_side)
    world.settle(1.0)
    verdict = judge(robot)  # sampled again at the end, as after a skill
    assert verdict.success and verdict.reason == "" and verdict.hosts_revealed == 2
    row = verdict.to_dict()
    assert row["hosts_total"] == 2 and row["contacts"]["furniture_contacts"] == 0
    world.close()


@pytest.mark.sim
def test_the_goal_holds_only_for_an_object_at_rest_on_the_blanket():
    scene = load_scene(SCENES_DIR / "pick.yaml", seed=0)
    world, robot = _robot(scene, width=32, height=24)
    state = goal_state(world, "toy")
    assert not state.satisfied and state.object == "toy" and state.blanket == "blanket"
    assert "outside the blanket's footprint" in state.note and not state.touching
    assert not judge(robot, goal="collect toy").success

    blanket = world.body_pose("blanket")[:3, 3]
    _set_free_pose(world, "toy", (blanket[0] + 0.1, blanket[1] - 0.1, 0.1))
    world.step(25)  # 0.05 s after letting go
    assert not goal_state(world, "toy").at_rest  # falling
    world.settle(1.0)
    state = goal_state(world, "toy")
    assert state.satisfied, state.note
    assert state.inside_footprint and state.touching and state.at_rest and not state.held
    verdict = judge(robot, goal="collect the toy")
    assert verdict.success and verdict.goal is not None and verdict.goal.satisfied
    assert json.loads(json.dumps(verdict.to_dict()))["goal"]["inside_footprint"] is True

    robot._welds.activate(world.data, world.model.body("toy").id)  # in the gripper
    assert goal_state(world, "toy").note == "'toy': still held by the gripper"
    robot._welds.release_all(world.data)

    _set_free_pose(world, "toy", (blanket[0] + 0.7, blanket[1], 0.1))  # beside it
    world.settle(1.0)
    assert "outside the blanket's footprint" in goal_state(world, "toy").note
    world.close()


def test_goal_texts_name_an_object_or_a_label():
    scene = load_scene("household", seed=0)
    assert goal_target("collect toy", scene) == "toy"
    assert goal_target("Collect the toy.", scene) == "toy"
    assert goal_target("cup", scene) == "cup"
    assert goal_target("bring the coffee table", scene) == "coffee_table"
    with pytest.raises(SceneError, match=r"goal 'collect unicorn' names no object.*valid:.*toy"):
        goal_target("collect unicorn", scene)


def _event(part, kind, start_s, other="x"):
    return ContactEvent(part, other, kind, start_s, start_s + 0.5, 100.0)


def test_contacts_are_attributed_to_the_skills_that_ran():
    base, arm = RobotPart.BASE, RobotPart.ARM
    events = [
        _event(base, ContactClass.MOVABLE_FURNITURE, 11.0, "chair"),  # pushed on purpose
        _event(base, ContactClass.MOVABLE_FURNITURE, 2.0, "chair"),  # driving into it
        _event(base, ContactClass.FIXED_FURNITURE, 12.0, "sofa"),  # never
        _event(base, ContactClass.WALL, 30.0, "wall_north"),
        _event(base, ContactClass.OBJECT, 3.0, "toy"),  # kicked a toy
        _event(arm, ContactClass.FIXED_FURNITURE, 21.0, "cabinet"),  # opening it
        _event(arm, ContactClass.FIXED_FURNITURE, 40.0, "cabinet"),  # arm out, no skill
        _event(arm, ContactClass.OBJECT, 22.0, "cup"),
    ]
    windows = [SkillWindow("push", 10.0, 15.0), SkillWindow("open", 20.0, 25.0)]
    verdict = attribute_contacts(events, summarize(events), windows)
    assert verdict.furniture_contacts == 4
    assert {(e.other, e.start_s) for e in verdict.offending} == {
        ("chair", 2.0),
        ("sofa", 12.0),
        ("wall_north", 30.0),
        ("cabinet", 40.0),
    }
    assert (verdict.deliberate_pushes, verdict.object_contacts) == (1, 1)
    assert verdict.manipulation_contacts == 2 and verdict.total == len(events)
    # without windows nothing can be excused, and the arm is taken to manipulate
    blind = attribute_contacts(events, summarize(events))
    assert blind.furniture_contacts == 4 and blind.deliberate_pushes == 0
    assert blind.manipulation_contacts == 3


def test_timed_skill_records_the_window_even_when_the_skill_raises():
    from curiousbot.skills.base import FailureReason, SkillResult

    clock = iter([1.0, 4.0, 5.0, 6.5])

    class Program:
        skill = Skill.PUSH

        def __init__(self) -> None:
            self.calls = 0

        def run(self, context, node_id):
            self.calls += 1
            if self.calls == 2:
                raise RuntimeError("robot lost")
            return SkillResult.failed(self.skill, node_id, FailureReason.BLOCKED, "stuck")

    windows: list[SkillWindow] = []
    ended: list[int] = []
    timed = TimedSkill(Program(), lambda: next(clock), windows, lambda: ended.append(len(windows)))
    assert timed.skill is Skill.PUSH
    assert timed.run(None, "chair_1").reason is FailureReason.BLOCKED
    with pytest.raises(RuntimeError):
        timed.run(None, "chair_1")
    assert windows == [SkillWindow("push", 1.0, 4.0), SkillWindow("push", 5.0, 6.5)]
    assert ended == [1, 2]  # after each run, its window recorded
