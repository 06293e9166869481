"""Headless GL backend selection: EGL first, then OSMesa, and a clear error otherwise."""

from __future__ import annotations

import pytest

from curiousbot.errors import MissingDependencyError
from curiousbot.sim import gl


def test_error_names_the_apt_packages_of_both_backends():
    error = gl.missing_backend_error("creating a renderer failed")
    assert isinstance(error, MissingDependencyError)
    for package in ("libegl1", "libgl1-mesa-dri", "libosmesa6", "MUJOCO_GL=egl"):
        assert package in str(error)
    assert "creating a renderer failed" in str(error)


def test_missing_packages_are_named_per_backend(monkeypatch):
    monkeypatch.setattr(gl, "_can_load", lambda *names: "OSMesa" not in names)
    assert gl.missing_packages("osmesa") == ["libosmesa6"]
    assert not gl.backend_available("osmesa")
    assert "osmesa: missing libosmesa6" in str(gl.missing_backend_error())
    monkeypatch.setattr(gl, "_can_load", lambda *names: "EGL" not in names)
    assert gl.missing_packages("egl") == ["libegl1"]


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
    import os

    assert "MUJOCO_GL" not in os.environ
