"""Named detectors and pose estimators: the built-in ones and those a robot backend adds.

The configuration names its detector (`detector.name`) and its pose estimator
(`slam.estimator`); a `Components` value says what each name builds. Built in: the
`ultralytics` detector (YOLO-World + SAM) and the `odometry` and `rgbd` estimators. What
only one backend can supply (the simulator's detector reads its segmentation, its
`ground_truth` estimator its true camera pose) that backend exports as a `Components`
value (`curiousbot.robots.sim.SIM_COMPONENTS`); whoever builds the pipeline for that
backend merges it in (`BUILTIN | SIM_COMPONENTS`), so robot-agnostic code never imports a
backend.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydantic import BaseModel

from curiousbot.errors import ConfigError
from curiousbot.perception import Detector, UltralyticsDetector, UltralyticsDetectorConfig
from curiousbot.slam import PoseEstimator, SlamConfig, make_pose_estimator


@dataclass(frozen=True)
class DetectorSpec:
    """A detector by name: the pydantic model of its settings and how to build it."""

    config: type[BaseModel]
    build: Callable[[Any, np.random.Generator], Detector]  # (validated settings, rng)
    summary: str = ""


PoseEstimatorBuilder = Callable[[SlamConfig], PoseEstimator]


@dataclass(frozen=True)
class Components:
    """Detectors and pose estimators by name; `a | b` has both, `b` winning on a clash."""

    detectors: Mapping[str, DetectorSpec] = field(default_factory=dict)
    pose_estimators: Mapping[str, PoseEstimatorBuilder] = field(default_factory=dict)

    def __or__(self, other: Components) -> Components:
        return Components(
            {**self.detectors, **other.detectors},
            {**self.pose_estimators, **other.pose_estimators},
        )

    def detector(self, name: str) -> DetectorSpec:
        """The detector called `name`, or `ConfigError` listing the available ones."""
        if name not in self.detectors:
            hint = "" if "sim" in self.detectors else " (the simulator backend adds 'sim')"
            valid = ", ".join(self.detectors) or "none"
            raise ConfigError(f"unknown detector {name!r}; valid: {valid}{hint}")
        return self.detectors[name]

    def build_detector(
        self, name: str, settings: Mapping[str, Any], rng: np.random.Generator
    ) -> Detector:
        spec = self.detector(name)
        return spec.build(spec.config.model_validate(dict(settings)), rng)

    def build_pose_estimator(self, config: SlamConfig) -> PoseEstimator:
        """The estimator `config.estimator` names: a backend's own, else a built-in one."""
        build = self.pose_estimators.get(config.estimator)
        return build(config) if build is not None else make_pose_estimator(config)


BUILTIN = Components(
    detectors={
        "ultralytics": DetectorSpec(
            UltralyticsDetectorConfig,
            lambda config, rng: UltralyticsDetector(config),
            "YOLO-World boxes and SAM masks (the paper's; extra curiousbot[yolo], weight files)",
        )
    }
)
"""What every robot can use."""
