"""The exception hierarchy: one root, one subclass per boundary.

Messages name the bad value and, where there is a closed set, the valid choices.
"""

from __future__ import annotations


class CuriousbotError(Exception):
    """Root of every error curiousbot raises on purpose."""


class GraphError(CuriousbotError):
    """An operation on an `ObjectGraph` that would break its invariants."""


class GraphValueError(GraphError, ValueError):
    """A node value the graph refuses: an unsafe label or id, a non-finite number."""


class GraphFormatError(GraphError):
    """A graph file (JSON) that cannot be read; the message names the field."""


class SceneError(CuriousbotError):
    """A scene file or built-in scene name that is invalid."""


class ConfigError(CuriousbotError):
    """A configuration (file or override) that is invalid; the message names the field."""


class RobotError(CuriousbotError):
    """A robot backend failed or was asked something it cannot do."""


class FrameError(RobotError, ValueError):
    """A `Frame` whose arrays do not have the promised shapes, types or values."""


class PlannerReplyError(CuriousbotError):
    """A planner (usually an LLM) replied with something that is not a valid step."""


class OutputError(CuriousbotError):
    """An output folder or file that cannot be written; the message names the path."""


class MissingDependencyError(CuriousbotError):
    """An optional dependency, model or weight file is not installed or not given."""

    def __init__(self, what: str, hint: str) -> None:
        super().__init__(f"{what} is not available: {hint}")
        self.what = what
        self.hint = hint
