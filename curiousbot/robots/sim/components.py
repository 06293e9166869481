"""What the simulator supplies to the pipeline beyond the `Robot`: its detector (`sim`) and
its ground-truth pose estimator (`ground_truth`), both reading a frame's `SimTruth`."""

from __future__ import annotations

from curiousbot.components import Components, DetectorSpec
from curiousbot.robots.sim.detector import SimDetector, SimDetectorConfig
from curiousbot.robots.sim.true_pose import TruePoseEstimator

SIM_COMPONENTS = Components(
    detectors={
        "sim": DetectorSpec(
            SimDetectorConfig,
            lambda config, rng: SimDetector(config, rng),
            "detections from the rendered segmentation with an open-vocabulary noise model",
        )
    },
    pose_estimators={"ground_truth": TruePoseEstimator},
)
