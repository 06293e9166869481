"""Headless GL backend selection: EGL first, then OSMesa, each probed by rendering a frame,
and an error that says per backend what is missing or why it failed."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from curiousbot.errors import MissingDependencyError
from curiousbot.sim import gl


@pytest.fixture
def fresh_probes(monkeypatch):
    """Forget this process's cached probe results for the duration of a test."""
    monkeypatch.setattr(gl, "_probe_ok", set())
    monkeypatch.setattr(gl, "_probe_failures", {})


def test_error_names_the_apt_packages_of_both_backends(fresh_probes):
    error = gl.missing_backend_error("creating a renderer failed")
    assert isinstance(error, MissingDependencyError)
    for package in ("libegl1", "libgl1-mesa-dri", "libosmesa6", "MUJOCO_GL=egl"):
        assert package in str(error)
    assert "creating a renderer failed" in str(error)


def test_missing_packages_are_named_per_backend(monkeypatch, fresh_probes):
    monkeypatch.setattr(gl, "_can_load", lambda *names: "OSMesa" not in names)
    assert gl.missing_packages("osmesa") == ["libosmesa6"]
    assert not gl.backend_available("osmesa")
    assert "osmesa: missing libosmesa6" in str(gl.missing_backend_error())
    monkeypatch.setattr(gl, "_can_load", lambda *names: "EGL" not in names)
    assert gl.missing_packages("egl") == ["libegl1"]


def test_a_failed_context_is_named_with_its_reason_and_probes_are_cached(monkeypatch, fresh_probes):
    monkeypatch.setattr(gl, "_can_load", lambda *names: True)
    monkeypatch.setattr(gl.glob, "glob", lambda pattern: [pattern])
    calls = []

    def fake_run(command, env, **kwargs):
        calls.append(env["MUJOCO_GL"])
        failed = env["MUJOCO_GL"] == "egl"
        stderr = "Traceback ...\nImportError: Cannot initialize a EGL device display\n"
        return subprocess.CompletedProcess(command, int(failed), "", stderr if failed else "")

    monkeypatch.setattr(gl.subprocess, "run", fake_run)
    message = str(gl.missing_backend_error("creating a 64x48 renderer with MUJOCO_GL=egl"))
    assert (
        "egl: libraries present but creating a context failed (ImportError: Cannot initialize"
        " a EGL device display)" in message
    )
    assert "osmesa: works here" in message
    assert gl.probe_backend("egl").startswith("libraries present but creating a context")
    assert gl.probe_backend("osmesa") == ""
    assert calls == ["egl", "osmesa"]  # one subprocess per backend, then the cache answers


@pytest.mark.sim
def test_a_broken_egl_driver_falls_back_to_osmesa_and_renders():
    if not gl.backend_available("osmesa"):
        pytest.skip("OSMesa is not installed")
    code = (
        "from curiousbot.sim.gl import configure_gl, probe_backend\n"
        "print(configure_gl())\n"
        "print(probe_backend('egl'))\n"
        "from curiousbot.sim import load_scene\n"
        "from curiousbot.sim.world import SimWorld, WorldConfig\n"
        "world = SimWorld.from_scene(load_scene('cabinet_corner'), WorldConfig(settle_s=0.0))\n"
        "print(int((world.render(width=32, height=24).depth_m > 0).sum()))\n"
        "world.close()\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    env["LIBGL_DRIVERS_PATH"] = "/nonexistent"  # EGL loads, but finds no Mesa driver
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    chosen, egl_reason, depth_pixels = done.stdout.strip().splitlines()[:3]
    assert chosen == "osmesa"
    assert egl_reason.startswith("libraries present but creating a context failed")
    assert int(depth_pixels) > 0


def test_backend_probe_answers_for_known_backends_and_rejects_others():
    assert isinstance(gl.backend_available("egl"), bool)
    assert isinstance(gl.backend_available("osmesa"), bool)
    with pytest.raises(ValueError, match="valid: egl, osmesa"):
        gl.backend_available("glx2")


def test_a_preset_mujoco_gl_is_respected(monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "OSMesa")
    assert gl.configure_gl() == "osmesa"


def test_too_late_to_choose_once_mujoco_is_imported(monkeypatch):
    import mujoco  # noqa: F401  (the point: mujoco is already imported)

    monkeypatch.delenv("MUJOCO_GL", raising=False)
    assert gl.configure_gl() == ""
    assert "MUJOCO_GL" not in os.environ
