"""The `rgbd` estimator: odometry prior + frame-to-keyframe RGB-D registration + pose graph.

Per frame: predict the pose from the previous estimate and the odometry increment; if the
robot barely moved, stop there; else register the frame to the current keyframe from that
prediction (half resolution by default) and keep the result if it passes the gates, or
fall back to the prediction (and log why). A frame that moved far enough from its keyframe,
or overlaps it too little, becomes the next keyframe: it is linked to the previous one by an
odometry factor and (when reliable) a registration factor, and registered to older
keyframes that look at the same place; a loop closure triggers a pose-graph optimization.

One estimator follows one camera stream (the first frame's camera). Frames from another
camera of the same robot get that stream's latest odometry correction.
"""

from __future__ import annotations

import logging
import math
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace

import numpy as np
import open3d as o3d
from numpy.typing import NDArray

from curiousbot.robots.base import CameraIntrinsics, Frame
from curiousbot.slam import planar, se3
from curiousbot.slam.base import SlamError, check_pose
from curiousbot.slam.config import RegistrationConfig, SlamConfig
from curiousbot.slam.pose_graph import KeyframeGraph
from curiousbot.slam.registration import (
    PreparedFrame,
    RegistrationResult,
    information_matrix,
    prepare,
    register,
)
from curiousbot.slam.relocalization import PointMap, build_map, camera_points, relocalize

logger = logging.getLogger(__name__)


# Open3D's thread limit is one setting for the whole process: estimators on several Python
# threads take turns, or one would restore the limit while another still relies on it.
_OPEN3D_THREADS_LOCK = threading.RLock()


@contextmanager
def open3d_threads(threads: int) -> Iterator[None]:
    """Limit Open3D (oneTBB: no OMP_NUM_THREADS) to `threads` CPU threads, then restore the
    previous limit; 0 leaves Open3D's setting alone (all cores unless limited elsewhere).
    Holds a process-wide lock meanwhile (see _OPEN3D_THREADS_LOCK)."""
    if threads <= 0:
        yield
        return
    with _OPEN3D_THREADS_LOCK:
        previous = o3d.utility.get_max_threads()
        o3d.utility.set_max_threads(threads)
        try:
            yield
        finally:
            o3d.utility.set_max_threads(previous)


@dataclass
class SlamStats:
    """Counters of what the estimator did, for logs and benchmarks."""

    frames: int = 0
    still_frames: int = 0  # odometry said "no motion": not registered
    registrations: int = 0  # frame-to-keyframe registrations tried
    fallbacks: int = 0  # ... of which fell back to odometry
    keyframes: int = 0
    loop_closures: int = 0  # loop-closure factors accepted
    optimizations: int = 0
    relocalization_attempts: int = 0  # ICP runs against the older keyframes' points ...
    relocalizations: int = 0  # ... that re-anchored the estimate
    other_camera_frames: int = 0


@dataclass(frozen=True)
class _Keyframe:
    node: int
    prepared: PreparedFrame
    world_T_camera_odom: NDArray[np.float64]
    epoch: int = 0  # long fallback stretches before this keyframe (see re-anchoring)


class RgbdSlam:
    """RGB-D SLAM on Open3D, with the robot's odometry as prior and fallback."""

    name = "rgbd"

    def __init__(self, config: SlamConfig | None = None) -> None:
        self.config = config or SlamConfig()
        self.reset()

    def reset(self) -> None:
        self.graph = KeyframeGraph(self.config.pose_graph)
        self.stats = SlamStats()
        self._keyframes: list[_Keyframe] = []
        self._camera: str | None = None
        self._intrinsics: CameraIntrinsics | None = None
        self._last_odom = np.eye(4)
        self._keyframe_T_last = np.eye(4)  # last estimate, relative to the current keyframe
        self._last_loop_keyframe = -(10**9)  # keyframe count at the last loop closure
        self._fallback_run = 0  # consecutive fallback frames (for one warning per stretch)
        self._fallback_run_start_t = 0.0
        # re-anchoring: a long fallback stretch starts a new epoch; keyframes of older
        # epochs may then be loop-closed with larger corrections, until one is (tied)
        self._epoch = 0
        self._tied = True
        self._relocalization_attempts = 0  # in the current epoch
        self._stretch_first_keyframe = 0  # keyframe count when the fallback stretch began
        # (source, target) edges whose survival of the next optimization ties the epoch
        self._tying_edges: list[tuple[int, int]] = []
        self._points: dict[int, NDArray[np.float64]] = {}  # keyframe node -> camera points
        self._map: tuple[tuple[int, int], PointMap | None] | None = None  # cache key, map

    def __getstate__(self) -> dict[str, object]:
        """The state for a checkpoint, without the fused-map cache: its Open3D point cloud
        does not pickle (a run that had tried a relocalization crashed on its next
        checkpoint), and it is rebuilt from the keyframes when next needed."""
        state = self.__dict__.copy()
        state["_map"] = None
        return state

    # ------------------------------------------------------------------ public
    def estimate(self, frame: Frame) -> NDArray[np.float64]:
        with open3d_threads(self.config.threads):
            return self._estimate(frame)

    def _estimate(self, frame: Frame) -> NDArray[np.float64]:
        odom = check_pose("world_T_camera_odom", frame.world_T_camera_odom)
        if self._camera is not None and frame.camera != self._camera:
            self.stats.other_camera_frames += 1
            return self._correction() @ odom
        self.stats.frames += 1
        frame = frame.sanitized()
        if not self._keyframes:
            return self._start(frame, odom)
        if frame.intrinsics != self._intrinsics:
            raise SlamError(
                f"frame t={frame.t:.2f}s from camera {frame.camera!r} has intrinsics "
                f"{frame.intrinsics}, but this stream started with {self._intrinsics}; "
                "use one estimator per camera stream (or reset())"
            )

        keyframe = self._keyframes[-1]
        last_T_cur_odom = se3.relative(self._last_odom, odom)
        predicted = self._keyframe_T_last @ last_T_cur_odom
        kf = self.config.keyframes
        if (
            se3.translation_m(last_T_cur_odom) <= kf.still_translation_m
            and se3.rotation_rad(last_T_cur_odom) <= kf.still_rotation_rad
        ):
            self.stats.still_frames += 1
            return self._accept(keyframe, odom, predicted)

        prepared = prepare(frame, self.config.registration)
        odom_keyframe_T_cur = se3.relative(keyframe.world_T_camera_odom, odom)
        result = register(
            prepared, keyframe.prepared, predicted, odom_keyframe_T_cur, self.config.registration
        )
        self.stats.registrations += 1
        if result.reliable:
            keyframe_T_cur = self._planar(
                result.target_T_source, keyframe.world_T_camera_odom, odom
            )
            self._log_recovery(frame.t)
        else:
            self.stats.fallbacks += 1
            keyframe_T_cur = predicted
            self._log_fallback(frame.t, result.reason)
        if self._needs_keyframe(keyframe_T_cur, result, prepared):
            world_T_cur = self._add_keyframe(
                prepared, odom, keyframe, keyframe_T_cur, odom_keyframe_T_cur, result
            )
            self._last_odom = odom
            return world_T_cur
        return self._accept(keyframe, odom, keyframe_T_cur)

    def keyframe_poses(self) -> list[NDArray[np.float64]]:
        """The current (optimized) world_T_camera of every keyframe, oldest first."""
        return [self.graph.pose(k.node) for k in self._keyframes]

    # ------------------------------------------------------------------ steps
    def _start(self, frame: Frame, odom: NDArray[np.float64]) -> NDArray[np.float64]:
        """The first frame fixes the world frame at its odometry pose (start pose known)."""
        self._camera = frame.camera
        self._intrinsics = frame.intrinsics
        prepared = prepare(frame, self.config.registration)
        node = self.graph.add_node(odom)
        self._keyframes.append(_Keyframe(node, prepared, odom.copy()))
        self.stats.keyframes += 1
        self._last_odom = odom.copy()
        self._keyframe_T_last = np.eye(4)
        if prepared.valid_depth_fraction < self.config.registration.min_valid_depth_fraction:
            logger.warning("first frame has little valid depth; tracking may fall back")
        return odom.copy()

    def _log_fallback(self, t: float, reason: str) -> None:
        """The first fallback of a stretch is a warning, the rest debug (no log flood)."""
        if self._fallback_run == 0:
            self._fallback_run_start_t = t
            self._stretch_first_keyframe = len(self._keyframes)
            logger.warning("frame t=%.2fs: registration unreliable (%s); using odometry", t, reason)
        else:
            logger.debug("frame t=%.2fs: registration unreliable (%s); using odometry", t, reason)
        self._fallback_run += 1
        if self._fallback_run == self.config.loop_closure.reanchor_after_fallbacks:
            if self._tied:
                # a new epoch; keyframes made since the stretch began belong to it. While
                # untied from an earlier stretch, the epoch stays: its keyframes carry that
                # stretch's error and must not become references
                self._epoch += 1
                first = self._stretch_first_keyframe
                self._keyframes[first:] = [
                    replace(k, epoch=self._epoch) for k in self._keyframes[first:]
                ]
            self._tied = False
            self._relocalization_attempts = 0

    def _log_recovery(self, t: float) -> None:
        if self._fallback_run > 0:
            logger.info(
                "frame t=%.2fs: tracking resumed after %d frames on odometry (from t=%.2fs)",
                t,
                self._fallback_run,
                self._fallback_run_start_t,
            )
        self._fallback_run = 0

    def _accept(
        self, keyframe: _Keyframe, odom: NDArray[np.float64], keyframe_T_cur: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        self._keyframe_T_last = keyframe_T_cur
        self._last_odom = odom
        return self.graph.pose(keyframe.node) @ keyframe_T_cur

    def _correction(self) -> NDArray[np.float64]:
        """world_T_odom: what to apply to an odometry pose to get the current estimate."""
        if not self._keyframes:
            return np.eye(4)
        world_T_last = self.graph.pose(self._keyframes[-1].node) @ self._keyframe_T_last
        return world_T_last @ se3.inverse(self._last_odom)

    def _needs_keyframe(
        self,
        keyframe_T_cur: NDArray[np.float64],
        result: RegistrationResult,
        prepared: PreparedFrame,
    ) -> bool:
        reg = self.config.registration
        kf = self.config.keyframes
        moved = (
            se3.translation_m(keyframe_T_cur) > kf.translation_m
            or se3.rotation_rad(keyframe_T_cur) > kf.rotation_rad
        )
        little_overlap = result.reliable and result.overlap < kf.min_overlap
        if not (moved or little_overlap):
            return False
        if prepared.valid_depth_fraction < kf.min_valid_depth_fraction:
            return False
        if result.reliable:
            return True
        # a frame without depth or structure would be a useless reference for the next ones
        return (
            prepared.valid_depth_fraction >= reg.min_valid_depth_fraction
            and prepared.constraint_ratio >= reg.min_constraint_ratio
        )

    def _add_keyframe(
        self,
        prepared: PreparedFrame,
        odom: NDArray[np.float64],
        previous: _Keyframe,
        previous_T_cur: NDArray[np.float64],
        odom_previous_T_cur: NDArray[np.float64],
        result: RegistrationResult,
    ) -> NDArray[np.float64]:
        world_T_cur = self.graph.pose(previous.node) @ previous_T_cur
        node = self.graph.add_node(world_T_cur)
        self.graph.add_odometry_edge(node, previous.node, odom_previous_T_cur)
        if result.reliable:
            info = information_matrix(prepared)
            self.graph.add_registration_edge(
                node, previous.node, previous_T_cur, info, loop_closure=False
            )
        closed = self._close_loops(node, prepared, world_T_cur, odom, result.reliable)
        if not self._tied and self._may_reanchor(prepared, result.reliable):
            closed += self._relocalize(node, prepared, world_T_cur, odom)
        if closed:
            self.graph.optimize()
            self.stats.optimizations += 1
            if self.config.planar_motion:
                self._project_graph(node, odom)
            world_T_cur = self.graph.pose(node)
        self._settle_tie()
        self._keyframes.append(_Keyframe(node, prepared, odom.copy(), self._epoch))
        self.stats.keyframes += 1
        self._keyframe_T_last = np.eye(4)
        return world_T_cur

    def _close_loops(
        self,
        node: int,
        prepared: PreparedFrame,
        world_T_cur: NDArray[np.float64],
        world_T_cur_odom: NDArray[np.float64],
        tracked: bool,
    ) -> int:
        """Register the new keyframe to older ones that see the same place; count successes.

        `tracked`: the keyframe's own registration was reliable (needed to re-anchor).
        """
        lc = self.config.loop_closure
        if not lc.enabled or lc.max_candidates == 0:
            return 0
        may_reanchor = not self._tied and self._may_reanchor(prepared, tracked)
        cooling = len(self._keyframes) - self._last_loop_keyframe <= lc.cooldown_keyframes
        if cooling and not may_reanchor:
            return 0
        # skip_recent counts the new keyframe (not yet appended): skip the ones just before it
        older = self._keyframes[: max(0, len(self._keyframes) - lc.skip_recent + 1)]
        if cooling:  # untied: only re-anchoring on keyframes from before the stretch
            older = [k for k in older if k.epoch < self._epoch]
        candidates = []
        view_cur = world_T_cur[:3, 2]
        for keyframe in older:
            world_T_kf = self.graph.pose(keyframe.node)
            distance = float(np.linalg.norm(world_T_kf[:3, 3] - world_T_cur[:3, 3]))
            angle = math.acos(float(np.clip(world_T_kf[:3, 2] @ view_cur, -1.0, 1.0)))
            if distance < lc.radius_m and angle < lc.max_angle_rad:
                candidates.append((distance + 0.5 * angle, keyframe, world_T_kf))
        candidates.sort(key=lambda c: c[0])
        accepted = 0
        reg = self.config.registration
        for _, keyframe, world_T_kf in candidates[: lc.max_candidates]:
            init = se3.relative(world_T_kf, world_T_cur)
            reanchor = may_reanchor and not self._tied and keyframe.epoch < self._epoch
            max_m, max_rad = lc.max_correction_m, lc.max_correction_rad
            config = reg
            if reanchor:
                max_m, max_rad = lc.reanchor_max_correction_m, lc.reanchor_max_correction_rad
                config = reg.model_copy(
                    update={
                        "max_odometry_disagreement_m": max(reg.max_odometry_disagreement_m, max_m),
                        "max_odometry_disagreement_rad": max(
                            reg.max_odometry_disagreement_rad, max_rad
                        ),
                    }
                )
            result = register(prepared, keyframe.prepared, init, init, config)
            measured = self._planar(
                result.target_T_source, keyframe.world_T_camera_odom, world_T_cur_odom
            )
            correction = se3.relative(init, measured)
            if not result.reliable or result.overlap < lc.min_overlap:
                logger.debug("loop closure %d->%d rejected: %s", node, keyframe.node, result.reason)
                continue
            if se3.exceeds(correction, max_m, max_rad):
                logger.debug(
                    "loop closure %d->%d rejected: corrects %s",
                    node,
                    keyframe.node,
                    se3.describe(correction),
                )
                continue
            confirmed = self._confirmed(
                prepared, keyframe.prepared, result.target_T_source, init, config, reanchor
            )
            if confirmed is None:
                logger.debug("loop closure %d->%d rejected: not confirmed", node, keyframe.node)
                continue
            confirmed = self._planar(confirmed, keyframe.world_T_camera_odom, world_T_cur_odom)
            correction = se3.relative(init, confirmed)
            if se3.exceeds(correction, max_m, max_rad):
                continue
            info = information_matrix(prepared)
            if not self.graph.add_registration_edge(
                node, keyframe.node, confirmed, info, loop_closure=True
            ):
                continue
            if reanchor:
                self._tie(node, keyframe.node)
                logger.info(
                    "re-anchored on keyframe %d: corrected %s",
                    keyframe.node,
                    se3.describe(correction),
                )
            accepted += 1
        self.stats.loop_closures += accepted
        if accepted:
            self._last_loop_keyframe = len(self._keyframes)
        return accepted

    def _confirmed(
        self,
        source: PreparedFrame,
        target: PreparedFrame,
        target_T_source: NDArray[np.float64],
        init: NDArray[np.float64],
        registration: RegistrationConfig,
        retry: bool,
    ) -> NDArray[np.float64] | None:
        """The loop-closure transform if a second method, started from it, lands on it.

        With `retry` (re-anchoring, corrections of several cm) a disagreement gets one more
        chance: the first method, restarted from the second's answer, must land there too
        (the hybrid method tends to stop short of a large correction).
        """
        lc = self.config.loop_closure
        if lc.verify_method == "none":
            return target_T_source
        config = registration.model_copy(update={"method": lc.verify_method})
        check = register(source, target, target_T_source, init, config)
        if not check.reliable:
            return None
        if self._agree(target_T_source, check.target_T_source):
            return target_T_source
        if not retry:
            return None
        again = register(source, target, check.target_T_source, init, registration)
        if again.reliable and self._agree(again.target_T_source, check.target_T_source):
            return again.target_T_source
        return None

    def _may_reanchor(self, prepared: PreparedFrame, tracked: bool) -> bool:
        """A keyframe fit to re-anchor on: registered reliably, depth in most of the view."""
        return (
            tracked
            and prepared.valid_depth_fraction
            >= self.config.loop_closure.reanchor_min_valid_depth_fraction
        )

    def _relocalize(
        self,
        node: int,
        prepared: PreparedFrame,
        world_T_cur: NDArray[np.float64],
        odom: NDArray[np.float64],
    ) -> int:
        """ICP of the new keyframe against the keyframes from before the stretch (0 or 1)."""
        rc = self.config.relocalization
        if not rc.enabled or self._relocalization_attempts >= rc.max_attempts:
            return 0
        points = camera_points(prepared, rc.voxel_m, rc.max_depth_m)
        self._points[node] = points
        if len(points) < rc.min_points:
            return 0
        point_map = self._map_before_epoch()
        if point_map is None:
            return 0
        seen = point_map.seen_fraction(
            prepared, world_T_cur, len(points), rc.max_correspondence_m[0], rc.max_depth_m
        )
        if seen < rc.min_matched_point_fraction:  # looking at what the older keyframes never saw
            return 0
        self._relocalization_attempts += 1
        self.stats.relocalization_attempts += 1
        result = relocalize(
            points, point_map, world_T_cur, rc, odom if self.config.planar_motion else None
        )
        if not result.reliable:
            logger.debug("relocalization of keyframe %d rejected: %s", node, result.reason)
            return 0
        corrected = result.world_T_camera
        anchor = self._keyframes[result.anchor]
        measured = se3.relative(self.graph.pose(anchor.node), corrected)
        if not self.graph.add_registration_edge(
            node, anchor.node, measured, result.information, loop_closure=True
        ):
            return 0
        self._tie(node, anchor.node)
        self.stats.relocalizations += 1
        correction = se3.relative(world_T_cur, corrected)
        logger.info(
            "relocalized keyframe %d on the map (anchor keyframe %d, fitness %.2f): corrected %s",
            node,
            anchor.node,
            result.fitness,
            se3.describe(correction),
        )
        return 1

    def _tie(self, node: int, reference: int) -> None:
        """An edge to a keyframe from before the stretch re-anchors the estimate ..."""
        self._tied = True
        self._tying_edges.append((node, reference))

    def _settle_tie(self) -> None:
        """... if the optimizer kept it: its line process may prune uncertain edges.

        Checked once, after the optimization that follows the tie; a later optimization
        pruning the edge leaves the estimate tied (its keyframes are then anchored by the
        rest of the graph)."""
        if self._tying_edges and not any(
            self.graph.has_loop_closure(*e) for e in self._tying_edges
        ):
            logger.info("re-anchoring edge pruned by the pose-graph optimization; still untied")
            self._tied = False
        if self._tied:
            self._map = None  # not needed until the next stretch
        self._tying_edges = []

    def _map_before_epoch(self) -> PointMap | None:
        """The fused points of the keyframes from before the current epoch (cached)."""
        key = (self._epoch, self.graph.revision)
        if self._map is not None and self._map[0] == key:
            return self._map[1]
        rc = self.config.relocalization
        clouds = []
        for index, keyframe in enumerate(self._keyframes):
            if keyframe.epoch >= self._epoch:
                continue
            if keyframe.node not in self._points:
                self._points[keyframe.node] = camera_points(
                    keyframe.prepared, rc.voxel_m, rc.max_depth_m
                )
            clouds.append((index, self.graph.pose(keyframe.node), self._points[keyframe.node]))
        point_map = build_map(clouds, rc)
        self._map = (key, point_map)
        return point_map

    def _planar(
        self,
        target_T_source: NDArray[np.float64],
        odom_target: NDArray[np.float64],
        odom_source: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """A registration result with the odometry's height, roll and pitch (see planar.py)."""
        if not self.config.planar_motion:
            return target_T_source
        return planar.project_relative(target_T_source, odom_target, odom_source)

    def _project_graph(self, new_node: int, new_odom: NDArray[np.float64]) -> None:
        """Optimized keyframe poses back onto planar drift (the optimizer works in 6-DoF)."""
        odometry = {k.node: k.world_T_camera_odom for k in self._keyframes}
        odometry[new_node] = new_odom
        for node, odom in odometry.items():
            self.graph.set_pose(node, planar.project_pose(self.graph.pose(node), odom))

    def _agree(self, a_T: NDArray[np.float64], b_T: NDArray[np.float64]) -> bool:
        lc = self.config.loop_closure
        difference = se3.relative(a_T, b_T)
        return not se3.exceeds(difference, lc.verify_tolerance_m, lc.verify_tolerance_rad)
