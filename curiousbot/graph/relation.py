"""Relations between object nodes (edges point parent -> child)."""

from __future__ import annotations

from enum import StrEnum

from curiousbot.errors import GraphFormatError
from curiousbot.graph.safe_text import shown


class Relation(StrEnum):
    """How a child node relates to its parent.

    The paper's five relations, plus `next_to` as room for more. Add a member here to
    extend the vocabulary; serialization, JSON io and the metrics take any member.
    """

    ON = "on"  # child rests on top of parent (objects on the floor hang `on` the room)
    OF = "of"  # child is a part of parent (handle of a door, door of a cabinet)
    UNDER = "under"  # child is below parent (toy under a cloth or a table)
    BEHIND = "behind"  # child is hidden behind parent as seen from the robot
    INSIDE = "inside"  # child is inside parent (cabinet, drawer, box)
    NEXT_TO = "next_to"  # beside; not produced by the paper's rules

    @classmethod
    def parse(cls, value: str | Relation, *, where: str = "relation") -> Relation:
        """Parse a relation name, with an error that lists the valid ones."""
        if isinstance(value, Relation):
            return value
        try:
            return cls(str(value).strip().lower())
        except ValueError:
            valid = ", ".join(r.value for r in cls)
            raise GraphFormatError(
                f"{where}: unknown relation {shown(value)}; valid: {valid}"
            ) from None
