"""An Intel RealSense mounted on the robot, read on the client through pyrealsense2.

The paper mounts a RealSense on Spot. Its frames come straight from the camera (colour,
and depth aligned to colour) and its pose is the body pose from the robot state times the
`body_T_camera` you calibrated (docs/spot.md). pyrealsense2 is optional: without it, or
without a device, `RealSenseCamera` raises `MissingDependencyError` / `RobotError` saying so.
"""

from __future__ import annotations

import contextlib
import logging
from typing import Any

import numpy as np
from numpy.typing import NDArray

from curiousbot.errors import MissingDependencyError, RobotError
from curiousbot.robots.base import CameraIntrinsics, Matrix4
from curiousbot.robots.spot.config import SpotCamera

log = logging.getLogger(__name__)


def body_T_camera_of(camera: SpotCamera, name: str) -> Matrix4:
    values = np.asarray(camera.body_T_camera, dtype=np.float64)
    if values.size != 16:
        raise RobotError(
            f"camera {name!r}: body_T_camera needs 16 numbers (a row-major 4x4 extrinsic "
            f"calibration), got {values.size}"
        )
    pose = values.reshape(4, 4)
    if not np.allclose(pose[:3, :3].T @ pose[:3, :3], np.eye(3), atol=1e-4):
        raise RobotError(f"camera {name!r}: body_T_camera's rotation is not orthonormal")
    return pose


class RealSenseCamera:
    """A started RealSense pipeline: `capture()` -> (rgb, depth_m, intrinsics)."""

    def __init__(self, camera: SpotCamera, name: str) -> None:
        try:
            import pyrealsense2 as rs  # type: ignore[import-not-found]
        except ImportError:
            raise MissingDependencyError(
                f"pyrealsense2 for camera {name!r}",
                "pip install pyrealsense2 (and plug in the RealSense), or set the camera's "
                "source to image_service",
            ) from None
        self.body_T_camera = body_T_camera_of(camera, name)
        self._rs: Any = rs
        self._pipeline = rs.pipeline()
        stream = rs.config()
        if camera.serial_number:
            stream.enable_device(camera.serial_number)
        stream.enable_stream(
            rs.stream.color, camera.width, camera.height, rs.format.rgb8, camera.fps
        )
        stream.enable_stream(
            rs.stream.depth, camera.width, camera.height, rs.format.z16, camera.fps
        )
        try:
            profile = self._pipeline.start(stream)
        except RuntimeError as exc:
            raise RobotError(f"camera {name!r}: cannot start the RealSense ({exc})") from None
        self._depth_scale = float(profile.get_device().first_depth_sensor().get_depth_scale())
        self._align = rs.align(rs.stream.color)
        color = profile.get_stream(rs.stream.color).as_video_stream_profile().get_intrinsics()
        self.intrinsics = CameraIntrinsics(
            color.width, color.height, color.fx, color.fy, color.ppx, color.ppy
        )
        log.info(
            "RealSense %s started (%dx%d)", camera.serial_number or "", color.width, color.height
        )

    def capture(self) -> tuple[NDArray[np.uint8], NDArray[np.float32]]:
        frames = self._align.process(self._pipeline.wait_for_frames())
        color, depth = frames.get_color_frame(), frames.get_depth_frame()
        if not color or not depth:
            raise RobotError("the RealSense returned no colour or depth frame")
        rgb = np.asanyarray(color.get_data()).astype(np.uint8)
        depth_m = np.asanyarray(depth.get_data()).astype(np.float32) * np.float32(self._depth_scale)
        return rgb, depth_m

    def close(self) -> None:
        with contextlib.suppress(RuntimeError):
            self._pipeline.stop()
