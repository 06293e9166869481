"""The paper's detector: YOLO-World boxes from a text vocabulary, masks from SAM.

Runs through the `ultralytics` package (extra `curiousbot[yolo]`) with weight files the
user gives (e.g. `yolov8s-worldv2.pt`, `sam_b.pt`). YOLO-World needs its vocabulary as
CLIP text embeddings, and ultralytics' `set_classes` gets them by pip-installing the
`clip` package and downloading the ViT-B/32 weights (about 340 MB) when they are missing.
We never let it do that unasked; one of these must hold:

- `classes_in_checkpoint=True`: the YOLO-World file was saved after `set_classes` (it
  carries the embeddings and class names); no text encoder is loaded;
- `text_encoder=<path to ViT-B-32.pt>` (the OpenAI CLIP checkpoint) with the `clip`
  module installed (`clip-anytorch` on PyPI): the prompts are encoded from that file;
- `allow_download=True`: ultralytics may install and download what it needs.

Otherwise, or when any of these steps fails, a `MissingDependencyError` says what to
install or pass.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from PIL import Image
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.categories import ALL_LABELS
from curiousbot.errors import MissingDependencyError
from curiousbot.graph.safe_text import ConfigLabel, clean_label
from curiousbot.perception.detection import Detection
from curiousbot.perception.errors import PerceptionError
from curiousbot.robots.base import Frame

log = logging.getLogger(__name__)

# Text prompts that read better to an open-vocabulary detector than our label names.
DEFAULT_PROMPTS: dict[str, str] = {
    "drawer_unit": "chest of drawers",
    "large_box": "large cardboard box",
    "handle": "cabinet handle",
    "door": "cabinet door",
    "toy": "toy",
}


class UltralyticsDetectorConfig(BaseModel):
    """Weights, vocabulary and thresholds of the YOLO-World + SAM detector."""

    model_config = ConfigDict(extra="forbid")

    yolo_weights: Path | None = None  # YOLO-World checkpoint (required)
    sam_weights: Path | None = None  # SAM checkpoint (required)
    # How the vocabulary's CLIP text embeddings are made (see the module docstring).
    classes_in_checkpoint: bool = False  # yolo_weights saved after set_classes: use its names
    text_encoder: Path | None = None  # local CLIP ViT-B/32 checkpoint (ViT-B-32.pt)
    allow_download: bool = False  # let ultralytics pip-install clip and download ViT-B/32
    vocabulary: tuple[ConfigLabel, ...] = ALL_LABELS
    prompts: dict[str, str] = Field(default_factory=lambda: dict(DEFAULT_PROMPTS))
    min_score: float = Field(0.1, ge=0.0, le=1.0)  # paper: confidence > 0.1
    device: str = "cpu"
    image_size: int = Field(640, ge=32)


def build_vocabulary(
    labels: Sequence[str], prompts: Mapping[str, str]
) -> tuple[list[str], list[str]]:
    """(labels, text prompts), one per class index; duplicates dropped, order kept."""
    seen: list[str] = []
    for raw in labels:
        label = str(raw).strip()
        if not label:
            raise PerceptionError(f"vocabulary entries must be non-empty, got {raw!r}")
        if label not in seen:
            seen.append(label)
    if not seen:
        raise PerceptionError("the detector vocabulary is empty; give at least one label")
    texts = [prompts.get(label, label.replace("_", " ")) for label in seen]
    return seen, texts


def detections_from_arrays(
    boxes_xyxy: NDArray[np.floating],
    class_ids: NDArray[np.integer] | NDArray[np.floating],
    scores: NDArray[np.floating],
    masks: NDArray[Any] | None,
    labels: Sequence[str],
    image_shape: tuple[int, int],
    min_score: float = 0.1,
) -> list[Detection]:
    """Model outputs -> `Detection`s: masks thresholded (or boxes filled when no mask)."""
    height, width = image_shape
    boxes = np.asarray(boxes_xyxy, dtype=np.float64).reshape(-1, 4)
    classes = np.asarray(class_ids).reshape(-1).astype(np.int64)
    confidences = np.asarray(scores, dtype=np.float64).reshape(-1)
    if not (len(boxes) == len(classes) == len(confidences)):
        raise PerceptionError(
            f"detector returned {len(boxes)} boxes, {len(classes)} classes, "
            f"{len(confidences)} scores"
        )
    if masks is not None and len(masks) != len(boxes):
        raise PerceptionError(f"detector returned {len(masks)} masks for {len(boxes)} boxes")
    out: list[Detection] = []
    for index in range(len(boxes)):
        score = float(confidences[index])
        if score <= min_score:
            continue
        class_id = int(classes[index])
        if not 0 <= class_id < len(labels):
            raise PerceptionError(
                f"class index {class_id} outside the vocabulary of {len(labels)} labels"
            )
        x0, y0, x1, y1 = boxes[index]
        c0, r0 = int(np.clip(np.floor(x0), 0, width)), int(np.clip(np.floor(y0), 0, height))
        c1, r1 = int(np.clip(np.ceil(x1), 0, width)), int(np.clip(np.ceil(y1), 0, height))
        if masks is not None:
            mask = np.asarray(masks[index])
            if mask.ndim != 2:
                raise PerceptionError(f"mask {index} must be 2-D, got shape {mask.shape}")
            mask = mask > 0.5 if mask.dtype != np.bool_ else mask
            if mask.shape != (height, width):  # a model working at its own resolution
                mask = _resize_mask(mask, height, width)
        else:
            mask = np.zeros((height, width), dtype=bool)
            mask[r0:r1, c0:c1] = True
        if not mask.any():
            continue
        out.append(Detection(labels[class_id], min(max(score, 0.0), 1.0), mask))
    return out


def _resize_mask(mask: NDArray[np.bool_], height: int, width: int) -> NDArray[np.bool_]:
    """Nearest-neighbor resize of a boolean mask to the image size."""
    image = Image.fromarray(mask.astype(np.uint8) * 255)
    return np.asarray(image.resize((width, height), Image.Resampling.NEAREST)) > 127


_CLIP_HINT = (
    "install the clip module (pip install clip-anytorch) and pass "
    "text_encoder=<path to the OpenAI CLIP ViT-B-32.pt>, or pass a YOLO-World checkpoint "
    "saved after set_classes with classes_in_checkpoint=True, or allow_download=True to "
    "let ultralytics install clip and download ViT-B/32"
)


def labels_from_class_names(
    names: Mapping[int, str] | Sequence[str], prompts: Mapping[str, str]
) -> list[str]:
    """Our labels for a checkpoint's class names (index order): a name that is one of the
    prompts maps back to its label, any other name becomes a label itself."""
    ordered = [names[i] for i in sorted(names)] if isinstance(names, Mapping) else list(names)
    if not ordered:
        raise PerceptionError(
            "the YOLO-World checkpoint holds no class names; save it after set_classes, "
            "or set classes_in_checkpoint=False"
        )
    by_prompt = {text: label for label, text in prompts.items()}
    return [
        by_prompt.get(str(name), clean_label(str(name).strip().replace(" ", "_")))
        for name in ordered
    ]


def _require_file(path: Path | None, what: str, option: str) -> Path:
    if path is None:
        raise MissingDependencyError(what, f"pass {option}=<path to the checkpoint file>")
    if not Path(path).is_file():
        raise MissingDependencyError(what, f"file {str(path)!r} not found; pass {option}=<path>")
    return Path(path)


class UltralyticsDetector:
    """`Detector` running YOLO-World then SAM on the boxes (CPU unless `device` says)."""

    def __init__(self, config: UltralyticsDetectorConfig) -> None:
        self.config = config
        try:
            import ultralytics
        except ImportError:
            raise MissingDependencyError(
                "the ultralytics package", "install it with  pip install 'curiousbot[yolo]'"
            ) from None
        yolo_path = _require_file(config.yolo_weights, "YOLO-World weights", "yolo_weights")
        sam_path = _require_file(config.sam_weights, "SAM weights", "sam_weights")
        encoder_path = None
        if not config.classes_in_checkpoint:
            if config.text_encoder is not None:
                encoder_path = _require_file(
                    config.text_encoder, "the CLIP text encoder", "text_encoder"
                )
            elif not config.allow_download:
                raise MissingDependencyError("the CLIP text encoder YOLO-World needs", _CLIP_HINT)
        self._yolo = ultralytics.YOLOWorld(str(yolo_path))
        if config.classes_in_checkpoint:
            self.labels = labels_from_class_names(self._yolo.names, config.prompts)
        else:
            self.labels, texts = build_vocabulary(config.vocabulary, config.prompts)
            self._set_classes(texts, encoder_path)
        self._sam = ultralytics.SAM(str(sam_path))
        log.info("YOLO-World %s + SAM %s, %d classes", yolo_path, sam_path, len(self.labels))

    def _set_classes(self, texts: list[str], encoder_path: Path | None) -> None:
        """Text embeddings of the prompts; from `encoder_path` when given (no download)."""
        try:
            if encoder_path is not None:
                # WorldModel.get_text_pe uses a cached `clip_model` when one is set; CLIP
                # (clip.load) takes a checkpoint path as well as a model name.
                from ultralytics.nn.text_model import CLIP

                self._yolo.model.clip_model = CLIP(str(encoder_path), self.config.device)
            self._yolo.set_classes(texts)
        except Exception as exc:  # pip, network, a wrong file: all mean "no text encoder"
            raise MissingDependencyError(
                "the CLIP text encoder YOLO-World needs", f"{_CLIP_HINT} (failed: {exc})"
            ) from exc

    def detect(self, rgb: NDArray[np.uint8], frame: Frame | None = None) -> list[Detection]:
        if rgb.ndim != 3 or rgb.shape[2] != 3:
            raise PerceptionError(f"rgb must be HxWx3, got {rgb.shape}")
        bgr = np.ascontiguousarray(rgb[:, :, ::-1])  # ultralytics reads arrays as BGR
        cfg = self.config
        found = self._yolo.predict(
            bgr, conf=cfg.min_score, imgsz=cfg.image_size, device=cfg.device, verbose=False
        )[0]
        boxes = found.boxes.xyxy.cpu().numpy()
        if len(boxes) == 0:
            return []
        classes = found.boxes.cls.cpu().numpy()
        scores = found.boxes.conf.cpu().numpy()
        segmented = self._sam(bgr, bboxes=boxes, device=cfg.device, verbose=False)[0]
        masks = None if segmented.masks is None else segmented.masks.data.cpu().numpy()
        return detections_from_arrays(
            boxes, classes, scores, masks, self.labels, rgb.shape[:2], cfg.min_score
        )
