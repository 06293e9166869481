"""Detections and the `Detector` protocol every detector (sim, YOLO-World + SAM) follows."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from curiousbot.perception.errors import PerceptionError
from curiousbot.robots.base import Frame

BoxXYXY = tuple[int, int, int, int]


@dataclass(frozen=True, eq=False)
class Detection:
    """One detected object: label, confidence in [0, 1], and a full-image boolean mask.

    `box_xyxy` (pixel columns/rows, max exclusive) bounds the mask; it is computed from the
    mask when not given and lets later stages work on the crop only.
    """

    label: str
    score: float
    mask: NDArray[np.bool_]
    box_xyxy: BoxXYXY | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.label, str) or not self.label:
            raise PerceptionError(f"detection label must be a non-empty string, got {self.label!r}")
        if not (0.0 <= float(self.score) <= 1.0):
            raise PerceptionError(f"detection score must be in [0, 1], got {self.score!r}")
        mask = np.asarray(self.mask)
        if mask.ndim != 2:
            raise PerceptionError(f"detection mask must be HxW, got shape {mask.shape}")
        if mask.dtype != np.bool_:
            object.__setattr__(self, "mask", mask.astype(bool))
        if self.box_xyxy is None:
            object.__setattr__(self, "box_xyxy", mask_box(self.mask))

    @property
    def num_pixels(self) -> int:
        x0, y0, x1, y1 = self.box_xyxy or (0, 0, 0, 0)
        return int(np.count_nonzero(self.mask[y0:y1, x0:x1]))


def mask_box(mask: NDArray[np.bool_]) -> BoxXYXY:
    """Tight (x0, y0, x1, y1) box of a mask, max exclusive; (0, 0, 0, 0) when empty."""
    rows = np.flatnonzero(mask.any(axis=1))
    if rows.size == 0:
        return (0, 0, 0, 0)
    cols = np.flatnonzero(mask[rows[0] : rows[-1] + 1].any(axis=0))
    return (int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1)


def keep_confident(detections: Iterable[Detection], min_score: float = 0.1) -> list[Detection]:
    """Detections with score strictly above `min_score` (the paper keeps > 0.1)."""
    return [d for d in detections if d.score > min_score]


def check_masks(detections: Sequence[Detection], height: int, width: int) -> None:
    """Raise `PerceptionError` when a mask does not match the image size."""
    for index, detection in enumerate(detections):
        if detection.mask.shape != (height, width):
            raise PerceptionError(
                f"detection {index} ({detection.label!r}): mask is {detection.mask.shape}, "
                f"image is {(height, width)}"
            )


@runtime_checkable
class Detector(Protocol):
    """Turns an RGB image (and, for the simulator's detector, the frame) into detections."""

    def detect(self, rgb: NDArray[np.uint8], frame: Frame | None = None) -> list[Detection]:
        """Detections with score above the detector's threshold, masks HxW like `rgb`."""
        ...
