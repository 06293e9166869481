"""Synthetic RGB-D frames for perception tests: a numpy ray caster of axis-aligned boxes.

Each box belongs to a segment (an object or a part) with a label; the room's floor and
walls are boxes of segment -1. Depth is camera z (metres), like the simulator's.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from camera_poses import look_at

from curiousbot.robots.base import CameraIntrinsics, Frame
from curiousbot.robots.sim.truth import SimTruth


@dataclass
class Box:
    segment: int
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]


@dataclass
class BoxScene:
    """Boxes in a room [0, size]; `labels` maps segment id -> label."""

    size: tuple[float, float, float] = (3.0, 4.0, 2.0)
    boxes: list[Box] = field(default_factory=list)
    labels: dict[int, str] = field(default_factory=dict)

    def add(self, segment: int, label: str, lo, hi) -> BoxScene:
        self.boxes.append(Box(segment, tuple(lo), tuple(hi)))
        self.labels[segment] = label
        return self

    def remove(self, segment: int) -> BoxScene:
        self.boxes = [b for b in self.boxes if b.segment != segment]
        return self

    def room_boxes(self) -> list[Box]:
        x, y, z = self.size
        t = 0.1
        return [
            Box(-1, (-t, -t, -t), (x + t, y + t, 0.0)),  # floor
            Box(-1, (-t, -t, z), (x + t, y + t, z + t)),  # ceiling
            Box(-1, (-t, -t, 0.0), (0.0, y + t, z)),  # walls
            Box(-1, (x, -t, 0.0), (x + t, y + t, z)),
            Box(-1, (-t, -t, 0.0), (x + t, 0.0, z)),
            Box(-1, (-t, y, 0.0), (x + t, y + t, z)),
        ]

    def render(
        self, world_T_camera: np.ndarray, intrinsics: CameraIntrinsics, t: float = 0.0
    ) -> Frame:
        h, w = intrinsics.height, intrinsics.width
        u, v = np.meshgrid(np.arange(w), np.arange(h))
        rays_cam = np.stack(
            [
                (u - intrinsics.cx) / intrinsics.fx,
                (v - intrinsics.cy) / intrinsics.fy,
                np.ones_like(u, float),
            ],
            -1,
        )
        rays = rays_cam.reshape(-1, 3) @ world_T_camera[:3, :3].T
        origin = world_T_camera[:3, 3]
        best = np.full(len(rays), np.inf)
        segment = np.full(len(rays), -1, dtype=np.int32)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / rays
            for box in [*self.room_boxes(), *self.boxes]:
                t0 = (np.asarray(box.lo) - origin) * inv
                t1 = (np.asarray(box.hi) - origin) * inv
                near = np.nanmax(np.minimum(t0, t1), axis=1)
                far = np.nanmin(np.maximum(t0, t1), axis=1)
                hit = (far >= np.maximum(near, 0.0)) & (near > 1e-6) & (near < best)
                best[hit] = near[hit]
                segment[hit] = box.segment
        depth = np.where(np.isfinite(best), best, 0.0).reshape(h, w).astype(np.float32)
        # t is along a ray whose camera z component is 1: it is the camera-z depth.
        seg = segment.reshape(h, w)
        rgb = np.zeros((h, w, 3), dtype=np.uint8)
        rgb[..., 0] = (seg * 37) % 255
        rgb[..., 1] = np.clip(depth * 60, 0, 255).astype(np.uint8)
        return Frame(
            rgb=rgb,
            depth_m=depth,
            intrinsics=intrinsics,
            t=t,
            world_T_camera_odom=world_T_camera,
            truth=SimTruth(seg, dict(self.labels), world_T_camera),
        )


# Segment ids of the standard test scene.
TABLE, CUP, BOOK, CABINET, DOOR, HANDLE, TOY, DRAWER_UNIT, DRAWER, DRAWER_HANDLE = range(10)


def standard_scene(door_open: bool = False) -> BoxScene:
    """A table with a cup and a book; a cabinet (door, handle, a toy inside) against the
    far wall; a drawer unit with one drawer and its handle."""
    scene = BoxScene()
    # Table: top and four legs, one segment.
    scene.add(TABLE, "table", (0.3, 1.6, 0.70), (1.3, 2.4, 0.75))
    for x, y in ((0.32, 1.62), (1.24, 1.62), (0.32, 2.34), (1.24, 2.34)):
        scene.boxes.append(Box(TABLE, (x, y, 0.0), (x + 0.04, y + 0.04, 0.70)))
    scene.add(CUP, "cup", (0.6, 1.9, 0.75), (0.68, 1.98, 0.85))
    scene.add(BOOK, "book", (0.9, 2.0, 0.75), (1.15, 2.2, 0.79))
    # Cabinet against the far wall y = 4: open-front shell 0.8 wide, 0.5 deep, 0.9 high.
    x0, x1, y0, y1, z1 = 1.8, 2.6, 3.5, 4.0, 0.9
    scene.add(CABINET, "cabinet", (x0, y1 - 0.02, 0.0), (x1, y1, z1))  # back
    for box in (
        ((x0, y0, 0.0), (x0 + 0.02, y1, z1)),
        ((x1 - 0.02, y0, 0.0), (x1, y1, z1)),
        ((x0, y0, z1 - 0.02), (x1, y1, z1)),
        ((x0, y0, 0.0), (x1, y1, 0.02)),
    ):
        scene.boxes.append(Box(CABINET, *box))
    if door_open:  # swung 90 degrees about the hinge at x0: now a slab along y
        scene.add(DOOR, "door", (x0 - 0.02, y0 - 0.78, 0.02), (x0, y0, z1 - 0.02))
        scene.add(HANDLE, "handle", (x0 - 0.06, y0 - 0.74, 0.35), (x0 - 0.02, y0 - 0.70, 0.60))
    else:
        scene.add(DOOR, "door", (x0, y0 - 0.02, 0.02), (x1, y0, z1 - 0.02))
        scene.add(HANDLE, "handle", (x1 - 0.12, y0 - 0.06, 0.35), (x1 - 0.08, y0 - 0.02, 0.60))
    scene.add(TOY, "toy", (2.1, 3.7, 0.02), (2.3, 3.9, 0.17))
    # Drawer unit on the left wall, facing +x.
    scene.add(DRAWER_UNIT, "drawer_unit", (0.0, 3.2, 0.0), (0.45, 3.9, 0.8))
    scene.add(DRAWER, "drawer", (0.45, 3.25, 0.45), (0.47, 3.85, 0.75))
    scene.add(DRAWER_HANDLE, "handle", (0.47, 3.42, 0.57), (0.51, 3.68, 0.62))
    return scene


VIEW_POSES = (
    look_at([1.5, 0.4, 1.3], [1.5, 3.0, 0.5]),
    look_at([2.6, 0.6, 1.3], [1.2, 3.2, 0.5]),
    look_at([0.8, 0.6, 1.3], [1.8, 3.4, 0.5]),
)
