"""Planners by name, from one nested config (what `--planner NAME` builds)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal, cast, get_args

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.planning.base import PlanContext, Planner, PlannerError, Task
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


def planner_name(name: str) -> PlannerName:
    """A planner name (case and spaces ignored), or `PlannerError` listing the valid ones."""
    chosen = name.strip().lower()
    if chosen not in PLANNER_NAMES:
        raise PlannerError(f"unknown planner {name!r}; valid: {', '.join(PLANNER_NAMES)}")
    return cast(PlannerName, chosen)


def make_planner(name: str | None = None, config: PlanningConfig | None = None) -> Planner:
    """The planner called `name` (default: `config.planner`), built from `config`.

    The LLM and VLM planners read their endpoint from the config or the environment
    and raise `MissingDependencyError` when neither names one.
    """
    config = config or PlanningConfig()
    chosen = planner_name(name or config.planner)
    if chosen == "rule":
        return RulePlanner(config.rule)
    if chosen == "heuristic":
        return HeuristicPlanner(config.rule)
    if chosen == "memoryless":
        return MemorylessPlanner(config.memoryless)
    if chosen == "llm":
        return LLMPlanner(config.llm)
    return VLMPlanner(config.vlm)


def _parse_xy(text: str) -> tuple[float, float]:
    parts = [p.strip() for p in text.replace(" ", ",").split(",") if p.strip()]
    try:
        if len(parts) != 2:
            raise ValueError
        x, y = float(parts[0]), float(parts[1])
    except ValueError:
        raise PlannerError(
            f"robot position {text!r} is not 'X,Y' in metres, e.g. '0.5,-1.2'"
        ) from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise PlannerError(f"robot position {text!r}: X and Y must be finite numbers of metres")
    return x, y


def load_rgb(path: str | Path) -> NDArray[np.uint8]:
    """An image file (PNG, JPEG, anything Pillow reads) as an HxWx3 uint8 RGB array."""
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as image:
            return np.asarray(image.convert("RGB"), dtype=np.uint8)
    except FileNotFoundError:
        raise PlannerError(f"image {str(path)!r}: file not found") from None
    except (UnidentifiedImageError, OSError) as exc:
        raise PlannerError(
            f"image {str(path)!r} cannot be read as a PNG or JPEG image ({exc})"
        ) from None


def plan_once(
    graph: ObjectGraph,
    planner: str = "rule",
    robot_xy: str | tuple[float, float] | None = None,
    task: str = "explore",
    examples: int | None = None,
    base_url: str | None = None,
    model: str | None = None,
    image: str | Path | None = None,
    config: PlanningConfig | None = None,
) -> dict[str, Any]:
    """One planning turn with options as the CLI gives them (over `config`, default the
    defaults); the step (and record) as a dict."""
    if task not in get_args(Task):
        raise PlannerError(f"unknown task {task!r}; valid: {', '.join(get_args(Task))}")
    xy = _parse_xy(robot_xy) if isinstance(robot_xy, str) else robot_xy
    chosen_name = planner.strip().lower()
    if chosen_name == "vlm" and image is None:
        raise PlannerError(
            "the vlm planner sees only the camera image: pass --image PATH (PNG/JPEG)"
        )
    if chosen_name == "memoryless":
        raise PlannerError(
            "the memoryless planner plans from one frame's detections, not from a graph "
            f"file; use one of: {', '.join(n for n in PLANNER_NAMES if n != 'memoryless')}"
        )
    rgb = None if image is None else load_rgb(image)
    config = PlanningConfig() if config is None else config.model_copy(deep=True)
    for chat in (config.llm, config.vlm):
        if examples is not None:
            chat.examples = examples
        if base_url is not None:
            chat.endpoint.base_url = base_url
        if model is not None:
            chat.endpoint.model = model
    chosen = make_planner(planner, config)
    context = PlanContext(robot_xy_m=xy, task=cast(Task, task), rgb=rgb)
    step = chosen.plan(graph, None, (), context)
    result: dict[str, Any] = step.to_dict()
    record = chosen.last_record
    if record is not None:
        result["record"] = record.to_dict()
    return result
