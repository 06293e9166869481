"""The emulator's ground truth for the simulated detector, read through the SDK.

A real Spot has no segmentation; the emulator serves the simulator's as extra image
sources (`frontmount_segmentation`, `hand_segmentation`: segment id + 1 per pixel, the
label of each id in the source's custom parameters). `connect_to_emulator` asks for
them with every frame and attaches them as the frame's sim-only fields, so the
simulated detector can run on frames that came over gRPC. Everything else in the frame
(colour, depth, intrinsics, pose) is what any Spot program would get.
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from bosdyn.api import image_pb2

from curiousbot.errors import RobotError
from curiousbot.robots.base import Frame
from curiousbot.robots.spot import SpotConfig, SpotRobot, connect
from curiousbot.robots.spot.images import decode_u16
from curiousbot.robots.spot_emulator.images import CAMERAS, LABEL_PREFIX

SEGMENTATION_SOURCES = {camera.camera: (camera.segmentation,) for camera in CAMERAS}


def segment_labels(source: image_pb2.ImageSource) -> dict[int, str]:
    """Segment id -> label from a segmentation source's custom parameter specs."""
    labels: dict[int, str] = {}
    for key, child in source.custom_params.specs.items():
        if key.startswith(LABEL_PREFIX):
            labels[int(key.removeprefix(LABEL_PREFIX)) - 1] = child.spec.string_spec.default_value
    return labels


def attach_segmentation(frame: Frame, extras: Mapping[str, image_pb2.ImageResponse]) -> Frame:
    """`frame` with the segmentation and labels of the emulator's segmentation response."""
    response = next((r for name, r in extras.items() if name.endswith("_segmentation")), None)
    if response is None:
        return frame
    ids = decode_u16(response.shot.image).astype(np.int32) - 1
    if ids.shape != frame.depth_m.shape:
        raise RobotError(f"segmentation {ids.shape} does not match the frame {frame.depth_m.shape}")
    labels = segment_labels(response.source)
    names = {f.name for f in dataclasses.fields(frame)}
    if "truth" in names:  # the sim backend's `SimTruth` on `Frame.truth`
        sim_truth = importlib.import_module("curiousbot.robots.sim.truth")
        truth = sim_truth.SimTruth(segmentation=ids, segment_labels=labels)
        return dataclasses.replace(frame, truth=truth)  # type: ignore[call-arg]
    if "segmentation" not in names:
        raise RobotError("this Frame has no place for segmentation; update attach_segmentation")
    return dataclasses.replace(frame, segmentation=ids, segment_labels=labels)  # type: ignore[call-arg]


def connect_to_emulator(
    port: int,
    ca_file: str | Path,
    username: str | None = None,
    password: str | None = None,
    config: SpotConfig | None = None,
) -> SpotRobot:
    """A `SpotRobot` on the emulator at 127.0.0.1:`port` whose frames carry sim truth."""
    return connect(
        "127.0.0.1",
        port,
        ca_file,
        username,
        password,
        config=config,
        frame_hook=attach_segmentation,
        extra_sources=SEGMENTATION_SOURCES,
    )
