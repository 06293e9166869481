"""Settings of the SLAM module: one pydantic model, nested per stage, with working defaults.

The paper runs RTAB-Map; these defaults are ours (tuned on the built-in scenes with the
simulator's D455-like depth noise and odometry drift), not values from the paper.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import AliasChoices, BaseModel, ConfigDict, Field

EstimatorName = Literal["odometry", "rgbd", "ground_truth"]
ESTIMATOR_NAMES: tuple[str, ...] = ("odometry", "rgbd", "ground_truth")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class RegistrationConfig(_Strict):
    """Frame-to-keyframe RGB-D registration (Open3D tensor multi-scale RGB-D odometry)."""

    method: Literal["hybrid", "point_to_plane", "intensity"] = "hybrid"
    downsample: int = Field(2, ge=1, le=8)  # register at 1/downsample resolution
    depth_min_m: float = Field(0.2, gt=0)
    depth_max_m: float = Field(4.0, gt=0)
    # iterations per pyramid level, finest first (Open3D's order). Two levels: the odometry
    # guess is close, and a coarse 80x60 level now and then slid a few cm off
    iterations: tuple[int, ...] = (6, 8)
    # stop a level early when rmse and fitness change less than this (relative)
    convergence_relative: float = Field(1e-3, gt=0)
    depth_outlier_trunc_m: float = Field(0.07, gt=0)
    depth_huber_delta_m: float = Field(0.05, gt=0)
    intensity_huber_delta: float = Field(0.1, gt=0)
    # reliability gates: below / above these the result is rejected and odometry used
    min_valid_depth_fraction: float = Field(0.05, ge=0, le=1)
    # Open3D's fitness = inlier pixels / all pixels; overlap = that / the smaller
    # valid-depth fraction of the two frames (a close obstacle without depth does not count
    # against it). `min_fitness` is the key's old name.
    min_inlier_pixel_fraction: float = Field(
        0.04, ge=0, le=1, validation_alias=AliasChoices("min_inlier_pixel_fraction", "min_fitness")
    )
    min_overlap: float = Field(0.25, ge=0, le=1)
    max_inlier_rmse_m: float = Field(0.04, gt=0)
    # odometry is precise over the short way from a keyframe: a result further from the
    # odometry increment than this is a false match (e.g. sliding along a wall)
    max_odometry_disagreement_m: float = Field(0.025, gt=0)
    max_odometry_disagreement_rad: float = Field(math.radians(1.5), gt=0)
    # smallest eigenvalue ratio of the (normalized) registration Hessian; smaller means a
    # degenerate view (a blank wall: nothing pins the motion along it)
    min_constraint_ratio: float = Field(0.003, ge=0)


class KeyframeConfig(_Strict):
    """When the current frame becomes a new keyframe (motion since the last one)."""

    translation_m: float = Field(0.25, gt=0)
    rotation_rad: float = Field(math.radians(12.0), gt=0)
    min_overlap: float = Field(0.45, ge=0, le=1)  # overlap with the keyframe got too small
    # a keyframe is the reference of the next frames: it needs depth in a good part of the
    # view (not a close obstacle filling it). Not much more: turning by a low cabinet with
    # 30-40 % depth, a 0.4 floor kept a 45-degree-old keyframe until registration slid
    # 2 degrees off
    min_valid_depth_fraction: float = Field(0.25, ge=0, le=1)
    # frames whose odometry moved less than this since the previous frame are not
    # registered: they reuse the previous correction
    still_translation_m: float = Field(0.002, ge=0)
    still_rotation_rad: float = Field(math.radians(0.1), ge=0)


class LoopClosureConfig(_Strict):
    """Registration of a new keyframe against older keyframes that see the same place."""

    enabled: bool = True
    radius_m: float = Field(1.5, gt=0)  # camera centers closer than this are candidates
    max_angle_rad: float = Field(math.radians(35.0), gt=0)  # viewing directions closer
    max_candidates: int = Field(2, ge=0)
    # the new keyframe and the skip_recent - 1 before it are not candidates: they are
    # linked (or nearly) already
    skip_recent: int = Field(5, ge=1)
    # after an accepted loop closure, skip this many keyframes before trying again (the
    # graph is anchored for a while; each attempt costs two registrations)
    cooldown_keyframes: int = Field(2, ge=0)
    # a loop closure may correct the current estimate by at most this much: tracking
    # drifts slowly, so a larger jump is a false match (e.g. sliding along a blank wall)
    max_correction_m: float = Field(0.03, gt=0)
    max_correction_rad: float = Field(math.radians(1.0), gt=0)
    min_overlap: float = Field(0.35, ge=0, le=1)
    # Re-anchoring: after a stretch of this many consecutive fallback frames (odometry
    # only, e.g. turning in front of a close obstacle) the estimate may be off by more than
    # tracking drifts (a degree of heading from the turn, growing into cm while driving).
    # Until a loop closure ties the new keyframes to those from before the stretch, such
    # loop closures may correct up to these bounds (still verified by the second method).
    reanchor_after_fallbacks: int = Field(3, ge=1)
    reanchor_max_correction_m: float = Field(0.15, gt=0)
    reanchor_max_correction_rad: float = Field(math.radians(5.0), gt=0)
    # ... and only from a keyframe that was itself registered reliably, with depth in most
    # of the view (a keyframe made from a fallback frame next to an obstacle re-anchored
    # 5 cm off: both methods slid into the same wrong minimum)
    reanchor_min_valid_depth_fraction: float = Field(0.8, ge=0, le=1)
    # A loop closure must be confirmed by a second registration with another method,
    # started from the first one's result: over larger viewpoint changes the hybrid
    # method now and then settles a few cm off (the photometric term, with lighting that
    # changes with the view), and point-to-plane does on other views; they rarely agree
    # on a wrong answer.
    verify_method: Literal["hybrid", "point_to_plane", "intensity", "none"] = "point_to_plane"
    verify_tolerance_m: float = Field(0.01, gt=0)
    verify_tolerance_rad: float = Field(math.radians(0.5), gt=0)


class RelocalizationConfig(_Strict):
    """Point-to-plane ICP of a keyframe against the points of the keyframes from before a
    fallback stretch (see relocalization.py): re-anchoring from any viewpoint."""

    enabled: bool = True
    voxel_m: float = Field(0.03, gt=0)  # map and keyframe points: one per voxel
    # points further than this are left out: stereo depth noise grows with the square of
    # the distance, and a far wall seen 4-5 m away (a few cm of noise and bias) made ICP
    # settle 12 cm along the one near wall of the view
    max_depth_m: float = Field(3.0, gt=0)
    # coarse to fine: the first distance must cover the heading error of a blind turn
    # (a degree or two at a few metres)
    max_correspondence_m: tuple[float, ...] = (0.10, 0.04)
    iterations: int = Field(30, ge=1)
    min_points: int = Field(500, ge=10)
    # ICP's fitness: the share of keyframe points with a map point near (`min_fitness` is
    # the key's old name)
    min_matched_point_fraction: float = Field(
        0.4, ge=0, le=1, validation_alias=AliasChoices("min_matched_point_fraction", "min_fitness")
    )
    # of the matches within the last correspondence distance: D455 noise at 2-3 m and
    # 3 cm voxels leave about 1.5 cm on a correct alignment
    max_inlier_rmse_m: float = Field(0.025, gt=0)
    max_correction_m: float = Field(0.15, gt=0)
    max_correction_rad: float = Field(math.radians(5.0), gt=0)
    # smallest/largest eigenvalue of the matched points' point-to-plane Hessian (x, y, yaw
    # with planar motion): below this the match can slide (one wall and the floor: about
    # 0.001; a correct match in the built-in scenes 0.04-0.1)
    min_constraint_ratio: float = Field(0.01, ge=0)
    # restarts this far to either side (yaw), and this far both ways along the least
    # constrained direction, must land within the tolerance
    verify_offset_rad: float = Field(math.radians(2.0), gt=0)
    verify_offset_m: float = Field(0.05, gt=0)
    verify_tolerance_m: float = Field(0.005, gt=0)
    verify_tolerance_rad: float = Field(math.radians(0.2), gt=0)
    # at most this many ICP tries per fallback stretch (each costs five ICP runs); a try
    # is made only when enough of the map lies in the keyframe's view
    # (min_matched_point_fraction)
    max_attempts: int = Field(10, ge=0)


class PoseGraphConfig(_Strict):
    """Factors of the keyframe pose graph (Open3D global optimization)."""

    # odometry edge standard deviation: floor + growth per metre / radian traveled
    odometry_sigma_m: float = Field(0.005, gt=0)
    odometry_sigma_m_per_m: float = Field(0.05, gt=0)
    odometry_sigma_rad: float = Field(math.radians(0.3), gt=0)
    odometry_sigma_rad_per_rad: float = Field(0.05, gt=0)
    odometry_sigma_rad_per_m: float = Field(math.radians(3.0), gt=0)
    # registration edge standard deviation (scale for Open3D's information matrix)
    registration_sigma_m: float = Field(0.004, gt=0)
    max_correspondence_distance_m: float = Field(0.05, gt=0)  # loop-closure pruning scale
    edge_prune_threshold: float = Field(0.25, ge=0, le=1)
    preference_loop_closure: float = Field(1.0, gt=0)


class SlamConfig(_Strict):
    """Which pose estimator the graph constructor uses, and its settings."""

    estimator: EstimatorName = "rgbd"
    # a ground robot on a flat floor: only x, y, yaw of the odometry drift are estimated;
    # height, roll and pitch come from odometry (RTAB-Map's Reg/Force3DoF; see planar.py).
    # Turn off for stairs and ramps.
    planar_motion: bool = True
    # CPU threads Open3D may use while the rgbd estimator runs; 0 leaves Open3D's own
    # setting (all cores unless limited elsewhere) and gives up reproducibility. One thread
    # makes runs reproducible: Open3D's parallel sums come out in a different order each
    # run, and those last-digit differences flipped keyframe and loop-closure decisions
    # (docs/slam.md). One thread is slower per frame and leaves the other cores to the rest.
    threads: int = Field(1, ge=0)
    registration: RegistrationConfig = RegistrationConfig()
    keyframes: KeyframeConfig = KeyframeConfig()
    loop_closure: LoopClosureConfig = LoopClosureConfig()
    relocalization: RelocalizationConfig = Field(
        RelocalizationConfig(),
        validation_alias=AliasChoices("relocalization", "relocalisation"),  # old spelling
    )
    pose_graph: PoseGraphConfig = PoseGraphConfig()
