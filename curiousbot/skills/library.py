"""The skill library: one program per `Skill`, each with its settings in one config.

`skill_library(config)` is what the exploration loop runs; a user replaces a skill by
passing their own `SkillProgram` for it (`{**skill_library(), Skill.OPEN: MyOpen()}`).
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from curiousbot.graph.skill import Skill
from curiousbot.skills.base import SkillProgram
from curiousbot.skills.collect import CollectConfig, CollectProgram
from curiousbot.skills.flip import FlipConfig, FlipProgram
from curiousbot.skills.lift import LiftConfig, LiftProgram
from curiousbot.skills.open import OpenConfig
from curiousbot.skills.open import OpenSkill as OpenProgram
from curiousbot.skills.push import PushConfig, PushProgram
from curiousbot.skills.sit import SitConfig, SitProgram


class SkillsConfig(BaseModel):
    """The settings of every skill of the library."""

    model_config = ConfigDict(extra="forbid")

    open: OpenConfig = Field(default_factory=OpenConfig)
    flip: FlipConfig = Field(default_factory=FlipConfig)
    lift: LiftConfig = Field(default_factory=LiftConfig)
    push: PushConfig = Field(default_factory=PushConfig)
    sit: SitConfig = Field(default_factory=SitConfig)
    collect: CollectConfig = Field(default_factory=CollectConfig)


def skill_library(config: SkillsConfig | None = None) -> dict[Skill, SkillProgram]:
    """A program for every skill, built from `config` (default: the defaults)."""
    config = config or SkillsConfig()
    return {
        Skill.OPEN: OpenProgram(config.open),
        Skill.FLIP: FlipProgram(config.flip),
        Skill.LIFT: LiftProgram(config.lift),
        Skill.PUSH: PushProgram(config.push),
        Skill.SIT: SitProgram(config.sit),
        Skill.COLLECT: CollectProgram(config.collect),
    }
