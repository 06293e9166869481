"""The paper's published figures (CuriousBot, RA-L 2026), to print beside ours.

Table I: success, Object Recovery (OR) and GED per task for the four baselines and the
paper's system, ten trials per task on a real Spot. Table II: the prompt ablation (worked
examples in the LLM prompt) on three tasks, three trials each. Our benchmark runs in
simulation with our own skills, so these are a reference, never a target: every table
that prints them labels them as the paper's.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PaperCell:
    """One method on one task: success and OR as fractions, GED in edits."""

    success: float
    object_recovery: float
    ged: float


TASK_TITLES: dict[str, str] = {
    "flip_boxes": "Flipping Boxes",
    "open_drawers": "Opening Drawers",
    "check_underneath": "Checking Underneath",
    "push_boxes": "Pushing Boxes",
    "lift_cloth": "Lifting Cloth",
}
"""The paper's five task families (our scene `task` names) and its titles for them."""

PAPER_METHODS: tuple[str, ...] = ("LLaVa", "Gemini", "GPT-4o", "Heuristics", "Ours")

TABLE_I: dict[str, dict[str, PaperCell]] = {
    "flip_boxes": {
        "LLaVa": PaperCell(0.0, 0.0, 2.3),
        "Gemini": PaperCell(0.0, 0.0, 2.3),
        "GPT-4o": PaperCell(0.0, 0.0, 2.1),
        "Heuristics": PaperCell(0.0, 0.0, 2.0),
        "Ours": PaperCell(0.8, 0.7, 1.0),
    },
    "open_drawers": {
        "LLaVa": PaperCell(0.4, 0.6, 7.5),
        "Gemini": PaperCell(0.8, 0.9, 5.9),
        "GPT-4o": PaperCell(0.6, 0.8, 6.1),
        "Heuristics": PaperCell(0.6, 0.72, 3.0),
        "Ours": PaperCell(0.8, 0.88, 2.4),
    },
    "check_underneath": {
        "LLaVa": PaperCell(0.6, 0.6, 2.2),
        "Gemini": PaperCell(0.4, 0.4, 2.7),
        "GPT-4o": PaperCell(0.0, 0.0, 3.2),
        "Heuristics": PaperCell(0.0, 0.0, 3.1),
        "Ours": PaperCell(0.9, 0.9, 1.5),
    },
    "push_boxes": {
        "LLaVa": PaperCell(0.0, 0.0, 4.1),
        "Gemini": PaperCell(0.0, 0.0, 4.3),
        "GPT-4o": PaperCell(0.0, 0.0, 4.0),
        "Heuristics": PaperCell(0.0, 0.0, 4.0),
        "Ours": PaperCell(0.7, 0.7, 1.2),
    },
    "lift_cloth": {
        "LLaVa": PaperCell(0.1, 0.1, 2.0),
        "Gemini": PaperCell(0.4, 0.4, 1.9),
        "GPT-4o": PaperCell(1.0, 1.0, 1.2),
        "Heuristics": PaperCell(0.0, 0.0, 2.2),
        "Ours": PaperCell(0.9, 0.9, 0.3),
    },
}
"""Table I of the paper, per task family and method."""

TABLE_I_AVERAGE: dict[str, PaperCell] = {
    "LLaVa": PaperCell(0.22, 0.26, 3.62),
    "Gemini": PaperCell(0.32, 0.34, 3.42),
    "GPT-4o": PaperCell(0.32, 0.36, 3.32),
    "Heuristics": PaperCell(0.12, 0.144, 2.86),
    "Ours": PaperCell(0.82, 0.816, 1.28),
}
"""The "Average" block of Table I."""

TABLE_II: dict[int, PaperCell] = {
    7: PaperCell(0.89, 0.89, 0.33),
    5: PaperCell(0.67, 0.67, 0.89),
    3: PaperCell(0.56, 0.56, 1.00),
    1: PaperCell(0.11, 0.11, 2.67),
}
"""Table II of the paper: worked examples in the prompt -> results (flipping boxes,
pushing boxes and lifting cloth, three trials each)."""

PAPER_SUCCESS_RATE = 0.82
"""The paper's overall success over the five tasks (Sec. IV-B); its Fig. 6 splits the
failures into perception, decision and action, but prints no numbers for them."""

COUNTERPART: dict[str, str] = {
    "rule": "Ours",
    "llm": "Ours",
    "heuristic": "Heuristics",
    "memoryless": "GPT-4o",
    "vlm": "GPT-4o",
}
"""Which of the paper's columns each of our planners stands beside. The memoryless
baseline (no graph memory, plans from the current frame) is our local stand-in for the
paper's 2D VLM baselines, of which GPT-4o is the strongest on average."""
