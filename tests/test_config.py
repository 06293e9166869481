"""The root configuration: YAML round trip, validation naming the file and field, overrides,
and `build_explorer` wiring every stage from it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from curiousbot.agent import Explorer
from curiousbot.cli import app
from curiousbot.components import BUILTIN
from curiousbot.config import (
    ExplorerConfig,
    config_to_yaml,
    load_config,
    parse_config,
    with_overrides,
)
from curiousbot.errors import ConfigError, CuriousbotError
from curiousbot.factory import build_explorer
from curiousbot.planning import PlannerError
from curiousbot.robots.base import CameraIntrinsics, Frame, SE2Pose
from curiousbot.robots.sim import SIM_COMPONENTS

SIM = BUILTIN | SIM_COMPONENTS
runner = CliRunner()


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "config.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_yaml_round_trip_of_the_defaults_and_of_an_edited_file(tmp_path) -> None:
    text = config_to_yaml(ExplorerConfig(), SIM)
    assert config_to_yaml(load_config(write(tmp_path, text), SIM), SIM) == text
    edited = text.replace("headings: 5", "headings: 7").replace(
        "planner: rule", "planner: heuristic"
    )
    config = load_config(write(tmp_path, edited), SIM)
    assert (config.survey.headings, config.planning.planner) == (7, "heuristic")
    assert config_to_yaml(config, SIM) == edited


def test_a_partial_file_is_completed_with_the_defaults(tmp_path) -> None:
    config = load_config(write(tmp_path, "detector: {settings: {sim: {noise: false}}}\n"), SIM)
    assert config.detector.settings["sim"]["noise"] is False
    assert config.detector.settings["sim"]["miss_rate"] == 0.05  # filled in
    assert config.slam == ExplorerConfig().slam
    assert parse_config(None, SIM) == parse_config({}, SIM)


def test_secrets_are_never_written(tmp_path) -> None:
    config = with_overrides(ExplorerConfig(), {"planning.llm.endpoint.api_key": "sk-secret"}, SIM)
    assert config.planning.llm.endpoint.api_key is not None
    text = config_to_yaml(config, SIM)
    assert "sk-secret" not in text and "***" not in text
    assert yaml.safe_load(text)["planning"]["llm"]["endpoint"]["api_key"] is None


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("survey: {headings: 0}\n", "survey.headings: Input should be greater than or equal to 1"),
        ("planning: {rule: {max_failures: 3}}\n", "planning.rule.max_failures: unknown field"),
        ("slam: {estimator: orbslam}\n", "slam.estimator: Input should be 'odometry'"),
        ("detector: {name: yolo}\n", "detector.name: unknown detector 'yolo'; valid: ultralytics"),
        ("detector: {settings: {yolo: {}}}\n", "detector.settings.yolo: unknown detector"),
        (
            "detector: {settings: {sim: {miss_rate: 2}}}\n",
            "detector.settings.sim.miss_rate: Input should be less than or equal to 1, got 2",
        ),
        ("- a list\n", "expected a mapping at the top level, got list"),
        ("survey: [1\n", "not valid YAML (line 2, column 1"),
    ],
)
def test_bad_files_name_the_file_and_the_field(tmp_path, text, message) -> None:
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as caught:
        load_config(path, SIM)
    error = str(caught.value)
    assert error.startswith(f"{path}: ") and message in error and "\n" not in error


def assert_file_error(tmp_path: Path, text: str, message: str) -> None:
    """A file holding `text` is a one-line ConfigError starting with its path, with `message`."""
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as caught:
        load_config(path, SIM)
    error = str(caught.value)
    assert error.startswith(f"{path}: ") and message in error and "\n" not in error


def test_a_missing_file_is_a_config_error(tmp_path) -> None:
    with pytest.raises(ConfigError, match="file not found"):
        load_config(tmp_path / "none.yaml", SIM)


def test_overrides_set_fields_and_name_bad_ones() -> None:
    overrides = {"slam.estimator": "odometry", "survey.headings": 3, "planning.planner": None}
    config = with_overrides(ExplorerConfig(), overrides, SIM)
    assert (config.slam.estimator, config.survey.headings) == ("odometry", 3)
    assert config.planning.planner == "rule"  # None leaves the field as it is
    with pytest.raises(PlannerError, match=r"unknown planner 'foo'; valid: rule, llm"):
        with_overrides(ExplorerConfig(), {"planning.planner": "foo"}, SIM)
    with pytest.raises(ConfigError, match=r"^survey.heading: unknown field"):
        with_overrides(ExplorerConfig(), {"survey.heading": 3}, SIM)


class StillRobot:
    """A robot that stands still and sees a blank wall 2 m away (enough to perceive)."""

    K = CameraIntrinsics.from_fov(16, 12, np.deg2rad(80.0))

    def __init__(self) -> None:
        self.odom_T_camera = np.eye(4)
        self.odom_T_camera[:3, 3] = [1.0, 2.0, 0.5]

    def observe(self, camera: str = "front") -> Frame:
        return Frame(
            rgb=np.zeros((12, 16, 3), np.uint8),
            depth_m=np.full((12, 16), 2.0, np.float32),
            intrinsics=self.K,
            t=0.0,
            world_T_camera_odom=self.odom_T_camera,
        )

    def odometry(self) -> SE2Pose:
        return SE2Pose(1.0, 2.0, 0.0)


def test_build_explorer_wires_every_stage_from_the_config() -> None:
    config = with_overrides(
        ExplorerConfig(),
        {
            "planning.planner": "heuristic",
            "slam.estimator": "odometry",
            "detector.settings.sim.noise": False,
            "voxel_map.voxel_size_m": 0.05,
            "constructor.new_node_iou": 0.3,
            "survey.headings": 2,
        },
        SIM,
    )
    explorer = build_explorer(StillRobot(), config, components=SIM)  # type: ignore[arg-type]
    assert isinstance(explorer, Explorer)
    assert explorer.planner.name == "heuristic"
    assert explorer.pose_estimator.name == "odometry"
    assert explorer.detector.config.noise is False  # type: ignore[attr-defined]
    assert explorer.constructor.config.new_node_iou == 0.3
    assert explorer.constructor.space_map.config.voxel_size_m == 0.05  # type: ignore[union-attr]
    assert explorer.survey_config.headings == 2


def test_build_explorer_needs_the_backend_that_supplies_the_detector() -> None:
    with pytest.raises(
        ConfigError, match=r"unknown detector 'sim'; valid: ultralytics.*adds 'sim'"
    ):
        build_explorer(StillRobot(), ExplorerConfig())  # type: ignore[arg-type]


class ShiftedOdometry:
    """A pose estimator whose world is the odometry frame shifted by `world_T_odom`."""

    name = "shifted"

    def __init__(self, world_T_odom: np.ndarray) -> None:
        self.world_T_odom = world_T_odom

    def estimate(self, frame: Frame) -> np.ndarray:
        return self.world_T_odom @ frame.world_T_camera_odom

    def reset(self) -> None:
        pass


class Blind:
    """A detector that sees nothing."""

    def detect(self, rgb: np.ndarray, frame: Frame | None = None) -> list:
        return []


def test_world_T_odom_is_the_latest_slam_correction() -> None:
    config = with_overrides(ExplorerConfig(), {"slam.estimator": "odometry"}, SIM)
    explorer = build_explorer(StillRobot(), config, components=SIM)  # type: ignore[arg-type]
    np.testing.assert_array_equal(explorer.world_T_odom(), np.eye(4))  # before any frame
    shift = np.eye(4)
    shift[:3, 3] = [0.3, -0.1, 0.0]
    explorer.pose_estimator, explorer.detector = ShiftedOdometry(shift), Blind()
    explorer.perceive()
    np.testing.assert_allclose(explorer.world_T_odom(), shift, atol=1e-12)


def test_config_command_prints_the_complete_defaults(tmp_path) -> None:
    result = runner.invoke(app, ["config"])
    assert result.exit_code == 0, result.output
    assert result.output == config_to_yaml(ExplorerConfig(), SIM)
    path = write(tmp_path, result.output)
    assert load_config(path, SIM) == parse_config({}, SIM)


@pytest.mark.parametrize(
    "command", [["config"], ["survey", "household", "--out"], ["perceive", "household", "--out"]]
)
def test_a_bad_config_file_exits_2_with_one_line_naming_file_and_field(tmp_path, command) -> None:
    path = write(tmp_path, "survey:\n  headings: 0\n")
    out = [str(tmp_path / "out")] if command[-1] == "--out" else []
    result = runner.invoke(app, [*command, *out, "--config", str(path)])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.output
    assert str(path) in lines[0] and "survey.headings" in lines[0]
    assert not (tmp_path / "out").exists()


def test_config_errors_are_curiousbot_errors() -> None:
    assert issubclass(ConfigError, CuriousbotError)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("survey: {headings: 5, headings: 6}\n", "duplicate key 'headings' (first on line 1)"),
        ("survey:\n  headings: 5\nsurvey:\n  headings: 6\n", "line 3, column 1"),
        ("survey: " + "[" * 5000 + "]" * 5000 + "\n", "nested too deeply: more than 100"),
        ("- " * 3000 + "x\n", "not valid YAML for a configuration (nested too deeply)"),
        ("survey: {a: " * 3000 + "1" + "}" * 3000 + "\n", "nested too deeply"),
        (
            "survey:\n  headings: 1" + "0" * 5000 + "\n",
            "not valid YAML (line 2, column 13: cannot read the value: Exceeds the limit (4300",
        ),
        (
            "survey: {when: 2001-02-30}\n",
            "not valid YAML (line 1, column 16: cannot read the value: day is out of range",
        ),
    ],
)
def test_yaml_the_scene_loader_refuses_is_refused_here_too(tmp_path, text, message) -> None:
    """Duplicate keys (YAML keeps the last silently), nesting deep enough to be slow or to
    reach the recursion limit and values Python cannot hold (a ValueError traceback before):
    a ConfigError naming the file, and the place where there is one, as for scene files."""
    assert_file_error(tmp_path, text, message)


def test_a_config_folder_or_non_utf8_file_names_the_file(tmp_path) -> None:
    with pytest.raises(ConfigError, match=r"is a folder, not a configuration file"):
        load_config(tmp_path, SIM)
    path = tmp_path / "latin1.yaml"
    path.write_bytes(b"survey: {headings: 5} # \xff\n")
    with pytest.raises(ConfigError, match=r"latin1.yaml: not UTF-8 text"):
        load_config(path, SIM)


def test_an_unknown_mujoco_gl_is_one_line_for_the_config_command_too(tmp_path) -> None:
    """`config` lists the simulator's detector settings, so it imports the sim backend,
    which checks MUJOCO_GL: the check's error must be the usual one line, exit 2."""
    from hostile_helpers import assert_one_line_error, run

    assert_one_line_error(run("config", env={"MUJOCO_GL": "bogus"}), "MUJOCO_GL='bogus'")
    path = write(tmp_path, "survey: {headings: 3}\n")
    outcome = run("config", "--config", str(path), env={"MUJOCO_GL": "bogus"})
    assert_one_line_error(outcome, "MUJOCO_GL='bogus'")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("voxel_map: {workspace_min_m: [5, 5, 5]}\n", "voxel_map: workspace box must have max"),
        ("voxel_map: {workspace_max_m: [1.0e+300, 1, 1]}\n", "voxel_map: grid of 5e+301 x"),
        ("voxel_map: {voxel_size_m: 1.0e-6}\n", "voxel_map: grid of 3e+06 x 4e+06 x 2e+06"),
        ("voxel_map: {room_min_m: [2, 2, 2], room_max_m: [1, 1, 1]}\n", "voxel_map: room box"),
        (
            "planning: {rule: {extra_affordances: {sofa: sleep}}}\n",
            "planning.rule: affordance 'sofa' -> 'sleep': unknown skill; valid: open",
        ),
        (
            "planning: {llm: {rules: {extra_synonyms: {ottoman: pouf}}}}\n",
            "planning.llm.rules: synonym 'ottoman' -> 'pouf'",
        ),
        ("planning: {vlm: {examples: 9}}\n", "planning.vlm.examples: 9 is out of range; valid: 0"),
    ],
)
def test_what_a_stage_refuses_when_built_is_found_when_the_file_is_read(
    tmp_path, text, message
) -> None:
    """`curiousbot config --config FILE` checks FILE: values the pydantic models accept but
    the voxel map or a planner refuse when built are errors naming the file and the field,
    not a message without either once the world is built (or a numpy traceback)."""
    assert_file_error(tmp_path, text, message)


def test_a_config_file_larger_than_the_yaml_limit_is_refused_unread(tmp_path, monkeypatch) -> None:
    """YAML files are read up to a limit (a path like /dev/zero would otherwise be read
    until memory runs out): beyond it, one line naming the file."""
    import curiousbot.inputs

    monkeypatch.setattr(curiousbot.inputs, "MAX_YAML_BYTES", 64)
    assert_file_error(tmp_path, "survey: {headings: 5}\n" + "#" * 100, "larger than 64 bytes")
    assert load_config(write(tmp_path, "survey: {headings: 5}\n"), SIM).survey.headings == 5
    if Path("/dev/zero").exists():  # endless: read up to the limit only
        with pytest.raises(ConfigError, match=r"^/dev/zero: larger than 64 bytes"):
            load_config("/dev/zero", SIM)
