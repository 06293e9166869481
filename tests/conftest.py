"""Shared test set-up: pick a working headless GL backend before anything imports MuJoCo.

`configure_gl` keeps a `MUJOCO_GL` the user set; otherwise it probes EGL, then OSMesa.
"""

from curiousbot.sim.gl import configure_gl

configure_gl()
