"""A small textured MuJoCo room and a camera driven through it: test data for SLAM.

The camera rides on a mocap "base" at a fixed height and pitch, like a robot's body
camera. Frames are rendered from pixels (RGB + depth); the odometry pose drifts the way
a wheeled/legged base drifts (scale error and heading bias per metre traveled, plus
random walk), so SLAM has something to correct. Kept in tests/ because library code
under curiousbot/slam must never touch MuJoCo.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from curiousbot.robots.base import CameraIntrinsics, Frame, SE2Pose
from curiousbot.robots.sim.truth import SimTruth

CAMERA_HEIGHT_M = 0.9
CAMERA_PITCH_DOWN_RAD = math.radians(15.0)
# MuJoCo cameras look along -z with y up; OpenCV cameras look along +z with y down.
MJ_T_CV = np.diag([1.0, -1.0, -1.0, 1.0])


def _room_xml(rng: np.random.Generator, width: int, height: int, fovy_deg: float) -> str:
    boxes = []
    for i in range(14):
        x, y = rng.uniform(-2.3, 2.3), rng.uniform(-1.8, 1.8)
        if abs(x) < 0.8 and abs(y) < 0.8:  # keep the middle free for the camera
            x += 1.6 * np.sign(x or 1.0)
        sx, sy, sz = rng.uniform(0.08, 0.35, size=3)
        rgb = " ".join(f"{c:.2f}" for c in rng.uniform(0.1, 0.9, size=3))
        yaw = rng.uniform(0, 180)
        mat = f"box{i % 3}"
        boxes.append(
            f'<geom type="box" pos="{x:.3f} {y:.3f} {sz:.3f}" size="{sx:.3f} {sy:.3f} {sz:.3f}"'
            f' euler="0 0 {yaw:.1f}" rgba="{rgb} 1" material="{mat}"/>'
        )
    return f"""
<mujoco model="slam_room">
  <visual>
    <global offwidth="{width}" offheight="{height}"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.5 0.5 0.5" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
  </visual>
  <asset>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.55 0.45 0.35"
             rgb2="0.35 0.3 0.25" mark="random" random="0.15" markrgb="0.9 0.9 0.9"
             width="512" height="512"/>
    <material name="floor" texture="floor" texrepeat="6 6"/>
    <texture name="wall" type="2d" builtin="gradient" rgb1="0.8 0.8 0.75" rgb2="0.4 0.45 0.5"
             mark="random" random="0.08" markrgb="0.1 0.1 0.1" width="512" height="512"/>
    <material name="wall" texture="wall" texrepeat="3 2"/>
    <texture name="box0" type="2d" builtin="checker" rgb1="0.9 0.2 0.2" rgb2="0.2 0.2 0.8"
             width="64" height="64"/>
    <material name="box0" texture="box0" texrepeat="2 2"/>
    <texture name="box1" type="2d" builtin="flat" rgb1="0.8 0.8 0.2" mark="random"
             random="0.2" markrgb="0 0 0" width="128" height="128"/>
    <material name="box1" texture="box1"/>
    <texture name="box2" type="2d" builtin="gradient" rgb1="0.2 0.7 0.3" rgb2="0.9 0.9 0.9"
             width="64" height="64"/>
    <material name="box2" texture="box2"/>
  </asset>
  <worldbody>
    <geom type="plane" size="3 2.5 0.1" material="floor"/>
    <geom type="box" pos="0 2.5 1.25" size="3 0.05 1.25" material="wall"/>
    <geom type="box" pos="0 -2.5 1.25" size="3 0.05 1.25" material="wall"/>
    <geom type="box" pos="3 0 1.25" size="0.05 2.5 1.25" material="wall"/>
    <geom type="box" pos="-3 0 1.25" size="0.05 2.5 1.25" material="wall"/>
    {"".join(boxes)}
    <body name="base" mocap="true" pos="0 0 0">
      <camera name="cam" pos="0 0 {CAMERA_HEIGHT_M}" fovy="{fovy_deg}"
              xyaxes="0 -1 0 {math.sin(CAMERA_PITCH_DOWN_RAD):.5f} 0
                      {math.cos(CAMERA_PITCH_DOWN_RAD):.5f}"/>
    </body>
  </worldbody>
</mujoco>
"""


@dataclass(frozen=True)
class DriftModel:
    """Odometry error per metre / radian traveled (a base's typical systematic + random)."""

    scale_error: float = 0.03  # fraction of distance
    yaw_bias_rad_per_m: float = math.radians(1.5)
    yaw_noise_rad_per_rad: float = 0.02
    xy_noise_m_per_m: float = 0.01


class SyntheticRoom:
    """Renders RGB-D frames of a fixed room from planar base poses."""

    def __init__(
        self, seed: int = 0, width: int = 320, height: int = 240, fovy_deg: float = 58.0
    ) -> None:
        rng = np.random.default_rng(seed)
        self.model = mujoco.MjModel.from_xml_string(_room_xml(rng, width, height, fovy_deg))
        self.data = mujoco.MjData(self.model)
        self.renderer = mujoco.Renderer(self.model, height=height, width=width)
        fy = (height / 2.0) / math.tan(math.radians(fovy_deg) / 2.0)
        self.intrinsics = CameraIntrinsics(
            width, height, fy, fy, (width - 1) / 2.0, (height - 1) / 2.0
        )
        self.camera_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, "cam")

    def base_T_camera(self) -> NDArray[np.float64]:
        """The OpenCV camera pose on the base (read with the base at the origin)."""
        self.data.mocap_pos[0] = 0.0
        self.data.mocap_quat[0] = [1.0, 0.0, 0.0, 0.0]
        mujoco.mj_forward(self.model, self.data)
        out = np.eye(4)
        out[:3, :3] = self.data.cam_xmat[self.camera_id].reshape(3, 3)
        out[:3, 3] = self.data.cam_xpos[self.camera_id]
        return out @ MJ_T_CV

    def render(self, base: SE2Pose) -> tuple[NDArray[np.uint8], NDArray[np.float32]]:
        self.data.mocap_pos[0] = [base.x, base.y, 0.0]
        self.data.mocap_quat[0] = [math.cos(base.yaw / 2), 0.0, 0.0, math.sin(base.yaw / 2)]
        mujoco.mj_forward(self.model, self.data)
        self.renderer.update_scene(self.data, camera="cam")
        rgb = self.renderer.render().copy()
        self.renderer.enable_depth_rendering()
        depth = self.renderer.render().astype(np.float32)
        self.renderer.disable_depth_rendering()
        depth[(depth > 8.0) | ~np.isfinite(depth)] = 0.0
        return rgb, depth

    def close(self) -> None:
        self.renderer.close()


def exploration_path(n_frames: int, step_m: float = 0.04) -> list[SE2Pose]:
    """Base poses like an exploring robot: drive, turn on the spot, look around, come back."""
    poses = [SE2Pose(0.0, 0.0, 0.0)]
    # segments of (forward metres, turn radians)
    pattern = [
        (0.8, 0.0),
        (0.0, math.pi / 2),
        (0.6, 0.0),
        (0.0, math.pi / 2),
        (1.2, 0.0),
        (0.0, math.pi / 2),
        (0.6, 0.0),
        (0.0, math.pi / 2),
        (0.4, 0.0),
        (0.0, -0.8),
    ]
    turn_step = step_m / 0.25  # rad per frame while turning (about 9 degrees)
    while len(poses) < n_frames:
        for forward, turn in pattern:
            p = poses[-1]
            steps = max(1, round(abs(forward) / step_m)) if forward else 0
            for _ in range(steps):
                p = SE2Pose(p.x + step_m * math.cos(p.yaw), p.y + step_m * math.sin(p.yaw), p.yaw)
                poses.append(p)
            steps = max(1, round(abs(turn) / turn_step)) if turn else 0
            for _ in range(steps):
                p = SE2Pose(p.x, p.y, p.yaw + turn / steps)
                poses.append(p)
    return poses[:n_frames]


def drifted_odometry(
    true_path: list[SE2Pose], drift: DriftModel, rng: np.random.Generator
) -> list[SE2Pose]:
    """Integrate noisy increments of `true_path`; the first pose is exact (start is known)."""
    odom = [true_path[0]]
    for prev, cur in itertools.pairwise(true_path):
        # increment in the previous base frame
        c, s = math.cos(prev.yaw), math.sin(prev.yaw)
        dx, dy = cur.x - prev.x, cur.y - prev.y
        fx, fy = c * dx + s * dy, -s * dx + c * dy
        dyaw = math.remainder(cur.yaw - prev.yaw, math.tau)
        dist = math.hypot(fx, fy)
        fx *= 1.0 + drift.scale_error
        fy *= 1.0 + drift.scale_error
        fx += rng.normal(0.0, drift.xy_noise_m_per_m * dist)
        fy += rng.normal(0.0, drift.xy_noise_m_per_m * dist)
        dyaw += drift.yaw_bias_rad_per_m * dist
        dyaw += rng.normal(0.0, drift.yaw_noise_rad_per_rad * abs(dyaw) + 1e-5)
        o = odom[-1]
        co, so = math.cos(o.yaw), math.sin(o.yaw)
        odom.append(SE2Pose(o.x + co * fx - so * fy, o.y + so * fx + co * fy, o.yaw + dyaw))
    return odom


def frames(
    room: SyntheticRoom,
    n_frames: int,
    seed: int = 0,
    drift: DriftModel | None = None,
    depth_noise_m_at_1m: float = 0.002,
    dt_s: float = 0.2,
) -> Iterator[Frame]:
    """Yield frames along an exploration path, with drifting odometry and noisy depth."""
    rng = np.random.default_rng(seed)
    true_path = exploration_path(n_frames)
    odom_path = drifted_odometry(true_path, drift or DriftModel(), rng)
    base_T_camera = room.base_T_camera()
    for i, (true_base, odom_base) in enumerate(zip(true_path, odom_path, strict=True)):
        rgb, depth = room.render(true_base)
        valid = depth > 0
        # depth noise grows with the square of the distance, like a stereo sensor
        noise = rng.normal(0.0, 1.0, size=depth.shape) * depth_noise_m_at_1m * depth**2
        depth = np.where(valid, depth + noise, 0.0).astype(np.float32)
        yield Frame(
            rgb=rgb,
            depth_m=depth,
            intrinsics=room.intrinsics,
            t=i * dt_s,
            world_T_camera_odom=odom_base.matrix() @ base_T_camera,
            truth=SimTruth(world_T_camera_true=true_base.matrix() @ base_T_camera),
        )
