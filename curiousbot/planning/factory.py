"""Planners by name, from one nested config (what `--planner NAME` builds)."""

from __future__ import annotations

from typing import Literal, get_args

from pydantic import BaseModel, ConfigDict, Field

from curiousbot.planning.base import Planner, PlannerError
from curiousbot.planning.heuristic import HeuristicPlanner
from curiousbot.planning.llm import LLMPlanner, LLMPlannerConfig
from curiousbot.planning.memoryless import MemorylessPlanner, MemorylessPlannerConfig
from curiousbot.planning.rule import RulePlanner, RulePlannerConfig
from curiousbot.planning.vlm import VLMPlanner, VLMPlannerConfig

PlannerName = Literal["rule", "llm", "heuristic", "memoryless", "vlm"]
PLANNER_NAMES: tuple[str, ...] = get_args(PlannerName)


class PlanningConfig(BaseModel):
    """Settings of every planner; `planner` picks the one the agent uses."""

    model_config = ConfigDict(extra="forbid")

    planner: PlannerName = "rule"
    rule: RulePlannerConfig = Field(default_factory=RulePlannerConfig)
    memoryless: MemorylessPlannerConfig = Field(default_factory=MemorylessPlannerConfig)
    llm: LLMPlannerConfig = Field(default_factory=LLMPlannerConfig)
    vlm: VLMPlannerConfig = Field(default_factory=VLMPlannerConfig)


def make_planner(name: str | None = None, config: PlanningConfig | None = None) -> Planner:
    """The planner called `name` (default: `config.planner`), built from `config`.

    The LLM and VLM planners read their endpoint from the config or the environment
    and raise `MissingDependencyError` when neither names one.
    """
    config = config or PlanningConfig()
    chosen = (name or config.planner).strip().lower()
    if chosen == "rule":
        return RulePlanner(config.rule)
    if chosen == "heuristic":
        return HeuristicPlanner(config.rule)
    if chosen == "memoryless":
        return MemorylessPlanner(config.memoryless)
    if chosen == "llm":
        return LLMPlanner(config.llm)
    if chosen == "vlm":
        return VLMPlanner(config.vlm)
    raise PlannerError(f"unknown planner {name!r}; valid: {', '.join(PLANNER_NAMES)}")
