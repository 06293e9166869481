"""Pick a headless OpenGL backend for MuJoCo before `mujoco` is imported.

MuJoCo reads `MUJOCO_GL` once, when it is first imported, so the choice must be made
before any `import mujoco`. `curiousbot.sim` calls `configure_gl()` on import. We probe the
shared libraries with ctypes (cheap) rather than by opening a context in a subprocess.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import glob
import logging
import os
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


def missing_backend_error(tried: str = "") -> MissingDependencyError:
    """The error raised when no headless OpenGL backend works; it names what is missing."""
    missing = {backend: missing_packages(backend) for backend in BACKENDS}
    found = "; ".join(
        f"{backend}: missing {' '.join(pkgs)}" if pkgs else f"{backend}: libraries present"
        for backend, pkgs in missing.items()
    )
    hint = (
        f"{found}. Install the apt packages for EGL ({APT_PACKAGES['egl']}) or, as a"
        f" fallback, OSMesa ({APT_PACKAGES['osmesa']}) and set MUJOCO_GL=egl or"
        " MUJOCO_GL=osmesa"
    )
    if tried:
        hint = f"{tried}; {hint}"
    return MissingDependencyError("headless OpenGL rendering for MuJoCo", hint)


def configure_gl() -> str:
    """Set `MUJOCO_GL` (EGL first, then OSMesa) unless the user set it; return the choice.

    Does nothing to the environment once `mujoco` has been imported (too late to switch).
    """
    chosen = os.environ.get("MUJOCO_GL", "").strip().lower()
    if chosen:
        return chosen
    if "mujoco" in sys.modules:
        log.debug("mujoco already imported; leaving MUJOCO_GL unset")
        return ""
    for backend in BACKENDS:
        if backend_available(backend):
            os.environ["MUJOCO_GL"] = backend
            os.environ.setdefault("PYOPENGL_PLATFORM", backend)
            log.info("rendering through %s", backend)
            return backend
    log.warning("no headless OpenGL backend found; rendering will fail")
    return ""
