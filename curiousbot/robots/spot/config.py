"""Settings of the Spot backend (pydantic; SI units)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field


class SpotCamera(BaseModel):
    """Where one camera's frames come from.

    `image_service`: a colour source and a depth source registered to it (same size,
    the colour camera's intrinsics) from the robot's image services. `realsense`: an
    Intel RealSense on the client through pyrealsense2, mounted at `body_T_camera`
    (row-major 4x4, OpenCV camera axes) that you calibrated.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)
    source: Literal["image_service", "realsense"] = "image_service"
    color_source: str = ""
    depth_source: str = ""
    body_T_camera: tuple[float, ...] = ()  # 16 values, realsense only
    serial_number: str = ""  # realsense only; empty = the first device
    width: int = Field(640, ge=16)  # realsense only
    height: int = Field(480, ge=16)
    fps: int = Field(30, ge=1)


def _default_cameras() -> dict[str, SpotCamera]:
    return {
        "front": SpotCamera(
            color_source="frontmount_color_image", depth_source="frontmount_depth_in_color_frame"
        ),
        "hand": SpotCamera(
            color_source="hand_color_image", depth_source="hand_depth_in_hand_color_frame"
        ),
    }


class SpotConfig(BaseModel):
    """Everything `SpotRobot` needs beyond the address and the credentials."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    client_name: str = "curiousbot"
    cameras: dict[str, SpotCamera] = Field(default_factory=_default_cameras)
    color_format: Literal["jpeg", "raw"] = "jpeg"
    jpeg_quality: int = Field(90, ge=1, le=100)
    tool_offset_m: float = 0.0  # the gripper point ahead of Spot's hand frame, along its x
    gripper_open_width_m: float = Field(0.15, gt=0.0)  # finger gap at 100 % open
    base_tolerance_m: float = Field(0.05, gt=0.0)  # move_base succeeds this close
    base_yaw_tolerance_rad: float = Field(0.1, gt=0.0)
    arm_tolerance_m: float = Field(0.03, gt=0.0)  # move_arm succeeds this close
    arm_orientation_tolerance_rad: float = Field(0.15, gt=0.0)
    arm_move_s: float = Field(2.0, gt=0.0)  # the duration asked for a Cartesian arm move
    feedback_period_s: float = Field(0.05, gt=0.0)  # how often command feedback is polled
    time_sync_timeout_s: float = Field(10.0, gt=0.0)
    power_timeout_s: float = Field(30.0, gt=0.0)
    body_timeout_s: float = Field(15.0, gt=0.0)  # stand, sit, stow
    gripper_timeout_s: float = Field(5.0, gt=0.0)
    rpc_timeout_s: float = Field(10.0, gt=0.0)
