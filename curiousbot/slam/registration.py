"""Frame-to-keyframe RGB-D registration on Open3D's tensor multi-scale RGB-D odometry.

`prepare` turns a `Frame` into the reduced-resolution Open3D image once (keyframes keep
it); `register` aligns two prepared frames from an initial guess (the odometry
increment) and grades the result, so the caller can fall back to odometry when the
registration is not to be trusted (little overlap, large residual, disagreement with
odometry beyond what drift explains, or a degenerate view such as a blank wall).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
import open3d as o3d
from numpy.typing import NDArray

from curiousbot.geometry import Pinhole, unproject
from curiousbot.robots.base import Frame
from curiousbot.slam import se3
from curiousbot.slam.config import RegistrationConfig

_METHODS = {
    "hybrid": o3d.t.pipelines.odometry.Method.Hybrid,
    "point_to_plane": o3d.t.pipelines.odometry.Method.PointToPlane,
    "intensity": o3d.t.pipelines.odometry.Method.Intensity,
}
_GRAY_WEIGHTS = np.array([0.299, 0.587, 0.114], dtype=np.float32) / 255.0


@dataclass(frozen=True)
class PreparedFrame:
    """A frame at registration resolution, as Open3D wants it, plus what grading needs."""

    rgbd: o3d.t.geometry.RGBDImage
    depth: o3d.t.geometry.Image
    intrinsics: o3d.core.Tensor  # 3x3 float64 at registration resolution
    depth_m: NDArray[np.float32]  # HxW at registration resolution, 0 = invalid
    gray: NDArray[np.float32]  # HxW intensity in [0, 1]
    k_matrix: NDArray[np.float64]
    valid_depth_fraction: float
    config: RegistrationConfig

    @property
    def pinhole(self) -> Pinhole:
        """The camera at registration resolution (from `k_matrix`)."""
        return Pinhole.from_matrix(self.k_matrix)

    @cached_property
    def hessian(self) -> NDArray[np.float64] | None:
        return registration_hessian(self)

    @cached_property
    def constraint_ratio(self) -> float:
        return constraint_ratio(self)


@dataclass(frozen=True)
class RegistrationResult:
    """`target_T_source` with its grades; `reliable` is False with a `reason` otherwise."""

    target_T_source: NDArray[np.float64]
    fitness: float
    overlap: float
    inlier_rmse_m: float
    constraint_ratio: float
    reliable: bool
    reason: str = ""


def _blocks(image: NDArray[Any], factor: int) -> list[NDArray[Any]]:
    """The factor**2 strided sub-images whose element-wise stack is each factor x factor block.

    Strided slices instead of a reshape-and-reduce: several times faster on 640x480.
    """
    h, w = image.shape[0] // factor, image.shape[1] // factor
    return [
        image[i : h * factor : factor, j : w * factor : factor]
        for i in range(factor)
        for j in range(factor)
    ]


def _block_mean(image: NDArray[np.float32] | NDArray[np.uint8], factor: int) -> NDArray[np.float32]:
    parts = _blocks(image, factor)
    total = parts[0].astype(np.float32)
    for part in parts[1:]:
        total += part
    return total * np.float32(1.0 / len(parts))


def _downsample_depth(depth_m: NDArray[np.float32], factor: int) -> NDArray[np.float32]:
    """Mean of the valid pixels of each block where those are flat; 0 elsewhere.

    Missing pixels (0) are left out rather than voiding the block: stereo depth has
    scattered holes, and dropping a block for one of them loses most of the image at a
    few percent of holes. The flatness test (no mixing of depths across an edge) looks at
    the valid pixels only; a block with no valid pixel stays 0.
    """
    if factor == 1:
        return depth_m
    parts = _blocks(depth_m, factor)
    total = np.zeros_like(parts[0], dtype=np.float32)
    count = np.zeros_like(parts[0], dtype=np.float32)
    lo = np.full_like(parts[0], np.inf, dtype=np.float32)
    hi = np.zeros_like(parts[0], dtype=np.float32)
    for part in parts:
        valid = part > 0
        total += part * valid  # depth is 0 where invalid: the sum skips it anyway
        count += valid
        np.minimum(lo, np.where(valid, part, np.float32(np.inf)), out=lo)
        np.maximum(hi, part, out=hi)
    ok = (count > 0) & (hi - lo < 0.05 * hi)
    mean = total / np.maximum(count, np.float32(1.0))
    return np.where(ok, mean, np.float32(0.0)).astype(np.float32)


def prepare(frame: Frame, config: RegistrationConfig) -> PreparedFrame:
    """Reduce resolution (block means: the center of block k sits at pixel f*k + (f-1)/2)."""
    f = config.downsample
    depth = np.asarray(frame.depth_m, dtype=np.float32)
    depth = np.where((depth >= config.depth_min_m) & (depth <= config.depth_max_m), depth, 0.0)
    depth = np.ascontiguousarray(_downsample_depth(depth.astype(np.float32), f))
    color = _block_mean(frame.rgb, f) if f > 1 else frame.rgb.astype(np.float32)
    color = np.ascontiguousarray(color * np.float32(1.0 / 255.0))
    k = frame.intrinsics
    offset = (f - 1) / 2.0
    k_matrix = np.array(
        [[k.fx / f, 0.0, (k.cx - offset) / f], [0.0, k.fy / f, (k.cy - offset) / f], [0, 0, 1]]
    )
    depth_image = o3d.t.geometry.Image(o3d.core.Tensor(depth))
    rgbd = o3d.t.geometry.RGBDImage(o3d.t.geometry.Image(o3d.core.Tensor(color)), depth_image)
    return PreparedFrame(
        rgbd=rgbd,
        depth=depth_image,
        intrinsics=o3d.core.Tensor(k_matrix, dtype=o3d.core.Dtype.Float64),
        depth_m=depth,
        gray=color @ (_GRAY_WEIGHTS * 255.0),
        k_matrix=k_matrix,
        valid_depth_fraction=float(np.mean(depth > 0)),
        config=config,
    )


def registration_hessian(frame: PreparedFrame, stride: int = 2) -> NDArray[np.float64] | None:
    """Gauss-Newton Hessian J^T J of aligning this frame (6x6, rotation first, SI units).

    Open3D does not expose the Hessian of its odometry, so we build the same kind here
    (vectorized): point-to-plane rows [p x n, n] / depth_huber_delta per depth pixel and,
    for the hybrid and intensity methods, photometric rows [p x w, w] / intensity_delta with
    w = (d pi / d p)^T grad I. Perturbations act on the frame's points in its own camera
    axes, as Open3D's pose-graph residual does. None when too few pixels have depth.
    """
    config = frame.config
    depth = frame.depth_m[::stride, ::stride].astype(np.float64)
    gray = frame.gray[::stride, ::stride].astype(np.float64)
    h, w = depth.shape
    fx, fy, cx, cy = (value / stride for value in frame.pinhole)
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    points = np.stack([*unproject(Pinhole(fx, fy, cx, cy), u, v, depth), depth], axis=-1)
    du = points[1:-1, 2:] - points[1:-1, :-2]
    dv = points[2:, 1:-1] - points[:-2, 1:-1]
    center = points[1:-1, 1:-1]
    valid = (
        (center[..., 2] > 0)
        & (depth[1:-1, 2:] > 0)
        & (depth[1:-1, :-2] > 0)
        & (depth[2:, 1:-1] > 0)
        & (depth[:-2, 1:-1] > 0)
    )
    if valid.sum() < 50:
        return None
    p = center[valid]
    n = np.cross(du[valid], dv[valid])
    n /= np.linalg.norm(n, axis=1, keepdims=True) + 1e-12
    blocks = []
    if config.method != "intensity":
        blocks.append(np.hstack([np.cross(p, n), n]) / config.depth_huber_delta_m)
    if config.method != "point_to_plane":
        gu = (gray[1:-1, 2:] - gray[1:-1, :-2])[valid] / 2.0
        gv = (gray[2:, 1:-1] - gray[:-2, 1:-1])[valid] / 2.0
        x, y, z = p[:, 0], p[:, 1], p[:, 2]
        # w = (d pi / d p)^T grad I, with d pi / d p = [[fx/z, 0, -fx x/z^2], [0, fy/z, ...]]
        wv = np.stack([gu * fx / z, gv * fy / z, -(gu * fx * x + gv * fy * y) / z**2], axis=1)
        blocks.append(np.hstack([np.cross(p, wv), wv]) / config.intensity_huber_delta)
    jacobian = np.vstack(blocks)
    return jacobian.T @ jacobian


def constraint_ratio(frame: PreparedFrame) -> float:
    """How well the view pins all six motion directions: min/max eigenvalue of the Hessian.

    Rotations are scaled by the median depth so both halves are in metres. A blank wall
    (flat, no texture) gives a ratio near 0: sliding along it changes nothing.
    """
    hessian = frame.hessian
    if hessian is None:
        return 0.0
    depth = frame.depth_m[frame.depth_m > 0]
    scale = np.diag([1.0 / float(np.median(depth))] * 3 + [1.0] * 3)
    eigenvalues = np.linalg.eigvalsh(scale @ hessian @ scale)
    return float(max(eigenvalues[0], 0.0) / max(eigenvalues[-1], 1e-12))


def register(
    source: PreparedFrame,
    target: PreparedFrame,
    init_target_T_source: NDArray[np.float64],
    odometry_target_T_source: NDArray[np.float64],
    config: RegistrationConfig,
) -> RegistrationResult:
    """Align `source` to `target` and grade it; never raises on a bad view."""
    init = np.asarray(init_target_T_source, dtype=np.float64)

    def rejected(
        reason: str, fitness: float = 0.0, overlap: float = 0.0, rmse: float = math.inf
    ) -> RegistrationResult:
        return RegistrationResult(init, fitness, overlap, rmse, 0.0, False, reason)

    for name, frame in (("source", source), ("target", target)):
        if frame.valid_depth_fraction < config.min_valid_depth_fraction:
            return rejected(
                f"{name} has {frame.valid_depth_fraction:.1%} valid depth "
                f"(< {config.min_valid_depth_fraction:.1%})"
            )
    criteria = [
        o3d.t.pipelines.odometry.OdometryConvergenceCriteria(
            max_iteration=n,
            relative_rmse=config.convergence_relative,
            relative_fitness=config.convergence_relative,
        )
        for n in config.iterations
    ]
    params = o3d.t.pipelines.odometry.OdometryLossParams(
        depth_outlier_trunc=config.depth_outlier_trunc_m,
        depth_huber_delta=config.depth_huber_delta_m,
        intensity_huber_delta=config.intensity_huber_delta,
    )
    result = None
    # A pyramid level with too few valid pixels makes Open3D's 6x6 system singular: retry
    # without the coarsest levels before giving up.
    for levels in range(len(criteria), 0, -1):
        try:
            result = o3d.t.pipelines.odometry.rgbd_odometry_multi_scale(
                source.rgbd,
                target.rgbd,
                target.intrinsics,
                o3d.core.Tensor(init),
                depth_scale=1.0,
                depth_max=config.depth_max_m,
                criteria_list=criteria[:levels],
                method=_METHODS[config.method],
                params=params,
            )
            break
        except RuntimeError as exc:
            message = str(exc)
            if "Singular" not in message:
                return rejected(f"Open3D odometry failed: {message.splitlines()[-1][-120:]}")
    if result is None:
        return rejected("Open3D odometry failed: singular system at every pyramid level")
    target_T_source = se3.orthonormalize(result.transformation.numpy())
    fitness, rmse = float(result.fitness), float(result.inlier_rmse)
    overlap = fitness / min(source.valid_depth_fraction, target.valid_depth_fraction)
    if not np.all(np.isfinite(target_T_source)):
        return rejected("registration diverged (non-finite transform)", fitness, overlap, rmse)
    if fitness < config.min_inlier_pixel_fraction or overlap < config.min_overlap:
        return rejected(
            f"fitness {fitness:.2f} (min {config.min_inlier_pixel_fraction:.2f}), "
            f"overlap {overlap:.2f} (min {config.min_overlap:.2f})",
            fitness,
            overlap,
            rmse,
        )
    if rmse > config.max_inlier_rmse_m:
        return rejected(f"inlier rmse {rmse * 100:.1f} cm too large", fitness, overlap, rmse)
    disagreement = se3.relative(odometry_target_T_source, target_T_source)
    if se3.exceeds(
        disagreement, config.max_odometry_disagreement_m, config.max_odometry_disagreement_rad
    ):
        return rejected(
            f"disagrees with odometry by {se3.describe(disagreement)}", fitness, overlap, rmse
        )
    ratio = source.constraint_ratio
    if ratio < config.min_constraint_ratio:
        return RegistrationResult(
            init,
            fitness,
            overlap,
            rmse,
            ratio,
            False,
            f"degenerate view (constraint ratio {ratio:.3f} < {config.min_constraint_ratio})",
        )
    return RegistrationResult(target_T_source, fitness, overlap, rmse, ratio, True)


def information_matrix(source: PreparedFrame) -> NDArray[np.float64]:
    """The information of a registration of `source` (its Hessian; scale set by the graph).

    Not Open3D's `compute_odometry_information_matrix`: that one counts point-to-point
    correspondences, which rates sliding along a wall as well observed as anything else.
    """
    hessian = source.hessian
    return np.zeros((6, 6)) if hessian is None else hessian
