"""Decoding Spot image responses into the arrays a `Frame` holds.

Colour comes as JPEG or raw RGB/greyscale; depth as uint16 with the source's
`depth_scale` (pixel values per metre; Spot's are millimetres), 0 where nothing was
measured. Intrinsics come from the source's pinhole model, the camera pose from the
shot's transforms snapshot (`frame_name_image_sensor` has OpenCV axes).
"""

from __future__ import annotations

import io

import numpy as np
from bosdyn.api import image_pb2
from numpy.typing import NDArray
from PIL import Image as PILImage

from curiousbot.errors import RobotError
from curiousbot.robots.base import CameraIntrinsics

IMAGE = image_pb2.Image


def _raw(image: image_pb2.Image, dtype: str, channels: int) -> NDArray[np.generic]:
    values = np.frombuffer(image.data, dtype=dtype)
    expected = image.rows * image.cols * channels
    if values.size != expected:
        raise RobotError(
            f"image of {image.cols}x{image.rows}x{channels} has {values.size} values, "
            f"expected {expected}"
        )
    shape = (image.rows, image.cols, channels) if channels > 1 else (image.rows, image.cols)
    return values.reshape(shape)


def decode_rgb(image: image_pb2.Image) -> NDArray[np.uint8]:
    """HxWx3 uint8 from a JPEG or raw colour / greyscale image."""
    if image.format == IMAGE.FORMAT_JPEG:
        decoded = np.asarray(PILImage.open(io.BytesIO(image.data)).convert("RGB"))
        return np.ascontiguousarray(decoded, dtype=np.uint8)
    if image.format != IMAGE.FORMAT_RAW:
        raise RobotError(f"colour image format {IMAGE.Format.Name(image.format)} is not handled")
    if image.pixel_format == IMAGE.PIXEL_FORMAT_RGB_U8:
        return np.array(_raw(image, "u1", 3))
    if image.pixel_format == IMAGE.PIXEL_FORMAT_RGBA_U8:
        return np.array(_raw(image, "u1", 4)[..., :3])
    if image.pixel_format == IMAGE.PIXEL_FORMAT_GREYSCALE_U8:
        gray = _raw(image, "u1", 1)
        return np.repeat(gray[..., None], 3, axis=2).astype(np.uint8)
    raise RobotError(
        f"colour pixel format {IMAGE.PixelFormat.Name(image.pixel_format)} is not handled; "
        "use RGB_U8, RGBA_U8 or GREYSCALE_U8"
    )


def decode_depth_m(image: image_pb2.Image, depth_scale: float) -> NDArray[np.float32]:
    """HxW float32 metres (0 invalid) from a raw uint16 depth image."""
    if image.pixel_format != IMAGE.PIXEL_FORMAT_DEPTH_U16 or image.format != IMAGE.FORMAT_RAW:
        raise RobotError(
            "depth must be raw PIXEL_FORMAT_DEPTH_U16, got "
            f"{IMAGE.Format.Name(image.format)} {IMAGE.PixelFormat.Name(image.pixel_format)}"
        )
    scale = depth_scale if depth_scale > 0 else 1000.0
    return (_raw(image, "<u2", 1).astype(np.float32) / np.float32(scale)).astype(np.float32)


def decode_u16(image: image_pb2.Image) -> NDArray[np.uint16]:
    """HxW uint16 from a raw 16-bit image (the emulator's segmentation)."""
    return np.array(_raw(image, "<u2", 1), dtype=np.uint16)


def intrinsics_of(source: image_pb2.ImageSource) -> CameraIntrinsics:
    """Pinhole intrinsics of a source; `RobotError` for a camera without a pinhole model."""
    if not source.HasField("pinhole"):
        model = source.WhichOneof("camera_models") or "none"
        raise RobotError(
            f"image source {source.name!r} has no pinhole model ({model}); use a rectified "
            "source such as hand_color_image, or a RealSense"
        )
    k = source.pinhole.intrinsics
    return CameraIntrinsics(
        width=int(source.cols),
        height=int(source.rows),
        fx=float(k.focal_length.x),
        fy=float(k.focal_length.y),
        cx=float(k.principal_point.x),
        cy=float(k.principal_point.y),
    )
