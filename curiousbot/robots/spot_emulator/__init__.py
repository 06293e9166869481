"""A Spot emulator that the stock `bosdyn-client` can drive, backed by the MuJoCo sim robot.

`SpotEmulator(EmulatorConfig(...), ca_file)` serves Spot's robot id, auth, directory,
time sync, E-stop, lease, power, robot state, robot command and image services over TLS
on 127.0.0.1, on the servicer classes `bosdyn-api` ships. `curiousbot spot-emulator`
runs it from the command line. See docs/spot.md.

Modules: `config` (settings), `certificates` (the CA made at start), `sim_worker` (the
simulator thread), `robot` (power, E-stop, lease and command state), `commands` (Spot
commands on the sim robot, and their feedback), one module per service (`auth`,
`identity`, `estop`, `lease`, `power`, `state`, `command_service`, `images`), `server`.
"""

from curiousbot.sim.gl import configure_gl

configure_gl()  # the headless GL backend, before anything imports mujoco

from curiousbot.robots.spot_emulator.config import EmulatorConfig  # noqa: E402
from curiousbot.robots.spot_emulator.server import SpotEmulator, serve  # noqa: E402

__all__ = ["EmulatorConfig", "SpotEmulator", "serve"]
