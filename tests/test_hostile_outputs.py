"""Outputs (issue 11): `--out` checked before the work starts, files written atomically,
modes kept; through render, demo, survey and perceive."""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import pytest
from hostile_helpers import (
    assert_one_line_error,
    earlier_outputs,
    invoke,
    snapshot,
    unwritable_folder,
)

from curiousbot.errors import OutputError
from curiousbot.eval.survey import survey_files
from curiousbot.outputs import atomic_open, check_output_dir, make_dir, write_text
from curiousbot.sim.snapshot import FIRST_VIEW_FILES

DEMO_FILES = ("gt.json", "graph.json", "graph.txt", "metrics.json")
COMMANDS = {
    "render": (["render", "cabinet_corner"], FIRST_VIEW_FILES),
    "demo": (["demo"], DEMO_FILES),
    "survey": (["survey", "cabinet_corner"], tuple(survey_files(5))),
    "perceive": (["perceive", "cabinet_corner"], ("graph.json", "graph.txt")),
}


def mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


@pytest.mark.parametrize("command", COMMANDS)
def test_out_naming_an_existing_file(tmp_path, command) -> None:
    args, _ = COMMANDS[command]
    target = tmp_path / "results.txt"
    target.write_text("an earlier result\n")
    before = snapshot(tmp_path)
    outcome = invoke(*args, "--out", str(target))
    assert_one_line_error(outcome, f"--out {target}", "is a file, not a folder")
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("command", COMMANDS)
def test_out_in_a_folder_that_cannot_be_written(tmp_path, command) -> None:
    args, _ = COMMANDS[command]
    locked = unwritable_folder(tmp_path)
    for out in (locked, locked / "new"):
        outcome = invoke(*args, "--out", str(out))
        line = assert_one_line_error(outcome, f"--out {out}")
        assert "cannot write in this folder" in line or "cannot create the folder" in line
    assert not (locked / "new").exists()


@pytest.mark.parametrize("command", COMMANDS)
def test_out_where_an_output_name_is_a_folder(tmp_path, command) -> None:
    args, names = COMMANDS[command]
    out = earlier_outputs(tmp_path / "out", names[:-1])
    (out / names[-1]).mkdir()  # the last output's name is taken by a folder
    before = snapshot(out)
    outcome = invoke(*args, "--out", str(out))
    assert_one_line_error(outcome, f"--out {out}", f"{out / names[-1]} is a folder, not a file")
    assert snapshot(out) == before  # nothing written: the check came first


def test_a_path_under_a_file_is_no_folder(tmp_path) -> None:
    (tmp_path / "file").write_text("x")
    outcome = invoke("demo", "--out", str(tmp_path / "file" / "sub"))
    assert_one_line_error(outcome, "--out", "part of the path is a file")


def test_demo_files_are_0644_and_an_existing_file_keeps_its_mode(tmp_path) -> None:
    old_umask = os.umask(0o022)
    try:
        assert invoke("demo", "--out", str(tmp_path)).exit_code == 0
        assert {name: mode(tmp_path / name) for name in DEMO_FILES} == dict.fromkeys(
            DEMO_FILES, 0o644
        )
        (tmp_path / "graph.json").chmod(0o600)
        (tmp_path / "graph.txt").chmod(0o664)
        assert invoke("demo", "--out", str(tmp_path)).exit_code == 0
    finally:
        os.umask(old_umask)
    assert mode(tmp_path / "graph.json") == 0o600 and mode(tmp_path / "graph.txt") == 0o664
    assert json.loads((tmp_path / "metrics.json").read_text())["ged"] == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(DEMO_FILES)  # no temp files


@pytest.mark.sim
def test_render_writes_every_file_0644_and_leaves_no_temporary_file(tmp_path) -> None:
    outcome = invoke("render", "cabinet_corner", "--out", str(tmp_path), "--width", "32",
                     "--height", "24")  # fmt: skip
    assert outcome.exit_code == 0, outcome.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(FIRST_VIEW_FILES)
    assert {mode(tmp_path / name) for name in FIRST_VIEW_FILES} == {0o644}
    assert outcome.stdout.split() == [str(tmp_path / name) for name in FIRST_VIEW_FILES]


# -- the atomic writer itself --------------------------------------------------------------


def test_a_write_that_fails_half_way_leaves_the_old_file(tmp_path) -> None:
    target = tmp_path / "graph.txt"
    target.write_text("the old graph\n")
    target.chmod(0o640)
    with pytest.raises(RuntimeError), atomic_open(target) as handle:
        handle.write("half of a new gr")
        raise RuntimeError("the work failed")
    assert target.read_text() == "the old graph\n" and mode(target) == 0o640
    assert [p.name for p in tmp_path.iterdir()] == ["graph.txt"]


def test_binary_writers_get_a_handle_and_new_files_follow_the_umask(tmp_path) -> None:
    import numpy as np

    with atomic_open(tmp_path / "a.npy", "wb") as handle:
        np.save(handle, np.arange(3))
    assert np.load(tmp_path / "a.npy").tolist() == [0, 1, 2]
    assert mode(tmp_path / "a.npy") == 0o644 & ~_current_umask()


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_writing_over_a_folder_is_an_output_error(tmp_path) -> None:
    (tmp_path / "graph.json").mkdir()
    with pytest.raises(OutputError, match=r"graph.json: is a folder, not a file"):
        write_text(tmp_path / "graph.json", "{}")
    assert [p.name for p in tmp_path.iterdir()] == ["graph.json"]


def test_writing_into_a_missing_folder_is_an_output_error(tmp_path) -> None:
    with pytest.raises(OutputError, match=r"missing/x.txt: cannot write \(No such file"):
        write_text(tmp_path / "missing" / "x.txt", "x")


def test_the_folder_check_creates_the_folder_and_touches_nothing_else(tmp_path) -> None:
    out = earlier_outputs(tmp_path / "a" / "b", ["graph.json"])
    before = snapshot(out)
    assert check_output_dir(out, ["graph.json", "graph.txt"]) == out
    assert snapshot(out) == before
    assert check_output_dir(tmp_path / "new" / "dir").is_dir()


def test_a_too_long_output_name_is_an_output_error(tmp_path) -> None:
    with pytest.raises(OutputError, match="--out"):
        check_output_dir(tmp_path / ("x" * 300), option="--out")


# -- review of issue 11: a failure after the work has begun --------------------------------


@pytest.mark.sim
def test_survey_failing_after_its_look_around_leaves_every_earlier_output(
    tmp_path, monkeypatch
) -> None:
    """The views used to be written while the robot turned: a failure afterwards (here the
    planner) left this run's views beside the previous run's graph and metrics."""
    from curiousbot.agent import Explorer
    from curiousbot.errors import PlannerReplyError

    def failing_plan(self: Explorer, task: str = "explore") -> object:
        raise PlannerReplyError("the planner failed")

    monkeypatch.setattr(Explorer, "plan", failing_plan)
    out = earlier_outputs(tmp_path / "out", survey_files(1))
    before = snapshot(out)
    args = ["survey", "cabinet_corner", "--headings", "1", "--slam", "odometry"]
    assert_one_line_error(invoke(*args, "--out", str(out)), "the planner failed")
    assert snapshot(out) == before


@pytest.mark.sim
def test_render_failing_on_its_second_view_leaves_every_earlier_output(
    tmp_path, monkeypatch
) -> None:
    from curiousbot.errors import SceneError
    from curiousbot.sim.world import SimWorld

    render = SimWorld.render
    calls = []

    def second_fails(self: SimWorld, *args: object, **kwargs: object) -> object:
        calls.append(args)
        if len(calls) == 2:
            raise SceneError("the overview camera failed")
        return render(self, *args, **kwargs)

    monkeypatch.setattr(SimWorld, "render", second_fails)
    out = earlier_outputs(tmp_path / "out", FIRST_VIEW_FILES)
    before = snapshot(out)
    outcome = invoke("render", "cabinet_corner", "--out", str(out), "--width", "32",
                     "--height", "24")  # fmt: skip
    assert_one_line_error(outcome, "the overview camera failed")
    assert snapshot(out) == before


def test_a_folder_that_cannot_be_made_is_an_output_error_naming_it(tmp_path) -> None:
    blocker = tmp_path / "checkpoint"
    blocker.write_text("a file where the folder goes")
    with pytest.raises(OutputError, match=r"checkpoint/keyframes: cannot create the folder"):
        make_dir(blocker / "keyframes")
    assert make_dir(tmp_path / "a" / "b").is_dir()
    assert make_dir(tmp_path / "a" / "b").is_dir()  # already there: fine
