"""Pick a headless OpenGL backend for MuJoCo before `mujoco` is imported.

MuJoCo reads `MUJOCO_GL` once, when it is first imported, so the choice must be made
before any `import mujoco`. `curiousbot.sim` calls `configure_gl()` on import. Libraries
that load do not prove that a context can be made (a broken or missing Mesa driver fails
only then), so each backend whose libraries load is probed by rendering one tiny frame in
a subprocess (once per process: the result is cached, and the choice is exported in
`MUJOCO_GL` so child processes skip the probe; its cost is in docs/scenes.md). EGL is
tried first, then OSMesa.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import glob
import logging
import os
import subprocess
import sys

from curiousbot.errors import MissingDependencyError

log = logging.getLogger(__name__)

BACKENDS = ("egl", "osmesa")
# The apt packages each backend needs (Debian/Ubuntu names).
APT_PACKAGES = {
    "egl": "libegl1 libegl-mesa0 libgl1-mesa-dri libopengl0",
    "osmesa": "libosmesa6",
}
_DRI_GLOBS = (
    "/usr/lib/*/dri/swrast_dri.so",
    "/usr/lib/dri/swrast_dri.so",
    "/usr/lib/*/libgallium*.so",
)
PROBE_TIMEOUT_S = 60.0
# Render one 8x8 frame of a one-geom model: the cheapest proof that a context works.
_PROBE_CODE = """
import mujoco
model = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='1'/></worldbody></mujoco>")
renderer = mujoco.Renderer(model, 8, 8)
renderer.render()
renderer.close()
"""
_probe_failures: dict[str, str] = {}  # backend -> why its probe failed (this process)
_probe_ok: set[str] = set()


def _can_load(*names: str) -> bool:
    for name in names:
        path = ctypes.util.find_library(name) or f"lib{name}.so"
        try:
            ctypes.CDLL(path)
        except OSError:
            continue
        return True
    return False


def missing_packages(backend: str) -> list[str]:
    """The apt packages `backend` needs whose libraries do not load here (empty: usable)."""
    if backend == "egl":
        checks = [
            ("libegl1", _can_load("EGL")),
            ("libegl-mesa0", _can_load("EGL_mesa")),
            ("libgl1-mesa-dri", any(glob.glob(pattern) for pattern in _DRI_GLOBS)),
            ("libopengl0", _can_load("OpenGL", "GL")),
        ]
    elif backend == "osmesa":
        checks = [("libosmesa6", _can_load("OSMesa"))]
    else:
        raise ValueError(f"unknown GL backend {backend!r}; valid: {', '.join(BACKENDS)}")
    return [package for package, ok in checks if not ok]


def backend_available(backend: str) -> bool:
    """Whether the shared libraries `backend` needs can be loaded on this machine."""
    return not missing_packages(backend)


def probe_backend(backend: str) -> str:
    """Render a tiny frame through `backend` in a subprocess; '' if it works, else why not.

    Cached per process. Checks the libraries first (no subprocess when they are missing).
    """
    if backend in _probe_ok:
        return ""
    if backend in _probe_failures:
        return _probe_failures[backend]
    missing = missing_packages(backend)
    if missing:
        reason = f"missing {' '.join(missing)}"
    else:
        env = {**os.environ, "MUJOCO_GL": backend, "PYOPENGL_PLATFORM": backend}
        try:
            done = subprocess.run(
                [sys.executable, "-c", _PROBE_CODE],
                env=env,
                capture_output=True,
                text=True,
                timeout=PROBE_TIMEOUT_S,
                check=False,
            )
        except subprocess.TimeoutExpired:
            reason = f"creating a context timed out after {PROBE_TIMEOUT_S:.0f} s"
        else:
            if done.returncode == 0:
                _probe_ok.add(backend)
                return ""
            lines = [line.strip() for line in done.stderr.splitlines() if line.strip()]
            last = lines[-1] if lines else f"exit code {done.returncode}"
            reason = f"libraries present but creating a context failed ({last})"
    _probe_failures[backend] = reason
    return reason


def missing_backend_error(tried: str = "") -> MissingDependencyError:
    """The error raised when rendering cannot start; it says, per backend, what is missing,
    why its probe failed, or that it works (probing now where this process has not)."""
    states = []
    for backend in BACKENDS:
        reason = probe_backend(backend)
        states.append(f"{backend}: {reason}" if reason else f"{backend}: works here")
    hint = (
        f"{'; '.join(states)}. Install the apt packages for EGL ({APT_PACKAGES['egl']}) or, as"
        f" a fallback, OSMesa ({APT_PACKAGES['osmesa']}), then set MUJOCO_GL (MUJOCO_GL=egl"
        " or MUJOCO_GL=osmesa) to one that works, or leave it unset to pick one; check"
        " LIBGL_DRIVERS_PATH if it is set"
    )
    if tried:
        hint = f"{tried}; {hint}"
    return MissingDependencyError("headless OpenGL rendering for MuJoCo", hint)


MUJOCO_GL_VALUES = ("egl", "osmesa", "glfw", "glx", "disable", "disabled", "off", "false", "0")
"""The `MUJOCO_GL` values MuJoCo accepts on Linux (its `enable`/`on`/`true`/`1` mean glfw)."""


def check_mujoco_gl() -> None:
    """Raise `MissingDependencyError` when `MUJOCO_GL` names no backend MuJoCo knows.

    MuJoCo reads it on import and raises a bare `RuntimeError` for an unknown value, even
    in a command that renders nothing; commands call this first to say so in one line.
    """
    value = os.environ.get("MUJOCO_GL")
    if value is None:
        return
    chosen = value.strip().lower()
    if chosen in ("", "enable", "enabled", "on", "true", "1") or chosen in MUJOCO_GL_VALUES:
        return
    raise MissingDependencyError(
        "headless OpenGL rendering for MuJoCo",
        f"MUJOCO_GL={value!r} is not a backend MuJoCo knows; valid: egl, osmesa, glfw, glx,"
        " disable (or unset it: curiousbot then picks EGL or OSMesa)",
    )


def configure_gl() -> str:
    """Set `MUJOCO_GL` to the first backend that renders (EGL, then OSMesa) unless the user
    set it; return the choice ('' if none works; rendering will then raise the error).

    Does nothing to the environment once `mujoco` has been imported (too late to switch).
    """
    chosen = os.environ.get("MUJOCO_GL", "").strip().lower()
    if chosen:
        return chosen
    if "mujoco" in sys.modules:
        log.debug("mujoco already imported; leaving MUJOCO_GL unset")
        return ""
    for backend in BACKENDS:
        reason = probe_backend(backend)
        if not reason:
            os.environ["MUJOCO_GL"] = backend
            os.environ.setdefault("PYOPENGL_PLATFORM", backend)
            log.info("rendering through %s", backend)
            return backend
        log.info("GL backend %s does not work: %s", backend, reason)
    log.warning("no headless OpenGL backend works: %s", missing_backend_error())
    return ""
