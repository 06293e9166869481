"""The skill library: open, flip, lift, push, sit, collect (paper, Sec. III-D).

Each skill is one module; `base.py` holds the contract every skill program implements.
"""

from curiousbot.skills.base import (
    FailureReason,
    Navigator,
    SkillContext,
    SkillProgram,
    SkillResult,
    SpaceQuery,
)

__all__ = [
    "FailureReason",
    "Navigator",
    "SkillContext",
    "SkillProgram",
    "SkillResult",
    "SpaceQuery",
]
