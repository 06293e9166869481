"""Perception and graph construction: detections -> 3-D object nodes -> relations."""

from curiousbot.geometry import voxel_downsample
from curiousbot.perception.backproject import BackprojectionConfig, backproject
from curiousbot.perception.constructor import (
    GraphConstructor,
    GraphConstructorConfig,
    SpaceMap,
    UpdateStats,
)
from curiousbot.perception.detection import Detection, Detector, keep_confident, mask_box
from curiousbot.perception.errors import PerceptionError
from curiousbot.perception.observation import Observation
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
    "Observation",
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
