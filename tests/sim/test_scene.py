"""Scene files: validation errors name the field, seeds draw layouts reproducibly."""

from __future__ import annotations

import itertools
import math
import textwrap
from pathlib import Path

import pytest

from curiousbot.errors import SceneError
from curiousbot.sim.objects import CATEGORY_DEFAULTS
from curiousbot.sim.scene import list_scenes, load_scene

GOOD = """
name: tiny
room: {size_m: [4.0, 3.0]}
robot: {start: {x: 1.0, y: 1.5}}
objects:
  - {name: cab, category: cabinet, pose: {x: 3.5, y: 1.5, yaw: 3.14}}
  - {name: box1, category: box, pose: {x: 2.5, y: 1.0}}
  - {name: box2, category: box, pose: {x: 2.5, y: 2.0}, jitter: {x_m: 0.2, y_m: 0.2}}
hidden:
  - {name: toy, category: toy, inside: [box1, box2]}
distractors: {count: [0, 3], categories: [ball, cup]}
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "scene.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def test_good_file_loads_with_defaults_filled(tmp_path):
    scene = load_scene(write(tmp_path, GOOD), seed=0)
    cabinet = scene.object("cab")
    assert cabinet.size_m == CATEGORY_DEFAULTS["cabinet"].size_m
    toy = scene.object("toy")
    assert toy.hidden and toy.relation == "inside" and toy.host in ("box1", "box2")
    host = scene.object(toy.host)
    assert abs(toy.pose.x - host.pose.x) < 1e-9 and abs(toy.pose.y - host.pose.y) < 1e-9


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (("category: cabinet", "category: fridge"), "objects[0].category"),
        (("room: {size_m: [4.0, 3.0]}", "room: {size_m: [4.0]}"), "room.size_m"),
        (("robot: {start: {x: 1.0, y: 1.5}}", "robot: {start: {x: 9.0, y: 1.5}}"), "robot.start"),
        (
            ("inside: [box1, box2]", "inside: [box1, boxx]"),
            "hidden[0].inside: no object named 'boxx'",
        ),
        (("inside: [box1, box2]", "under: cab"), "hidden[0].under: 'cab' is a cabinet"),
        (("inside: [box1, box2]", "inside: box1, under: box2"), "exactly one of inside, under"),
        (("{name: box2,", "{name: box1,"), "duplicate name 'box1'"),
        (("pose: {x: 2.5, y: 1.0}", "pose: {x: 2.5, y: -1.0}"), "objects[1].pose"),
        (("{name: cab,", "{name: Cab!,"), "objects[0].name"),
        (("count: [0, 3]", "count: [3, 1]"), "distractors.count"),
        (("name: tiny", "name: tiny\ncolour: red"), "colour: unknown field"),
        (("{x: 3.5, y: 1.5, yaw: 3.14}}", "{x: 3.5, y: 1.5, yaw: 3.14}, on: cab}"), "on_top_of"),
        (("jitter: {x_m: 0.2, y_m: 0.2}", "jitter: {x_m: -0.2}"), "objects[2].jitter.x_m"),
    ],
)
def test_bad_file_names_the_field(tmp_path, edit, expected):
    old, new = edit
    assert old in GOOD
    with pytest.raises(SceneError) as info:
        load_scene(write(tmp_path, GOOD.replace(old, new, 1)))
    assert expected in str(info.value)
    assert str(tmp_path) in str(info.value)  # the message names the file


def test_missing_field_and_bad_yaml_and_unknown_name(tmp_path):
    with pytest.raises(SceneError, match="robot: required field missing"):
        load_scene(write(tmp_path, GOOD.replace("robot: {start: {x: 1.0, y: 1.5}}", "")))
    with pytest.raises(SceneError, match="not valid YAML"):
        load_scene(write(tmp_path, "name: [unclosed"))
    with pytest.raises(SceneError, match=r"not valid YAML \(line 2, column 7: cannot read the"):
        load_scene(write(tmp_path, "name: tiny\nwhen: 2001-02-30\n"))  # an impossible date
    with pytest.raises(SceneError, match=r"built-in scenes: .*household"):
        load_scene("no_such_scene")


def test_overlapping_or_outside_objects_are_rejected(tmp_path):
    text = GOOD.replace(
        "{name: box1, category: box, pose: {x: 2.5, y: 1.0}}",
        "{name: box1, category: box, pose: {x: 2.5, y: 1.9}}",
    )
    with pytest.raises(SceneError, match="object 'box1' and object 'box2' overlap"):
        load_scene(write(tmp_path, text))
    text = GOOD.replace("pose: {x: 3.5, y: 1.5, yaw: 3.14}", "pose: {x: 3.9, y: 1.5, yaw: 3.14}")
    with pytest.raises(SceneError, match="'cab' reaches through a wall"):
        load_scene(write(tmp_path, text))


def test_robot_and_partitions_must_not_collide_with_objects(tmp_path):
    text = GOOD.replace("robot: {start: {x: 1.0, y: 1.5}}", "robot: {start: {x: 2.2, y: 1.0}}")
    with pytest.raises(SceneError, match=r"object 'box1' and the robot at robot\.start overlap"):
        load_scene(write(tmp_path, text))
    text = GOOD.replace("robot: {start: {x: 1.0, y: 1.5}}", "robot: {start: {x: 0.3, y: 1.5}}")
    with pytest.raises(SceneError, match="puts the robot through a wall"):
        load_scene(write(tmp_path, text))
    text = GOOD.replace(
        "room: {size_m: [4.0, 3.0]}",
        "room: {size_m: [4.0, 3.0], partitions: [{start: [2.5, 0.0], end: [2.5, 1.2]}]}",
    )
    with pytest.raises(SceneError, match=r"object 'box1' and wall room.partitions\[0\] overlap"):
        load_scene(write(tmp_path, text))


def test_no_room_behind_a_host_against_the_wall(tmp_path):
    text = GOOD.replace(
        "  - {name: box1, category: box, pose: {x: 2.5, y: 1.0}}",
        "  - {name: box1, category: box, pose: {x: 2.5, y: 1.0}}\n"
        "  - {name: crate, category: large_box, pose: {x: 3.6, y: 2.5}}",
    ).replace(
        "{name: toy, category: toy, inside: [box1, box2]}",
        "{name: toy, category: toy, behind: crate}",
    )
    with pytest.raises(SceneError, match="no free floor behind 'crate' for 'toy'"):
        load_scene(write(tmp_path, text))


def test_scene_level_errors_carry_no_empty_location(tmp_path):
    path = write(tmp_path, GOOD.replace("inside: [box1, box2]", "inside: boxx"))
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert str(info.value) == (
        f"{path}: hidden[0].inside: no object named 'boxx'; valid hosts: ['cab', 'box1', 'box2']"
    )


def test_a_drawer_of_a_cabinet_is_rejected_without_listing_drawers(tmp_path):
    path = write(tmp_path, GOOD.replace("inside: [box1, box2]", "inside: cab/drawer_0"))
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert str(info.value) == (
        f"{path}: hidden[0].inside: 'cab/drawer_0' names a drawer of 'cab', but a cabinet has"
        " no drawers; write inside: cab (only a drawer_unit's drawers can be named)"
    )


def test_hidden_object_too_tall_for_its_host(tmp_path):
    text = GOOD.replace("{name: toy, category: toy,", "{name: toy, category: bottle,")
    with pytest.raises(SceneError, match=r"'toy' .* does not fit inside 'box"):
        load_scene(write(tmp_path, text))


def test_seed_draws_the_same_layout_every_time_and_others_differ(tmp_path):
    path = write(tmp_path, GOOD)
    assert load_scene(path, seed=5) == load_scene(path, seed=5)
    layouts = {
        (
            load_scene(path, seed=s).object("box2").pose.x,
            load_scene(path, seed=s).object("toy").host,
        )
        for s in range(6)
    }
    assert len(layouts) == 6
    hosts = {load_scene(path, seed=s).object("toy").host for s in range(12)}
    assert hosts == {"box1", "box2"}
    counts = {len(load_scene(path, seed=s).objects) for s in range(12)}
    assert len(counts) > 1  # the number of distractors varies


def test_builtin_scenes_cover_the_task_families_and_six_layouts():
    scenes = [load_scene(name) for name in list_scenes()]
    tasks = {s.task for s in scenes}
    assert {
        "flip_boxes",
        "open_drawers",
        "check_underneath",
        "push_boxes",
        "lift_cloth",
        "household",
    } <= tasks
    assert len({s.room.layout for s in scenes}) >= 6
    assert len(CATEGORY_DEFAULTS) >= 12


@pytest.mark.parametrize("name", list_scenes())
def test_builtin_scene_draws_valid_layouts(name):
    for seed in range(5):
        scene = load_scene(name, seed=seed)
        sx, sy = scene.room.size_m
        names = [o.name for o in scene.objects]
        assert len(names) == len(set(names))
        assert scene.hidden_objects, "every built-in scene hides something"
        for obj in scene.objects:
            assert 0.0 < obj.pose.x < sx and 0.0 < obj.pose.y < sy, obj.name


def test_schema_vocabulary_matches_the_shared_labels():
    from curiousbot import categories as cat
    from curiousbot.sim.scene import CATEGORIES, SmallCategory

    assert set(CATEGORIES) == set(cat.FURNITURE) | set(cat.SMALL_OBJECTS)
    assert set(SmallCategory.__args__) == set(cat.SMALL_OBJECTS)
    assert set(CATEGORY_DEFAULTS) == set(CATEGORIES)


def _hiding(tmp_path: Path, host: str, count: int, category: str = "toy") -> Path:
    lines = "\n".join(
        f"  - {{name: t{i}, category: {category}, inside: {host}}}" for i in range(count)
    )
    text = GOOD.split("hidden:")[0] + "hidden:\n" + lines + "\n"
    return write(tmp_path, text)


def test_hidden_objects_must_fit_their_host_side_by_side(tmp_path):
    load_scene(_hiding(tmp_path, "box1", 1))
    with pytest.raises(SceneError, match=r"'t0' \(toy\), 't1' \(toy\) do not fit inside 'box1'"):
        load_scene(_hiding(tmp_path, "box1", 2))
    assert len(load_scene(_hiding(tmp_path, "cab", 3)).hidden_objects) == 3
    with pytest.raises(SceneError, match=r"and 37 more do not fit inside 'cab' \(cabinet\)"):
        load_scene(_hiding(tmp_path, "cab", 40))
    with pytest.raises(SceneError, match="do not fit inside 'cab'"):
        load_scene(_hiding(tmp_path, "cab", 4))


def test_hidden_objects_side_by_side_do_not_overlap(tmp_path):
    scene = load_scene(_hiding(tmp_path, "cab", 3))
    toys = scene.hidden_objects
    radius = 0.5 * math.hypot(*CATEGORY_DEFAULTS["toy"].size_m[:2])
    for a, b in itertools.pairwise(toys):
        assert math.hypot(a.pose.x - b.pose.x, a.pose.y - b.pose.y) >= 2 * radius


@pytest.mark.parametrize(
    ("setting", "expected"),
    [
        ("drawers: 4", "objects[0]: drawers is a setting of drawer_unit, not of cabinet"),
        ("skirt_m: 0.3", "objects[0]: skirt_m is a setting of table, not of cabinet"),
        ("upside_down: false", "objects[0]: upside_down is a setting of box, not of cabinet"),
    ],
)
def test_a_setting_of_another_kind_is_refused_not_ignored(tmp_path, setting, expected):
    """`drawers`, `skirt_m` and `upside_down` each belong to one object kind (its record
    says so); given to another they did nothing, silently."""
    text = GOOD.replace("category: cabinet,", f"category: cabinet, {setting},")
    with pytest.raises(SceneError) as caught:
        load_scene(write(tmp_path, text))
    assert expected in str(caught.value)


def test_a_kind_setting_is_accepted_on_its_own_kind(tmp_path):
    box1 = "{name: box1, category: box, pose: {x: 2.5, y: 1.0}"
    text = GOOD.replace(box1, box1 + ", upside_down: false")
    assert not load_scene(write(tmp_path, text)).object("box1").upside_down
