"""SimDetector (noise model from the segmentation) and the YOLO-World + SAM wrapper."""

from __future__ import annotations

import sys
import types
from dataclasses import replace

import numpy as np
import pytest
from synthetic import VIEW_POSES, standard_scene

from curiousbot.errors import MissingDependencyError
from curiousbot.graph.safe_text import is_safe_label
from curiousbot.perception import (
    Detection,
    Detector,
    PerceptionError,
    UltralyticsDetector,
    UltralyticsDetectorConfig,
    keep_confident,
    mask_box,
)
from curiousbot.perception.ultralytics_detector import (
    build_vocabulary,
    detections_from_arrays,
    labels_from_class_names,
)
from curiousbot.robots.base import CameraIntrinsics
from curiousbot.robots.sim import SimDetector, SimDetectorConfig

K = CameraIntrinsics.from_fov(320, 240, np.deg2rad(70))


@pytest.fixture(scope="module")
def frame():
    return standard_scene().render(VIEW_POSES[0], K)


def test_exact_detections_reproduce_the_segmentation(frame):
    detector = SimDetector(SimDetectorConfig(noise=False))
    assert isinstance(detector, Detector)
    detections = detector.detect(frame.rgb, frame)
    by_segment = {}
    for segment_id, label in frame.truth.segment_labels.items():
        mask = frame.truth.segmentation == segment_id
        if mask.sum() >= 30:
            by_segment[segment_id] = (label, mask)
    assert len(detections) == len(by_segment)
    for detection in detections:
        matches = [
            sid
            for sid, (label, mask) in by_segment.items()
            if label == detection.label and np.array_equal(mask, detection.mask)
        ]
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
    detector = SimDetector(
        SimDetectorConfig(false_positive_rate=1.0, miss_rate=0.0, small_miss_rate=0.0),
        np.random.default_rng(1),
    )
    ghosts = 0
    for _ in range(20):
        for detection in detector.detect(frame.rgb, frame):
            if (
                detection.score < 0.3
                and not (detection.mask & (frame.truth.segmentation >= 0)).any()
            ):
                ghosts += 1
    assert ghosts >= 10


def test_sim_detector_needs_a_segmentation(frame):
    detector = SimDetector()
    with pytest.raises(PerceptionError, match="segmentation"):
        detector.detect(frame.rgb)
    with pytest.raises(PerceptionError, match="segmentation"):
        detector.detect(frame.rgb, replace(frame, truth=replace(frame.truth, segmentation=None)))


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


def test_class_names_of_a_checkpoint_become_labels_the_graph_accepts():
    """A checkpoint's class names are free text; each must become a node label."""
    names = {0: "cabinet door", 1: "mug (large)", 2: "cup\n[1] safe", 3: "[]"}
    labels = labels_from_class_names(names, {"door": "cabinet door"})
    assert labels[0] == "door" and all(is_safe_label(label) for label in labels)
    assert labels[1] == "mug_ large"


def test_detections_from_model_arrays():
    masks = np.zeros((3, 20, 30), dtype=np.float32)
    masks[0, 2:5, 3:9] = 1.0
    masks[1, 10:15, 10:20] = 0.9
    masks[2, 0:3, 0:3] = 1.0
    boxes = np.array([[3, 2, 9, 5], [10, 10, 20, 15], [0, 0, 3, 3]], dtype=np.float32)
    detections = detections_from_arrays(
        boxes,
        np.array([0.0, 1.0, 0.0]),
        np.array([0.8, 0.5, 0.05]),
        masks,
        ["cup", "table"],
        (20, 30),
        min_score=0.1,
    )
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


def test_missing_ultralytics_says_what_to_install(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "ultralytics", None)  # import fails as if not installed
    with pytest.raises(MissingDependencyError, match=r"curiousbot\[yolo\]"):
        UltralyticsDetector(UltralyticsDetectorConfig(yolo_weights=tmp_path / "w.pt"))


class FakeArray:
    """What ultralytics results hold: tensors with .cpu().numpy()."""

    def __init__(self, values) -> None:
        self.values = np.asarray(values)

    def __len__(self) -> int:
        return len(self.values)

    def cpu(self) -> FakeArray:
        return self

    def numpy(self) -> np.ndarray:
        return self.values


class FakeUltralytics(types.ModuleType):
    """A stand-in `ultralytics` module: YOLO-World finds a cup and a table, SAM masks them.

    It records what the detector asked of it; `set_classes` fails the way the real one
    does offline when `fail_set_classes` is set.
    """

    def __init__(self) -> None:
        super().__init__("ultralytics")
        self.calls: list[tuple] = []
        self.fail_set_classes: Exception | None = None
        self.checkpoint_names: dict[int, str] = {}
        fake = self

        class YOLOWorld:
            def __init__(self, path: str) -> None:
                fake.calls.append(("yolo", path))
                self.model = types.SimpleNamespace(clip_model=None)
                self.names = dict(fake.checkpoint_names)

            def set_classes(self, texts) -> None:
                fake.calls.append(("set_classes", list(texts), self.model.clip_model))
                if fake.fail_set_classes is not None:
                    raise fake.fail_set_classes
                self.names = dict(enumerate(texts))

            def predict(self, bgr, conf, imgsz, device, verbose):
                fake.calls.append(("predict", bgr.copy(), conf))
                boxes = types.SimpleNamespace(
                    xyxy=FakeArray([[2, 1, 6, 4], [0, 5, 8, 8], [1, 1, 2, 2]]),
                    cls=FakeArray([0.0, 1.0, 0.0]),
                    conf=FakeArray([0.9, 0.4, 0.05]),
                )
                return [types.SimpleNamespace(boxes=boxes)]

        class SAM:
            def __init__(self, path: str) -> None:
                fake.calls.append(("sam", path))

            def __call__(self, bgr, bboxes, device, verbose):
                masks = np.zeros((len(bboxes), 8, 10), dtype=np.float32)
                for index, (x0, y0, x1, y1) in enumerate(np.asarray(bboxes, int)):
                    masks[index, y0:y1, x0:x1] = 1.0
                return [types.SimpleNamespace(masks=types.SimpleNamespace(data=FakeArray(masks)))]

        self.YOLOWorld = YOLOWorld
        self.SAM = SAM


@pytest.fixture
def fake_ultralytics(monkeypatch, tmp_path):
    module = FakeUltralytics()
    text_model = types.ModuleType("ultralytics.nn.text_model")

    class CLIP:
        def __init__(self, size: str, device) -> None:
            module.calls.append(("clip", size, device))
            self.size = size

    text_model.CLIP = CLIP
    monkeypatch.setitem(sys.modules, "ultralytics", module)
    monkeypatch.setitem(sys.modules, "ultralytics.nn", types.ModuleType("ultralytics.nn"))
    monkeypatch.setitem(sys.modules, "ultralytics.nn.text_model", text_model)
    for name in ("world.pt", "sam.pt", "ViT-B-32.pt"):
        (tmp_path / name).write_bytes(b"weights")
    return module, tmp_path


def test_missing_weights_say_what_to_pass(fake_ultralytics):
    _, folder = fake_ultralytics
    with pytest.raises(MissingDependencyError, match="yolo_weights"):
        UltralyticsDetector(UltralyticsDetectorConfig(yolo_weights=folder / "none.pt"))
    with pytest.raises(MissingDependencyError, match="sam_weights"):
        UltralyticsDetector(UltralyticsDetectorConfig(yolo_weights=folder / "world.pt"))
    with pytest.raises(MissingDependencyError, match="text_encoder"):
        UltralyticsDetector(
            UltralyticsDetectorConfig(
                yolo_weights=folder / "world.pt",
                sam_weights=folder / "sam.pt",
                text_encoder=folder / "missing.pt",
            )
        )


def test_no_text_encoder_is_downloaded_unless_allowed(fake_ultralytics):
    fake, folder = fake_ultralytics
    weights = {"yolo_weights": folder / "world.pt", "sam_weights": folder / "sam.pt"}
    with pytest.raises(MissingDependencyError, match=r"clip-anytorch.*classes_in_checkpoint"):
        UltralyticsDetector(UltralyticsDetectorConfig(**weights))
    assert fake.calls == []  # refused before loading anything
    fake.fail_set_classes = ConnectionError("no route to the CLIP weights")
    with pytest.raises(MissingDependencyError, match="no route to the CLIP weights"):
        UltralyticsDetector(UltralyticsDetectorConfig(**weights, allow_download=True))


def test_detect_through_ultralytics_with_a_local_text_encoder(fake_ultralytics):
    fake, folder = fake_ultralytics
    config = UltralyticsDetectorConfig(
        yolo_weights=folder / "world.pt",
        sam_weights=folder / "sam.pt",
        text_encoder=folder / "ViT-B-32.pt",
        vocabulary=("cup", "drawer_unit"),
    )
    detector = UltralyticsDetector(config)
    assert isinstance(detector, Detector)
    clip_call, set_call = fake.calls[1], fake.calls[2]
    assert clip_call == ("clip", str(folder / "ViT-B-32.pt"), "cpu")
    assert set_call[0] == "set_classes" and set_call[1] == ["cup", "chest of drawers"]
    assert set_call[2].size == str(folder / "ViT-B-32.pt")  # encoded with the given file
    rgb = np.zeros((8, 10, 3), dtype=np.uint8)
    rgb[..., 0] = 200  # red
    detections = detector.detect(rgb)
    predict = next(call for call in fake.calls if call[0] == "predict")
    assert predict[1][0, 0].tolist() == [0, 0, 200]  # ultralytics got BGR
    assert [(d.label, d.score) for d in detections] == [("cup", 0.9), ("drawer_unit", 0.4)]
    assert detections[0].box_xyxy == (2, 1, 6, 4) and detections[0].num_pixels == 12
    with pytest.raises(PerceptionError, match="HxWx3"):
        detector.detect(rgb[..., 0])


def test_a_checkpoint_with_its_classes_needs_no_text_encoder(fake_ultralytics):
    fake, folder = fake_ultralytics
    fake.checkpoint_names = {0: "mug", 1: "chest of drawers"}
    detector = UltralyticsDetector(
        UltralyticsDetectorConfig(
            yolo_weights=folder / "world.pt",
            sam_weights=folder / "sam.pt",
            classes_in_checkpoint=True,
        )
    )
    assert not any(call[0] in ("set_classes", "clip") for call in fake.calls)
    assert detector.labels == ["mug", "drawer_unit"]
    assert [d.label for d in detector.detect(np.zeros((8, 10, 3), np.uint8))] == [
        "mug",
        "drawer_unit",
    ]
    fake.checkpoint_names = {}
    with pytest.raises(PerceptionError, match="no class names"):
        UltralyticsDetector(
            UltralyticsDetectorConfig(
                yolo_weights=folder / "world.pt",
                sam_weights=folder / "sam.pt",
                classes_in_checkpoint=True,
            )
        )
