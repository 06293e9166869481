"""Has a host been acted on enough to reveal what it hides? Read from the physics state.

For evaluation only (it reads simulator ground truth): a cabinet door swung open, a drawer
pulled out, a box turned over, a cloth no longer over what it covered, a chair or carton
pushed away, the camera lowered below a table top near what it hides and facing it. Each
check reports its measure and the threshold so a report can say by how much a skill fell
short (and a note when the measure passes but the robot sits too far or looks away).
"""

from __future__ import annotations

from dataclasses import dataclass

from pydantic import BaseModel, ConfigDict

from curiousbot.graph.skill import Skill
from curiousbot.sim.ground_truth import reveals
from curiousbot.sim.objects import object_kind
from curiousbot.sim.world import SimWorld


class RevealConfig(BaseModel):
    """Thresholds of the reveal checks."""

    model_config = ConfigDict(extra="forbid")
    door_open_rad: float = 0.8  # about 45 degrees
    drawer_open_fraction: float = 0.5  # of the slide's travel
    box_turned_cos: float = 0.3  # box up-axis . world z below this: on its side or over
    cloth_clear_m: float = 0.05  # no cloth vertex within this of the hidden footprint
    pushed_m: float = 0.3  # displacement of a chair or carton
    below_top_m: float = 0.1  # camera this far below a table top
    # ... and near the hidden objects, facing them: sitting elsewhere reveals nothing
    sit_within_m: float = 2.0  # camera to hidden object, horizontally
    sit_facing_rad: float = 0.6  # optical axis to hidden object, horizontally (HFOV/2 = 0.76)


@dataclass(frozen=True)
class HostState:
    host: str
    skill: Skill
    revealed: bool
    measure: float  # rad, m, fraction or cosine (see `unit`)
    threshold: float
    unit: str
    note: str = ""  # why it is not revealed although the measure passes


def host_states(world: SimWorld, config: RevealConfig | None = None) -> dict[str, HostState]:
    """The reveal state of every host that hides something in `world.scene`, measured by
    the host kind's own check (`ObjectKind.reveal`)."""
    config = config or RevealConfig()
    out: dict[str, HostState] = {}
    for host, reveal in reveals(world.scene).items():
        check = object_kind(world.scene.object(host.split("/")[0]).category).reveal
        assert check is not None  # reveals() only yields hosts
        state = check(world, host, reveal.hidden, config)
        revealed = state.measure >= state.threshold and not state.note
        out[host] = HostState(
            host, reveal.skill, revealed, state.measure, state.threshold, state.unit, state.note
        )
    return out
