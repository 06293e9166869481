"""The skill vocabulary: the one owner of skill names (paper, Sec. III-D).

Planners name a `Skill` in every step, the graph constructor gives objects revealed by a
skill that skill's relation, the simulator's ground truth says which skill reveals what a
host hides, and the skill library (`curiousbot.skills`) carries each one out. All of them
derive their tables from this enum; add a member here to extend the library.
"""

from __future__ import annotations

from enum import StrEnum

from curiousbot.errors import GraphFormatError
from curiousbot.graph.relation import Relation


class Skill(StrEnum):
    """A skill of the library; the value is the name planners and files use."""

    OPEN = "open"  # a cabinet door or a drawer, by its handle
    FLIP = "flip"  # an upside-down box
    LIFT = "lift"  # a cloth
    PUSH = "push"  # a chair or a carton, sideways out of the way
    SIT = "sit"  # lower the body to look under a table (the paper's "check bottom")
    COLLECT = "collect"  # put a small object on the blanket

    @property
    def reveals(self) -> Relation | None:
        """The relation of objects that appear after this skill to the acted-on node.

        Paper, Sec. III-B: open/flip -> inside, lift/sit -> under, push -> behind;
        `collect` moves an object and reveals nothing.
        """
        return _REVEALS[self]

    @property
    def explores(self) -> bool:
        """True for skills that reveal hidden space (all but `collect`)."""
        return _REVEALS[self] is not None

    @property
    def carries(self) -> bool:
        """True for skills that carry the acted-on object somewhere else (`collect`, to
        the blanket): its next sighting may be anywhere, and it no longer lies where it
        was revealed."""
        return self is Skill.COLLECT

    @classmethod
    def parse(cls, value: str | Skill, *, where: str = "skill") -> Skill:
        """Parse a skill name (case and spaces ignored), with an error listing the valid ones."""
        if isinstance(value, Skill):
            return value
        try:
            return cls(str(value).strip().lower())
        except ValueError:
            valid = ", ".join(s.value for s in cls)
            raise GraphFormatError(f"{where}: unknown skill {value!r}; valid: {valid}") from None


_REVEALS: dict[Skill, Relation | None] = {
    Skill.OPEN: Relation.INSIDE,
    Skill.FLIP: Relation.INSIDE,
    Skill.LIFT: Relation.UNDER,
    Skill.PUSH: Relation.BEHIND,
    Skill.SIT: Relation.UNDER,
    Skill.COLLECT: None,
}

EXPLORATION_SKILLS: tuple[Skill, ...] = tuple(s for s in Skill if s.explores)
"""Skills that reveal hidden space, in library order."""
