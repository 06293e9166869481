"""The failure chart: one bar per planner, each cause's share as long as its trial count."""

from __future__ import annotations

import io
from collections import Counter

import numpy as np
from PIL import Image

from curiousbot.viz.failure_chart import OUTCOME_COLORS, failure_chart_png


def pixels_of(image: np.ndarray, hex_color: str) -> int:
    rgb = tuple(int(hex_color[i : i + 2], 16) for i in (1, 3, 5))
    return int(np.all(image[..., :3] == rgb, axis=-1).sum())


def test_each_outcome_is_as_long_as_its_trials() -> None:
    counts = {
        "rule": Counter(success=6, action=2),
        "heuristic": Counter(decision=4, perception=4),
    }
    with Image.open(io.BytesIO(failure_chart_png(counts))) as picture:
        image = np.asarray(picture.convert("RGB"))
    area = {name: pixels_of(image, color) for name, color in OUTCOME_COLORS.items()}
    # The bars share a height, so their areas go as the trials (the legend's patches are
    # small beside them); an outcome no planner had shows in the legend only.
    assert 2.6 < area["success"] / area["action"] < 3.4
    assert 0.85 < area["decision"] / area["perception"] < 1.15
    rule, heuristic = area["success"] + area["action"], area["decision"] + area["perception"]
    assert 0.85 < rule / heuristic < 1.15  # 8 trials each
    assert area["other"] < area["action"] / 4
