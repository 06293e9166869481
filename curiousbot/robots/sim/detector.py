"""A detector for the simulator: detections from the rendered segmentation, with noise.

It reads only the frame's simulator truth (`SimTruth`: the segmentation image and its
id -> label table, what the renderer drew), never the simulator's object list. It lives
with the sim backend because only simulator frames carry that truth. The noise model
mimics an open-vocabulary detector (YOLO-World + SAM); default rates, per object per frame:

- missed: 5 %, and 30 % for masks under 150 pixels (small or far objects);
- label confused with a similar category (`curiousbot.categories.SIMILAR_LABELS`:
  cup/bottle, toy/ball, box/large_box, cabinet/drawer_unit, door/drawer, shoe/toy,
  book/box): 5 %, at a lower score;
- mask boundary grown or shrunk by 1-2 pixels: 50 % of masks;
- false positives: 3 % of frames carry one blob on the background (floor or wall) with a
  small-object label and a low score (0.1-0.3);
- scores: about 0.75 +- 0.1 for right labels, 0.35 +- 0.1 for confused ones.

`SimDetectorConfig(noise=False)` gives exact masks, true labels and score 1.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field
from scipy import ndimage

from curiousbot.categories import ALL_LABELS, SIMILAR_LABELS, SMALL_OBJECTS
from curiousbot.graph.safe_text import ConfigLabel
from curiousbot.perception import Detection, PerceptionError
from curiousbot.robots.base import Frame
from curiousbot.robots.sim.truth import sim_truth


def _default_confusions() -> dict[str, tuple[str, ...]]:
    """label -> the labels it may be confused with, from `categories.SIMILAR_LABELS`."""
    table: dict[str, list[str]] = {}
    for a, b in SIMILAR_LABELS:
        table.setdefault(a, []).append(b)
        table.setdefault(b, []).append(a)
    return {label: tuple(others) for label, others in table.items()}


class SimDetectorConfig(BaseModel):
    """Noise rates of the simulated open-vocabulary detector (see module docstring)."""

    model_config = ConfigDict(extra="forbid")

    noise: bool = True
    vocabulary: tuple[ConfigLabel, ...] = ALL_LABELS  # segments with other labels: not detected
    min_score: float = Field(0.1, ge=0.0, le=1.0)  # paper: keep confidence > 0.1
    min_mask_pixels: int = Field(30, ge=1)  # smaller segments are never detected
    miss_rate: float = Field(0.05, ge=0.0, le=1.0)
    small_mask_pixels: int = Field(150, ge=0)
    small_miss_rate: float = Field(0.30, ge=0.0, le=1.0)
    confusion_rate: float = Field(0.05, ge=0.0, le=1.0)
    confusions: dict[str, tuple[ConfigLabel, ...]] = Field(default_factory=_default_confusions)
    boundary_noise_rate: float = Field(0.5, ge=0.0, le=1.0)
    boundary_max_px: int = Field(2, ge=0)
    false_positive_rate: float = Field(0.03, ge=0.0, le=1.0)
    false_positive_labels: tuple[ConfigLabel, ...] = SMALL_OBJECTS
    score_mean: float = Field(0.75, ge=0.0, le=1.0)
    confused_score_mean: float = Field(0.35, ge=0.0, le=1.0)
    score_std: float = Field(0.1, ge=0.0)


class SimDetector:
    """`Detector` over the simulator's segmentation; seeded noise through `rng`."""

    def __init__(
        self, config: SimDetectorConfig | None = None, rng: np.random.Generator | None = None
    ) -> None:
        self.config = config if config is not None else SimDetectorConfig()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self._vocabulary = frozenset(self.config.vocabulary)

    def detect(self, rgb: NDArray[np.uint8], frame: Frame | None = None) -> list[Detection]:
        truth = sim_truth(frame, "SimDetector (detections from the segmentation)", PerceptionError)
        if truth.segmentation is None:
            raise PerceptionError(
                "SimDetector needs a simulator frame with a segmentation image; "
                "pass detect(rgb, frame) with frame.truth.segmentation set, or use another "
                "detector"
            )
        segmentation = np.asarray(truth.segmentation)
        if segmentation.shape != rgb.shape[:2]:
            raise PerceptionError(f"segmentation is {segmentation.shape}, rgb is {rgb.shape[:2]}")
        cfg = self.config
        detections: list[Detection] = []
        # find_objects wants labels >= 1: shift ids so that -1 (nothing) becomes 0.
        shifted = segmentation.astype(np.int64) + 1
        shifted[shifted < 0] = 0
        slices = ndimage.find_objects(shifted)
        for index, window in enumerate(slices):
            if window is None:
                continue
            segment_id = index  # shifted id index + 1 -> original id index
            label = truth.segment_labels.get(segment_id)
            if label is None or label not in self._vocabulary:
                continue
            crop = segmentation[window] == segment_id
            pixels = int(np.count_nonzero(crop))
            if pixels < cfg.min_mask_pixels:
                continue
            detection = self._observe(label, crop, window, pixels, segmentation.shape)
            if detection is not None:
                detections.append(detection)
        if cfg.noise and self.rng.random() < cfg.false_positive_rate:
            ghost = self._false_positive(segmentation)
            if ghost is not None:
                detections.append(ghost)
        return [d for d in detections if d.score > cfg.min_score]

    def _observe(
        self,
        label: str,
        crop: NDArray[np.bool_],
        window: tuple[slice, slice],
        pixels: int,
        shape: tuple[int, ...],
    ) -> Detection | None:
        cfg = self.config
        rows, cols = window
        if not cfg.noise:
            mask = np.zeros(shape[:2], dtype=bool)
            mask[window] = crop
            return Detection(label, 1.0, mask, (cols.start, rows.start, cols.stop, rows.stop))
        rng = self.rng
        miss = cfg.small_miss_rate if pixels < cfg.small_mask_pixels else cfg.miss_rate
        if rng.random() < miss:
            return None
        score_mean = cfg.score_mean
        others = cfg.confusions.get(label, ())
        if others and rng.random() < cfg.confusion_rate:
            label = others[int(rng.integers(len(others)))]
            score_mean = cfg.confused_score_mean
        score = float(np.clip(rng.normal(score_mean, cfg.score_std), 0.05, 0.99))
        pad = cfg.boundary_max_px
        y0, x0 = max(rows.start - pad, 0), max(cols.start - pad, 0)
        y1, x1 = min(rows.stop + pad, shape[0]), min(cols.stop + pad, shape[1])
        local = np.zeros((y1 - y0, x1 - x0), dtype=bool)
        local[rows.start - y0 : rows.stop - y0, cols.start - x0 : cols.stop - x0] = crop
        if pad and rng.random() < cfg.boundary_noise_rate:
            steps = int(rng.integers(1, pad + 1))
            if rng.random() < 0.5:
                local = ndimage.binary_dilation(local, iterations=steps)
            else:
                shrunk = ndimage.binary_erosion(local, iterations=steps)
                local = shrunk if shrunk.any() else local
        mask = np.zeros(shape[:2], dtype=bool)
        mask[y0:y1, x0:x1] = local
        return Detection(label, score, mask)

    def _false_positive(self, segmentation: NDArray[np.int32]) -> Detection | None:
        cfg = self.config
        rng = self.rng
        height, width = segmentation.shape
        size_h = int(rng.integers(max(height // 40, 4), max(height // 10, 6)))
        size_w = int(rng.integers(max(width // 40, 4), max(width // 10, 6)))
        y0 = int(rng.integers(0, height - size_h))
        x0 = int(rng.integers(0, width - size_w))
        mask = np.zeros((height, width), dtype=bool)
        window = (slice(y0, y0 + size_h), slice(x0, x0 + size_w))
        mask[window] = segmentation[window] < 0
        if np.count_nonzero(mask) < cfg.min_mask_pixels:
            return None
        label = cfg.false_positive_labels[int(rng.integers(len(cfg.false_positive_labels)))]
        return Detection(label, float(rng.uniform(0.1, 0.3)), mask)
