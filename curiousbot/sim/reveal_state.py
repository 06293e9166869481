"""Has a host been acted on enough to reveal what it hides? Read from the physics state.

For evaluation only (it reads simulator ground truth): a cabinet door swung open, a drawer
pulled out, a box turned over, a cloth no longer over what it covered, a chair or carton
pushed away, the camera lowered below a table top near what it hides and facing it. Each
check reports its measure and the threshold so a report can say by how much a skill fell
short (and a note when the measure passes but the robot sits too far or looks away).
`RevealTracker` samples these states over a run (at every frame the sim robot takes), so
that a reveal which does not last (sitting) still counts.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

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


@dataclass(frozen=True)
class HostRecord:
    """What a `RevealTracker` knows of one host over a run.

    `revealed` holds once the host was revealed at some sampled moment (a frame taken, or
    an explicit update after a skill); `first_revealed_s` is the simulated time of the
    first such moment, `best_measure` the largest measure sampled, `last` the latest state.
    """

    host: str
    skill: str
    revealed: bool
    first_revealed_s: float | None
    best_measure: float
    samples: int
    last: HostState

    def to_dict(self) -> dict[str, Any]:
        return {
            "host": self.host,
            "skill": self.skill,
            "revealed": self.revealed,
            "first_revealed_s": self.first_revealed_s,
            "best_measure": self.best_measure,
            "samples": self.samples,
            "last": asdict(self.last),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> HostRecord:
        first = data["first_revealed_s"]
        return cls(
            str(data["host"]),
            str(data["skill"]),
            bool(data["revealed"]),
            None if first is None else float(first),
            float(data["best_measure"]),
            int(data["samples"]),
            HostState(**data["last"]),
        )


class RevealTracker:
    """Records, over a run, which hosts were revealed at any moment a frame was taken.

    A sit reveals only while the robot sits, so sampling the end state is not enough: the
    sim robot calls `update` on every `observe()` (before it renders; the physics state
    is the one the frame shows), and evaluation calls it after each skill.
    """

    def __init__(self, world: SimWorld, config: RevealConfig | None = None) -> None:
        self.world = world
        self.config = config or RevealConfig()
        self.records: dict[str, HostRecord] = {}

    def update(self) -> dict[str, HostState]:
        """Sample the reveal state of every host now; returns it."""
        now = float(self.world.data.time)
        states = host_states(self.world, self.config)
        for host, state in states.items():
            old = self.records.get(host)
            revealed = state.revealed or (old is not None and old.revealed)
            first = old.first_revealed_s if old is not None else None
            if state.revealed and first is None:
                first = now
            best = state.measure if old is None else max(old.best_measure, state.measure)
            samples = 1 if old is None else old.samples + 1
            self.records[host] = HostRecord(
                host, state.skill, revealed, first, best, samples, state
            )
        return states

    @property
    def revealed_hosts(self) -> set[str]:
        return {host for host, record in self.records.items() if record.revealed}

    def all_revealed(self) -> bool:
        """Every host that hides something has been revealed at a sampled moment."""
        hosts = set(reveals(self.world.scene))
        return hosts <= self.revealed_hosts

    def state_dict(self) -> dict[str, Any]:
        """The records, JSON-compatible (for checkpoints)."""
        return {"records": [r.to_dict() for r in self.records.values()]}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.records = {r["host"]: HostRecord.from_dict(r) for r in state["records"]}
