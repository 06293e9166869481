"""SimDetector (noise model from the segmentation) and the YOLO-World + SAM wrapper."""

from __future__ import annotations

import importlib.util
from dataclasses import replace

import numpy as np
import pytest
from synthetic import VIEW_POSES, standard_scene

from curiousbot.errors import MissingDependencyError
from curiousbot.perception import (
    Detection,
    Detector,
    PerceptionError,
    SimDetector,
    SimDetectorConfig,
    UltralyticsDetector,
    UltralyticsDetectorConfig,
    keep_confident,
    mask_box,
)
from curiousbot.perception.ultralytics_detector import build_vocabulary, detections_from_arrays
from curiousbot.robots.base import CameraIntrinsics

K = CameraIntrinsics.from_fov(320, 240, np.deg2rad(70))


@pytest.fixture(scope="module")
def frame():
    return standard_scene().render(VIEW_POSES[0], K)


def test_exact_detections_reproduce_the_segmentation(frame):
    detector = SimDetector(SimDetectorConfig(noise=False))
    assert isinstance(detector, Detector)
    detections = detector.detect(frame.rgb, frame)
    by_segment = {}
    for segment_id, label in frame.segment_labels.items():
        mask = frame.segmentation == segment_id
        if mask.sum() >= 30:
            by_segment[segment_id] = (label, mask)
    assert len(detections) == len(by_segment)
    for detection in detections:
        matches = [sid for sid, (label, mask) in by_segment.items()
                   if label == detection.label and np.array_equal(mask, detection.mask)]
        assert len(matches) == 1
        assert detection.score == 1.0
        assert detection.box_xyxy == mask_box(detection.mask)


def test_noise_is_seeded_and_close_to_the_documented_rates(frame):
    config = SimDetectorConfig(small_mask_pixels=0)  # every mask at the base miss rate
    first = SimDetector(config, np.random.default_rng(5))
    second = SimDetector(config, np.random.default_rng(5))
    a, b = first.detect(frame.rgb, frame), second.detect(frame.rgb, frame)
    assert [(d.label, d.score) for d in a] == [(d.label, d.score) for d in b]
    exact = SimDetector(SimDetectorConfig(noise=False)).detect(frame.rgb, frame)
    truth = {d.label for d in exact}
    trials = 300
    found = confused = boundary_changed = 0
    scores = []
    exact_masks = [d.mask for d in exact]
    for _ in range(trials):
        for detection in first.detect(frame.rgb, frame):
            best = max(exact_masks, key=lambda m: (detection.mask & m).sum())
            if (detection.mask & best).sum() < 0.5 * detection.mask.sum():
                continue  # a false positive on the background
            found += 1
            scores.append(detection.score)
            boundary_changed += not np.array_equal(best, detection.mask)
            confused += detection.label not in truth or any(
                e.label != detection.label and np.array_equal(e.mask, best) for e in exact
            )
    expected = trials * len(exact)
    assert 0.90 * expected < found < 0.99 * expected  # about 5 % missed
    assert 0.01 < confused / found < 0.10
    assert 0.35 < boundary_changed / found < 0.65
    assert 0.6 < float(np.mean(scores)) < 0.8
    assert all(s > 0.1 for s in scores)


def test_false_positives_land_on_the_background(frame):
    detector = SimDetector(SimDetectorConfig(false_positive_rate=1.0, miss_rate=0.0,
                                             small_miss_rate=0.0), np.random.default_rng(1))
    ghosts = 0
    for _ in range(20):
        for detection in detector.detect(frame.rgb, frame):
            if detection.score < 0.3 and not (detection.mask & (frame.segmentation >= 0)).any():
                ghosts += 1
    assert ghosts >= 10


def test_sim_detector_needs_a_segmentation(frame):
    detector = SimDetector()
    with pytest.raises(PerceptionError, match="segmentation"):
        detector.detect(frame.rgb)
    with pytest.raises(PerceptionError, match="segmentation"):
        detector.detect(frame.rgb, replace(frame, segmentation=None))


def test_vocabulary_limits_what_is_detected(frame):
    detector = SimDetector(SimDetectorConfig(noise=False, vocabulary=("cup", "table")))
    assert sorted(d.label for d in detector.detect(frame.rgb, frame)) == ["cup", "table"]


def test_keep_confident_uses_a_strict_threshold():
    mask = np.ones((4, 4), bool)
    kept = keep_confident([Detection("cup", 0.1, mask), Detection("cup", 0.11, mask)], 0.1)
    assert [d.score for d in kept] == [0.11]


def test_build_vocabulary_dedupes_and_maps_prompts():
    labels, texts = build_vocabulary(["cup", "drawer_unit", "cup", " toy "], {"cup": "mug"})
    assert labels == ["cup", "drawer_unit", "toy"]
    assert texts == ["mug", "drawer unit", "toy"]
    with pytest.raises(PerceptionError, match="empty"):
        build_vocabulary([], {})
    with pytest.raises(PerceptionError, match="non-empty"):
        build_vocabulary(["cup", "  "], {})


def test_detections_from_model_arrays():
    masks = np.zeros((3, 20, 30), dtype=np.float32)
    masks[0, 2:5, 3:9] = 1.0
    masks[1, 10:15, 10:20] = 0.9
    masks[2, 0:3, 0:3] = 1.0
    boxes = np.array([[3, 2, 9, 5], [10, 10, 20, 15], [0, 0, 3, 3]], dtype=np.float32)
    detections = detections_from_arrays(boxes, np.array([0.0, 1.0, 0.0]),
                                        np.array([0.8, 0.5, 0.05]), masks, ["cup", "table"],
                                        (20, 30), min_score=0.1)
    assert [(d.label, d.score) for d in detections] == [("cup", 0.8), ("table", 0.5)]
    assert detections[0].box_xyxy == (3, 2, 9, 5)
    assert detections[1].num_pixels == 50
    # Without SAM masks the boxes are filled.
    boxes_only = detections_from_arrays(boxes[:1], [0], [0.9], None, ["cup"], (20, 30))
    assert boxes_only[0].num_pixels == 18
    with pytest.raises(PerceptionError, match="outside the vocabulary"):
        detections_from_arrays(boxes[:1], [5], [0.9], None, ["cup"], (20, 30))
    small = np.zeros((1, 10, 15), dtype=bool)  # a model working at half resolution
    small[0, 1:3, 2:5] = True
    resized = detections_from_arrays(boxes[:1], [0], [0.9], small, ["cup"], (20, 30))
    assert resized[0].mask.shape == (20, 30) and resized[0].box_xyxy == (4, 2, 10, 6)
    with pytest.raises(PerceptionError, match="masks"):
        detections_from_arrays(boxes, [0, 0, 0], [0.9] * 3, masks[:1], ["cup"], (20, 30))


@pytest.mark.skipif(importlib.util.find_spec("ultralytics") is not None,
                    reason="ultralytics is installed")
def test_missing_ultralytics_says_what_to_install(tmp_path):
    with pytest.raises(MissingDependencyError, match=r"curiousbot\[yolo\]"):
        UltralyticsDetector(UltralyticsDetectorConfig(yolo_weights=tmp_path / "w.pt"))


@pytest.mark.skipif(importlib.util.find_spec("ultralytics") is None,
                    reason="ultralytics is not installed")
def test_missing_weights_say_what_to_pass(tmp_path):  # pragma: no cover - needs the extra
    with pytest.raises(MissingDependencyError, match="yolo_weights"):
        UltralyticsDetector(UltralyticsDetectorConfig(yolo_weights=tmp_path / "none.pt"))
