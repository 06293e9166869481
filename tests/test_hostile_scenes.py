"""Hostile scenes and options (issue 11) through render, survey and perceive.

Each case ends with exit 2 and one line naming the file (or option) and the field, with
the outputs of an earlier run in `--out` left exactly as they were.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest
from hostile_helpers import assert_one_line_error, earlier_outputs, invoke, run, snapshot

from curiousbot.eval.survey import survey_files
from curiousbot.sim.scene import SCENES_DIR, list_scenes
from curiousbot.sim.snapshot import FIRST_VIEW_FILES

GOOD = """
name: tiny
room: {size_m: [4.0, 3.0]}
robot: {start: {x: 1.0, y: 1.5}}
objects:
  - {name: cab, category: cabinet, pose: {x: 3.5, y: 1.5, yaw: 3.14}}
  - {name: box1, category: box, pose: {x: 2.5, y: 1.0}}
  - {name: box2, category: box, pose: {x: 2.5, y: 2.0}}
hidden:
  - {name: toy, category: toy, inside: [box1, box2]}
"""
OUTPUTS = {
    "render": FIRST_VIEW_FILES,
    "survey": tuple(survey_files(5)),
    "perceive": ("graph.json", "graph.txt"),
}


def scene_file(tmp_path: Path, text: str, name: str = "scene.yaml") -> str:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return str(path)


def refuse_everywhere(tmp_path: Path, scene: str, *needles: str, extra: tuple[str, ...] = ()):
    """Every scene command exits 2 naming `needles` and leaves an earlier run untouched."""
    for command, names in OUTPUTS.items():
        out = earlier_outputs(tmp_path / f"out_{command}", names)
        before = snapshot(out)
        assert_one_line_error(invoke(command, scene, "--out", str(out), *extra), *needles)
        assert snapshot(out) == before, command


def test_a_negative_seed(tmp_path) -> None:
    refuse_everywhere(tmp_path, "cabinet_corner", "seed -1", ">= 0", extra=("--seed", "-1"))


def test_a_scene_name_of_300_characters(tmp_path) -> None:
    refuse_everywhere(tmp_path, "a" * 300, "unknown scene", "300 characters", "cabinet_corner")


@pytest.mark.parametrize(
    "name", ["../scenes/household", "sim/scenes/household", "Household", "house hold", "hou$e"]
)
def test_names_outside_the_rule_never_reach_the_built_in_folder(tmp_path, name) -> None:
    assert (SCENES_DIR / "../scenes/household.yaml").exists()  # what `../` used to find
    out = earlier_outputs(tmp_path / "out", FIRST_VIEW_FILES)
    before = snapshot(out)
    line = assert_one_line_error(invoke("render", name, "--out", str(out)), name)
    assert "file not found" in line or "unknown scene" in line
    assert snapshot(out) == before


def test_built_in_scene_names_follow_the_documented_rule() -> None:
    docs = (Path(__file__).resolve().parents[1] / "docs" / "scenes.md").read_text()
    assert "lowercase letters, digits, _" in docs and "64 characters" in docs
    for name in list_scenes():
        assert name.replace("_", "").isalnum() and name == name.lower() and len(name) <= 64


def test_a_scene_file_whose_name_breaks_the_rule(tmp_path) -> None:
    path = scene_file(tmp_path, GOOD.replace("name: tiny", "name: ../Tiny Room"))
    refuse_everywhere(tmp_path, path, path, "name: '../Tiny Room' is not a valid scene name")


def test_yaml_nested_20000_deep(tmp_path) -> None:
    path = scene_file(tmp_path, "name: " + "[" * 20_000 + "]" * 20_000)
    refuse_everywhere(tmp_path, path, path, "nested too deeply", "100 levels of [ and {")


def test_yaml_nested_deeper_than_the_recursion_limit_in_block_style(tmp_path) -> None:
    path = scene_file(tmp_path, "- " * 3000 + "x\n")
    refuse_everywhere(tmp_path, path, path, "nested too deeply")


def test_a_duplicate_key_in_a_scene_file(tmp_path) -> None:
    path = scene_file(tmp_path, GOOD.replace("name: tiny", "name: tiny\nname: other"))
    refuse_everywhere(tmp_path, path, path, "line 3", "duplicate key 'name' (first on line 2)")


def test_a_duplicate_key_in_a_nested_mapping(tmp_path) -> None:
    text = GOOD.replace("{name: box1, category: box,", "{name: box1, category: box, name: b,")
    path = scene_file(tmp_path, text)
    out = tmp_path / "out"
    assert_one_line_error(invoke("render", path, "--out", str(out)), path, "duplicate key 'name'")


@pytest.mark.parametrize(
    ("text", "where"),
    [
        ("name: [unclosed\n", "line 2, column 1"),
        ("room: : x\n", "line 1, column 7"),
        ("name: tiny\n\troom: 1\n", "line 2, column 1"),
        ("a: *undefined\n", "line 1, column 4"),
    ],
)
def test_yaml_errors_are_one_line_with_the_place(tmp_path, text, where) -> None:
    path = scene_file(tmp_path, text)
    assert_one_line_error(invoke("render", path, "--out", str(tmp_path / "o")), path, where)


def test_layout_errors_name_the_file(tmp_path) -> None:
    overlap = GOOD.replace("pose: {x: 2.5, y: 1.0}", "pose: {x: 2.5, y: 1.9}")
    robot = GOOD.replace("start: {x: 1.0, y: 1.5}", "start: {x: 2.2, y: 1.0}")
    wall = GOOD.replace("start: {x: 1.0, y: 1.5}", "start: {x: 0.3, y: 1.5}")
    fit = GOOD.replace(
        "  - {name: toy, category: toy, inside: [box1, box2]}",
        "\n".join(f"  - {{name: t{i}, category: toy, inside: box1}}" for i in range(4)),
    )
    cases = [
        (overlap, "object 'box1' and object 'box2' overlap"),
        (robot, "object 'box1' and the robot at robot.start overlap"),
        (wall, "robot.start puts the robot through a wall"),
        (fit, "do not fit inside 'box1'"),
    ]
    for index, (text, message) in enumerate(cases):
        path = scene_file(tmp_path, text, f"scene{index}.yaml")
        refuse_everywhere(tmp_path, path, path, message)


def test_an_object_standing_on_itself(tmp_path) -> None:
    text = GOOD.replace(
        "  - {name: box1,",
        "  - {name: t1, category: table, pose: {x: 1.5, y: 2.5}, on_top_of: t1}\n  - {name: box1,",
    )
    path = scene_file(tmp_path, text)
    line = assert_one_line_error(
        invoke("render", path, "--out", str(tmp_path / "o")), path, "objects[1].on_top_of"
    )
    assert "'t1' is the object itself" in line and "valid: []" in line


def test_survey_writes_no_blank_line_before_its_error(tmp_path) -> None:
    outcome = run("survey", "no_such_scene", "--out", str(tmp_path / "o"))
    assert_one_line_error(outcome, "unknown scene 'no_such_scene'")
    assert not outcome.stderr.startswith("\n")


def test_an_unknown_mujoco_gl_in_a_command_that_renders_nothing() -> None:
    outcome = run("scenes", env={"MUJOCO_GL": "bogus"})
    assert_one_line_error(outcome, "MUJOCO_GL='bogus'", "valid: egl, osmesa")


def test_an_unknown_mujoco_gl_in_every_rendering_command(tmp_path) -> None:
    for command, names in OUTPUTS.items():
        out = earlier_outputs(tmp_path / f"out_{command}", names)
        before = snapshot(out)
        outcome = run(command, "cabinet_corner", "--out", str(out), env={"MUJOCO_GL": "Bogus "})
        assert_one_line_error(outcome, "MUJOCO_GL='Bogus '")
        assert snapshot(out) == before


# -- review of issue 11: more of the same families -----------------------------------------


def test_an_integer_of_more_than_4300_digits_in_a_scene_file(tmp_path) -> None:
    path = scene_file(tmp_path, GOOD.replace("x: 1.0, y: 1.5", "x: 1" + "0" * 5000 + ", y: 1.5"))
    refuse_everywhere(tmp_path, path, path, "not valid YAML", "4300 digits")


@pytest.mark.parametrize(
    ("old", "new", "field", "shown"),
    [
        ("yaw: 3.14}", "yaw: .inf}", "objects[0].pose.yaw", "inf"),
        ("start: {x: 1.0, y: 1.5}", "start: {x: 1.0, y: 1.5, yaw: .nan}", "robot.start.yaw", "nan"),
        (
            "room: {size_m: [4.0, 3.0]}",
            "room: {size_m: [4.0, 3.0], floor_rgb: [.nan, 0, 0]}",
            "room.floor_rgb[0]",
            "nan",
        ),
        (
            "room: {size_m: [4.0, 3.0]}",
            "room: {size_m: [4.0, 3.0], partitions: [{start: [-.inf, 1], end: [2, 1]}]}",
            "room.partitions[0].start[0]",
            "-inf",
        ),
    ],
)
def test_non_finite_numbers_in_a_scene_file(tmp_path, old, new, field, shown) -> None:
    path = scene_file(tmp_path, GOOD.replace(old, new))
    line = assert_one_line_error(invoke("render", path, "--out", str(tmp_path / "o")), path, field)
    assert "finite" in line and f"got {shown}" in line


@pytest.mark.parametrize(
    ("room", "needles"),
    [
        ("{size_m: [4.0, 3.0], floor_rgb: [2.0, 0, 0]}", ("room.floor_rgb[0]", "less than")),
        ("{size_m: [4.0, 3.0], walls: [north, north]}", ("room.walls", "'north' twice")),
        (
            "{size_m: [4.0, 3.0], partitions: [{start: [2, 1], end: [2, 1]}]}",
            ("room.partitions[0]", "shorter than"),
        ),
        (
            "{size_m: [4.0, 3.0], partitions: [{start: [2, 1], end: [1e300, 1]}]}",
            ("room.partitions[0].end", "outside the room"),
        ),
    ],
)
def test_room_walls_and_colours_a_world_cannot_be_built_from(tmp_path, room, needles) -> None:
    """Refused with the file and the field, before the world is compiled (MuJoCo used to
    raise on a repeated wall name and name no file for a zero-length partition)."""
    path = scene_file(tmp_path, GOOD.replace("room: {size_m: [4.0, 3.0]}", f"room: {room}"))
    refuse_everywhere(tmp_path, path, path, *needles)


@pytest.mark.parametrize("category", ["box", "table", "chair", "drawer_unit"])
def test_an_object_too_small_to_build(tmp_path, category) -> None:
    """Within the schema's sizes but too small for its parts: MuJoCo refused to compile
    the scene ("size 0 must be positive in geom\\nElement name '', id 74"), naming neither
    the file nor the object."""
    text = GOOD.replace(
        "  - {name: box1, category: box, pose: {x: 2.5, y: 1.0}}",
        f"  - {{name: odd, category: {category}, pose: {{x: 1.5, y: 2.6}},"
        " size_m: [0.02, 0.02, 0.02]}\n  - {name: box1, category: box, pose: {x: 2.5, y: 1.0}}",
    )
    path = scene_file(tmp_path, text)
    out = earlier_outputs(tmp_path / "out", FIRST_VIEW_FILES)
    before = snapshot(out)
    outcome = invoke("render", path, "--out", str(out), "--width", "32", "--height", "24")
    assert_one_line_error(outcome, path, f"object 'odd' ({category}, size_m", "too small")
    assert snapshot(out) == before
