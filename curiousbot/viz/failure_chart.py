"""The failure breakdown as a bar chart (PNG): per planner, its trials by outcome.

One horizontal bar per planner, split into the trials that succeeded and the failed ones
by cause (perception, decision, action, other: `curiousbot.eval.attribution`), the way
the paper's Fig. 6 splits its rollouts. Drawn with matplotlib's Agg backend (no display).
"""

from __future__ import annotations

import io
from collections.abc import Mapping

OUTCOME_COLORS: dict[str, str] = {
    "success": "#4c9a52",
    "perception": "#3b75af",
    "decision": "#e1a23a",
    "action": "#c44e52",
    "other": "#8c8c8c",
}
"""Bar colours by outcome, in the order the bars stack."""


def failure_chart_png(
    counts: Mapping[str, Mapping[str, int]], title: str = "Trials by outcome"
) -> bytes:
    """PNG bytes of the chart of `counts` (planner -> outcome -> trials)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    planners = list(counts)
    figure = Figure(figsize=(8.0, 1.4 + 0.55 * max(len(planners), 1)), dpi=110)
    axes = figure.add_subplot()
    left = [0.0] * len(planners)
    for outcome, color in OUTCOME_COLORS.items():
        widths = [float(counts[p].get(outcome, 0)) for p in planners]
        bars = axes.barh(planners, widths, left=left, color=color, label=outcome, height=0.6)
        for bar, width in zip(bars, widths, strict=True):
            if width > 0:
                axes.text(
                    bar.get_x() + width / 2,
                    bar.get_y() + bar.get_height() / 2,
                    f"{width:.0f}",
                    ha="center",
                    va="center",
                    color="white",
                    fontsize=9,
                )
        left = [a + b for a, b in zip(left, widths, strict=True)]
    axes.invert_yaxis()
    axes.set_xlabel("trials")
    axes.set_title(title)
    axes.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False, fontsize=8)
    axes.spines[["top", "right"]].set_visible(False)
    figure.tight_layout()
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png")
    return buffer.getvalue()
