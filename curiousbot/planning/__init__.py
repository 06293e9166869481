"""Task planning: choose the next skill and target node from the object graph.

`RulePlanner` (default, needs nothing external), `LLMPlanner` (the paper's: serialized
graph + worked examples to any OpenAI-compatible endpoint), and the benchmark
baselines `HeuristicPlanner`, `MemorylessPlanner` and `VLMPlanner`.
"""

from curiousbot.graph.skill import EXPLORATION_SKILLS, Skill
from curiousbot.planning.affordances import AFFORDANCES, EXACT_SYNONYMS, SYNONYMS, Affordances
from curiousbot.planning.base import (
    DONE,
    SKILLS,
    ExecutedStep,
    FrameDetection,
    PlanContext,
    Planner,
    PlannerError,
    PlanStep,
    StepSkill,
    failure_count,
)
from curiousbot.planning.client import ChatEndpoint, EndpointConfig, EndpointError
from curiousbot.planning.factory import PLANNER_NAMES, PlanningConfig, make_planner
from curiousbot.planning.heuristic import HeuristicPlanner
from curiousbot.planning.llm import LLMPlanner, LLMPlannerConfig, PlanAttempt, PlanRecord
from curiousbot.planning.memoryless import (
    MemorylessPlanner,
    MemorylessPlannerConfig,
    graph_from_detections,
)
from curiousbot.planning.prompt import PromptError, build_messages, load_examples
from curiousbot.planning.reply import parse_reply, validate_step
from curiousbot.planning.rule import RulePlanner, RulePlannerConfig
from curiousbot.planning.vlm import VLMPlanner, VLMPlannerConfig

__all__ = [
    "AFFORDANCES",
    "DONE",
    "EXACT_SYNONYMS",
    "EXPLORATION_SKILLS",
    "PLANNER_NAMES",
    "SKILLS",
    "SYNONYMS",
    "Affordances",
    "ChatEndpoint",
    "EndpointConfig",
    "EndpointError",
    "ExecutedStep",
    "FrameDetection",
    "HeuristicPlanner",
    "LLMPlanner",
    "LLMPlannerConfig",
    "MemorylessPlanner",
    "MemorylessPlannerConfig",
    "PlanAttempt",
    "PlanContext",
    "PlanRecord",
    "PlanStep",
    "Planner",
    "PlannerError",
    "PlanningConfig",
    "PromptError",
    "RulePlanner",
    "RulePlannerConfig",
    "Skill",
    "StepSkill",
    "VLMPlanner",
    "VLMPlannerConfig",
    "build_messages",
    "failure_count",
    "graph_from_detections",
    "load_examples",
    "make_planner",
    "parse_reply",
    "validate_step",
]
