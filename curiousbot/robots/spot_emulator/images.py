"""The image service: colour and depth rendered from the sim robot's cameras.

Sources are named as on Spot: the gripper camera gives `hand_color_image` and
`hand_depth_in_hand_color_frame`; the front RealSense that the paper mounts on the body
is served as `frontmount_color_image` and `frontmount_depth_in_color_frame` (on a real
robot, by an image service on the payload computer, or read on the client through
pyrealsense2). Depth is uint16 millimetres (`PIXEL_FORMAT_DEPTH_U16`, depth_scale 1000,
0 where nothing was measured), registered to the colour image, with the colour camera's
pinhole intrinsics. Colour is raw RGB or JPEG. Each response carries a transforms
snapshot with the sensor frame (OpenCV axes) under `body`.

With `segmentation_sources` on, `<camera>_segmentation` sources give the simulator's
segment ids as `PIXEL_FORMAT_GREYSCALE_U16` (id + 1, 0 for none) and the label of each
id in the source's custom parameters: ground truth that no real Spot has, for the
simulated detector only.
"""

from __future__ import annotations

import io
import logging
import time
from dataclasses import dataclass

import grpc
import numpy as np
from bosdyn.api import image_pb2, image_service_pb2_grpc, service_customization_pb2
from bosdyn.client.frame_helpers import BODY_FRAME_NAME, add_edge_to_tree
from bosdyn.client.server_util import ResponseContext
from bosdyn.util import seconds_to_timestamp
from PIL import Image as PILImage

from curiousbot.robots.base import CameraIntrinsics, Frame, Matrix4
from curiousbot.robots.sim import SimRobot
from curiousbot.robots.spot.frames import proto_from_matrix
from curiousbot.robots.spot_emulator.sim_worker import SimWorker, body_in_odom
from curiousbot.robots.spot_emulator.state import body_frame_tree

log = logging.getLogger(__name__)
IMAGE = image_pb2.Image
SOURCE = image_pb2.ImageSource
RESPONSE = image_pb2.ImageResponse
DEPTH_SCALE = 1000.0  # pixel value per metre
LABEL_PREFIX = "label_"


@dataclass(frozen=True)
class CameraSources:
    """The image source names of one sim camera, and its sensor frame."""

    camera: str  # the SimRobot camera name
    color: str
    depth: str
    segmentation: str
    sensor_frame: str


CAMERAS = (
    CameraSources(
        "front",
        "frontmount_color_image",
        "frontmount_depth_in_color_frame",
        "frontmount_segmentation",
        "frontmount_color_image_sensor",
    ),
    CameraSources(
        "hand",
        "hand_color_image",
        "hand_depth_in_hand_color_frame",
        "hand_segmentation",
        "hand_color_image_sensor",
    ),
)


@dataclass(frozen=True)
class _Capture:
    frame: Frame
    odom_T_body: Matrix4
    wall_time_s: float


def _pinhole(intrinsics: CameraIntrinsics, source: image_pb2.ImageSource) -> None:
    model = source.pinhole.intrinsics
    model.focal_length.x, model.focal_length.y = intrinsics.fx, intrinsics.fy
    model.principal_point.x, model.principal_point.y = intrinsics.cx, intrinsics.cy


def _encode_color(
    rgb: np.ndarray, request: image_pb2.ImageRequest, quality: int
) -> image_pb2.Image:
    image = IMAGE(rows=rgb.shape[0], cols=rgb.shape[1], pixel_format=IMAGE.PIXEL_FORMAT_RGB_U8)
    if request.image_format == IMAGE.FORMAT_RAW:
        image.format = IMAGE.FORMAT_RAW
        image.data = np.ascontiguousarray(rgb).tobytes()
        return image
    buffer = io.BytesIO()
    chosen = int(request.quality_percent) if request.quality_percent > 0 else quality
    PILImage.fromarray(rgb).save(buffer, format="JPEG", quality=max(1, min(100, chosen)))
    image.format = IMAGE.FORMAT_JPEG
    image.data = buffer.getvalue()
    return image


def _encode_u16(values: np.ndarray, pixel_format: int) -> image_pb2.Image:
    image = IMAGE(rows=values.shape[0], cols=values.shape[1], format=IMAGE.FORMAT_RAW)
    image.pixel_format = pixel_format
    image.data = np.ascontiguousarray(values.astype("<u2")).tobytes()
    return image


def depth_to_u16(depth_m: np.ndarray) -> np.ndarray:
    """Metres (0 invalid) to uint16 millimetres (0 invalid, saturating at 65.535 m)."""
    millimetres = np.rint(np.nan_to_num(depth_m, nan=0.0, posinf=0.0) * DEPTH_SCALE)
    return np.clip(millimetres, 0, 65535).astype(np.uint16)


class ImageServicer(image_service_pb2_grpc.ImageServiceServicer):
    def __init__(
        self,
        worker: SimWorker,
        cameras: list[str],
        width: int,
        height: int,
        jpeg_quality: int,
        segmentation: bool,
    ) -> None:
        self._worker = worker
        self._cameras = [c for c in CAMERAS if c.camera in cameras]
        self._width, self._height = width, height
        self._quality = jpeg_quality
        self._segmentation = segmentation
        self._intrinsics = worker.call(
            lambda robot: {
                c.camera: robot.world.intrinsics(robot_camera(c.camera), width, height)
                for c in self._cameras
            }
        )
        self._labels = worker.call(lambda robot: dict(robot.world.segment_labels))
        self._sources: dict[str, tuple[CameraSources, str]] = {}
        for camera in self._cameras:
            self._sources[camera.color] = (camera, "color")
            self._sources[camera.depth] = (camera, "depth")
            if segmentation:
                self._sources[camera.segmentation] = (camera, "segmentation")

    def source(self, name: str) -> image_pb2.ImageSource:
        camera, kind = self._sources[name]
        source = SOURCE(name=name, rows=self._height, cols=self._width)
        _pinhole(self._intrinsics[camera.camera], source)
        if kind == "color":
            source.image_type = SOURCE.IMAGE_TYPE_VISUAL
            source.pixel_formats.append(IMAGE.PIXEL_FORMAT_RGB_U8)
            source.image_formats.extend([IMAGE.FORMAT_JPEG, IMAGE.FORMAT_RAW])
        elif kind == "depth":
            source.image_type = SOURCE.IMAGE_TYPE_DEPTH
            source.depth_scale = DEPTH_SCALE
            source.pixel_formats.append(IMAGE.PIXEL_FORMAT_DEPTH_U16)
            source.image_formats.append(IMAGE.FORMAT_RAW)
        else:
            source.image_type = SOURCE.IMAGE_TYPE_UNKNOWN
            source.pixel_formats.append(IMAGE.PIXEL_FORMAT_GREYSCALE_U16)
            source.image_formats.append(IMAGE.FORMAT_RAW)
            specs = source.custom_params.specs
            for segment_id, label in sorted(self._labels.items()):
                spec = service_customization_pb2.StringParam.Spec(default_value=label)
                specs[f"{LABEL_PREFIX}{segment_id + 1}"].spec.string_spec.CopyFrom(spec)
        return source

    def ListImageSources(
        self, request: image_pb2.ListImageSourcesRequest, context: grpc.ServicerContext
    ) -> image_pb2.ListImageSourcesResponse:
        response = image_pb2.ListImageSourcesResponse()
        with ResponseContext(response, request):
            response.image_sources.extend(self.source(name) for name in self._sources)
        return response

    def GetImage(
        self, request: image_pb2.GetImageRequest, context: grpc.ServicerContext
    ) -> image_pb2.GetImageResponse:
        response = image_pb2.GetImageResponse()
        with ResponseContext(response, request):
            cameras = {
                self._sources[r.image_source_name][0].camera
                for r in request.image_requests
                if r.image_source_name in self._sources
            }
            captures = self._worker.call(lambda robot: _capture(robot, cameras))
            for image_request in request.image_requests:
                response.image_responses.append(self._respond(image_request, captures))
        return response

    def _respond(
        self, request: image_pb2.ImageRequest, captures: dict[str, _Capture]
    ) -> image_pb2.ImageResponse:
        out = RESPONSE()
        if request.image_source_name not in self._sources:
            out.status = RESPONSE.STATUS_UNKNOWN_CAMERA
            out.source.name = request.image_source_name
            return out
        camera, kind = self._sources[request.image_source_name]
        out.source.CopyFrom(self.source(request.image_source_name))
        if request.resize_ratio not in (0.0, 1.0):
            out.status = RESPONSE.STATUS_UNSUPPORTED_RESIZE_RATIO_REQUESTED
            return out
        wanted = request.pixel_format
        allowed = {
            "color": (IMAGE.PIXEL_FORMAT_RGB_U8,),
            "depth": (IMAGE.PIXEL_FORMAT_DEPTH_U16,),
            "segmentation": (IMAGE.PIXEL_FORMAT_GREYSCALE_U16,),
        }[kind]
        if wanted not in (IMAGE.PIXEL_FORMAT_UNKNOWN, *allowed):
            out.status = RESPONSE.STATUS_UNSUPPORTED_PIXEL_FORMAT_REQUESTED
            return out
        if kind != "color" and request.image_format == IMAGE.FORMAT_JPEG:
            out.status = RESPONSE.STATUS_UNSUPPORTED_IMAGE_FORMAT_REQUESTED
            return out
        capture = captures[camera.camera]
        frame = capture.frame
        if kind == "color":
            out.shot.image.CopyFrom(_encode_color(frame.rgb, request, self._quality))
        elif kind == "depth":
            depth = depth_to_u16(frame.depth_m)
            out.shot.image.CopyFrom(_encode_u16(depth, IMAGE.PIXEL_FORMAT_DEPTH_U16))
        else:
            segmentation = np.zeros(frame.depth_m.shape, dtype=np.int64)
            ids = _segment_ids(frame)
            if ids is not None:
                segmentation = np.asarray(ids, dtype=np.int64) + 1
            values = np.clip(segmentation, 0, 65535)
            out.shot.image.CopyFrom(_encode_u16(values, IMAGE.PIXEL_FORMAT_GREYSCALE_U16))
        out.shot.acquisition_time.CopyFrom(seconds_to_timestamp(capture.wall_time_s))
        out.shot.frame_name_image_sensor = camera.sensor_frame
        edges = body_frame_tree(capture.odom_T_body)
        body_T_sensor = np.linalg.inv(capture.odom_T_body) @ frame.world_T_camera_odom
        add_edge_to_tree(
            edges, proto_from_matrix(body_T_sensor), BODY_FRAME_NAME, camera.sensor_frame
        )
        for child, edge in edges.items():
            out.shot.transforms_snapshot.child_to_parent_edge_map[child].CopyFrom(edge)
        out.status = RESPONSE.STATUS_OK
        return out


def _segment_ids(frame: Frame) -> np.ndarray | None:
    """The sim frame's segment ids (on `Frame` itself, or on its sim truth)."""
    ids = getattr(frame, "segmentation", None)
    if ids is None:
        ids = getattr(getattr(frame, "truth", None), "segmentation", None)
    return None if ids is None else np.asarray(ids)


def robot_camera(camera: str) -> str:
    """The MuJoCo camera name of a `SimRobot` camera."""
    from curiousbot.robots.sim.robot import CAMERAS as SIM_CAMERAS

    return SIM_CAMERAS[camera]


def _capture(robot: SimRobot, cameras: set[str]) -> dict[str, _Capture]:
    """Render each camera once (colour, depth and segmentation come from one render)."""
    out: dict[str, _Capture] = {}
    for camera in sorted(cameras):
        frame = robot.observe(camera)
        out[camera] = _Capture(frame, body_in_odom(robot), time.time())
    return out
