"""The keyframe pose graph: odometry, registration and loop-closure factors (Open3D).

Nodes are keyframe poses `world_T_keyframe`; an edge (s, t) holds `t_T_s`, Open3D's
convention. Every consecutive pair gets an odometry factor (always there, so the graph is
connected even when registration fails) and, when registration was reliable, a
registration factor. Loop closures are marked uncertain: Open3D's line process weighs
them down and prunes those that disagree with the rest after optimization.
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np
import open3d as o3d
from numpy.typing import NDArray

from curiousbot.slam import se3
from curiousbot.slam.config import PoseGraphConfig

logger = logging.getLogger(__name__)
_registration = o3d.pipelines.registration


def odometry_information(
    target_T_source: NDArray[np.float64], config: PoseGraphConfig
) -> NDArray[np.float64]:
    """6x6 information (rotation first) of an odometry increment: sigma grows with motion."""
    distance_m = se3.translation_m(target_T_source)
    angle_rad = se3.rotation_rad(target_T_source)
    sigma_m = config.odometry_sigma_m + config.odometry_sigma_m_per_m * distance_m
    sigma_rad = (
        config.odometry_sigma_rad
        + config.odometry_sigma_rad_per_rad * angle_rad
        + config.odometry_sigma_rad_per_m * distance_m
    )
    return np.diag([sigma_rad**-2] * 3 + [sigma_m**-2] * 3)


def registration_information(
    information: NDArray[np.float64], config: PoseGraphConfig
) -> NDArray[np.float64] | None:
    """A registration Hessian rescaled so its mean translational sigma is the configured one.

    The Hessian's scale is a pixel count (far too confident for correlated pixels); its
    shape is kept, so weakly observed directions stay weak. None when it is empty.
    """
    trace_t = float(np.trace(information[3:, 3:])) / 3.0
    if not np.isfinite(trace_t) or trace_t <= 0:
        return None
    return information * (config.registration_sigma_m**-2 / trace_t)


class KeyframeGraph:
    """Keyframe poses and the factors between them; `optimize` updates the poses."""

    def __init__(self, config: PoseGraphConfig) -> None:
        self.config = config
        self._graph = _registration.PoseGraph()
        self.loop_closures = 0
        self.revision = 0  # bumped whenever node poses change (optimize, set_pose)

    def __len__(self) -> int:
        return len(self._graph.nodes)

    # Open3D's PoseGraph does not pickle: checkpoints of a run keep nodes and edges as arrays.
    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        graph = state.pop("_graph")
        state["_nodes"] = [np.array(node.pose) for node in graph.nodes]
        state["_edges"] = [
            (
                e.source_node_id,
                e.target_node_id,
                np.array(e.transformation),
                np.array(e.information),
                bool(e.uncertain),
                float(e.confidence),
            )
            for e in graph.edges
        ]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        nodes, edges = state.pop("_nodes"), state.pop("_edges")
        self.__dict__.update(state)
        self._graph = _registration.PoseGraph()
        for pose in nodes:
            self._graph.nodes.append(_registration.PoseGraphNode(pose))
        for source, target, transformation, information, uncertain, confidence in edges:
            self._graph.edges.append(
                _registration.PoseGraphEdge(
                    source, target, transformation, information, uncertain, confidence
                )
            )

    @property
    def n_edges(self) -> int:
        return len(self._graph.edges)

    def add_node(self, world_T_node: NDArray[np.float64]) -> int:
        self._graph.nodes.append(_registration.PoseGraphNode(np.array(world_T_node)))
        return len(self._graph.nodes) - 1

    def pose(self, node: int) -> NDArray[np.float64]:
        return np.array(self._graph.nodes[node].pose)

    def set_pose(self, node: int, world_T_node: NDArray[np.float64]) -> None:
        self._graph.nodes[node].pose = np.array(world_T_node)
        self.revision += 1

    def has_loop_closure(self, source: int, target: int) -> bool:
        """Whether a loop-closure (uncertain) edge source -> target is still in the graph.

        Only uncertain edges count: the odometry and chain registration edges between a
        keyframe and the previous one are never pruned and would hide a pruned closure.
        """
        return any(
            e.uncertain and e.source_node_id == source and e.target_node_id == target
            for e in self._graph.edges
        )

    def add_odometry_edge(
        self, source: int, target: int, target_T_source: NDArray[np.float64]
    ) -> None:
        """An odometry factor whose uncertainty grows with the distance and turn traveled."""
        information = odometry_information(target_T_source, self.config)
        self._add_edge(source, target, target_T_source, information, uncertain=False)

    def add_registration_edge(
        self,
        source: int,
        target: int,
        target_T_source: NDArray[np.float64],
        information: NDArray[np.float64],
        loop_closure: bool,
    ) -> bool:
        """A registration factor; Open3D's information rescaled to the configured sigma.
        False (and no edge) when the information is empty.

        Open3D's information is a sum over correspondences (its scale is the pixel count,
        far too confident for correlated pixels); we keep its shape, so weakly observed
        directions stay weak, and set its translational scale to `registration_sigma_m`.
        """
        scaled = registration_information(information, self.config)
        if scaled is None:
            logger.warning("registration edge %d->%d has no information; skipped", source, target)
            return False
        self._add_edge(source, target, target_T_source, scaled, uncertain=loop_closure)
        if loop_closure:
            self.loop_closures += 1
        return True

    def _add_edge(
        self,
        source: int,
        target: int,
        target_T_source: NDArray[np.float64],
        information: NDArray[np.float64],
        uncertain: bool,
    ) -> None:
        self._graph.edges.append(
            _registration.PoseGraphEdge(
                source,
                target,
                np.array(target_T_source),
                np.array(information),
                uncertain=uncertain,
            )
        )

    def optimize(self) -> None:
        """Levenberg-Marquardt over all keyframes; the first keyframe stays fixed."""
        if len(self) < 2:
            return
        c = self.config
        option = _registration.GlobalOptimizationOption(
            max_correspondence_distance=c.max_correspondence_distance_m,
            edge_prune_threshold=c.edge_prune_threshold,
            preference_loop_closure=c.preference_loop_closure,
            reference_node=0,
        )
        self.revision += 1
        with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
            _registration.global_optimization(
                self._graph,
                _registration.GlobalOptimizationLevenbergMarquardt(),
                _registration.GlobalOptimizationConvergenceCriteria(),
                option,
            )
