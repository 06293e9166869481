"""Perception and graph construction: detections -> 3-D object nodes -> relations."""

from curiousbot.perception.backproject import BackprojectionConfig, backproject, voxel_downsample
from curiousbot.perception.constructor import (
    GraphConstructor,
    GraphConstructorConfig,
    SpaceMap,
    UpdateStats,
)
from curiousbot.perception.detection import Detection, Detector, keep_confident, mask_box
from curiousbot.perception.errors import PerceptionError
from curiousbot.perception.relations import SKILL_RELATIONS, RelationConfig
from curiousbot.perception.ultralytics_detector import (
    UltralyticsDetector,
    UltralyticsDetectorConfig,
)

__all__ = [
    "SKILL_RELATIONS",
    "BackprojectionConfig",
    "Detection",
    "Detector",
    "GraphConstructor",
    "GraphConstructorConfig",
    "PerceptionError",
    "RelationConfig",
    "SpaceMap",
    "UltralyticsDetector",
    "UltralyticsDetectorConfig",
    "UpdateStats",
    "backproject",
    "keep_confident",
    "mask_box",
    "voxel_downsample",
]
