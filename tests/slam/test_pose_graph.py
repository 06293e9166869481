"""The keyframe pose graph on its own: a loop closure pulls a drifted chain back."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from curiousbot.slam import PoseGraphConfig, se3
from curiousbot.slam.pose_graph import KeyframeGraph


def pose(x: float, y: float, yaw: float) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = Rotation.from_euler("z", yaw).as_matrix()
    out[:3, 3] = [x, y, 0.0]
    return out


def square_loop(n: int = 16) -> list[np.ndarray]:
    """Poses around a 2 m square, ending where it started."""
    poses = []
    for i in range(n):
        side, s = divmod(i * 4 / n, 1.0)
        corners = [(0, 0), (2, 0), (2, 2), (0, 2), (0, 0)]
        (x0, y0), (x1, y1) = corners[int(side)], corners[int(side) + 1]
        poses.append(pose(x0 + s * (x1 - x0), y0 + s * (y1 - y0), np.pi / 2 * int(side)))
    return poses


def test_loop_closure_reduces_drift() -> None:
    rng = np.random.default_rng(0)
    truth = square_loop()
    graph = KeyframeGraph(PoseGraphConfig())
    estimate = truth[0].copy()
    graph.add_node(estimate)
    for i in range(1, len(truth)):
        step = se3.relative(truth[i - 1], truth[i])  # (i-1)_T_i: target_T_source
        noisy = step @ pose(*rng.normal(0.0, 0.02, 2), rng.normal(0.0, 0.02))
        estimate = estimate @ noisy
        graph.add_node(estimate)
        graph.add_odometry_edge(i, i - 1, noisy)
    last = len(truth) - 1
    before = np.linalg.norm(graph.pose(last)[:3, 3] - truth[last][:3, 3])
    loop = se3.relative(truth[0], truth[last])
    graph.add_registration_edge(last, 0, loop, np.eye(6), loop_closure=True)
    graph.optimize()
    after = np.linalg.norm(graph.pose(last)[:3, 3] - truth[last][:3, 3])
    assert before > 0.05
    assert after < before / 3
    np.testing.assert_allclose(graph.pose(0), truth[0], atol=1e-9)  # the first stays fixed
    assert graph.loop_closures == 1


def test_registration_edge_without_information_is_skipped() -> None:
    graph = KeyframeGraph(PoseGraphConfig())
    graph.add_node(np.eye(4))
    graph.add_node(np.eye(4))
    graph.add_registration_edge(1, 0, np.eye(4), np.zeros((6, 6)), loop_closure=False)
    assert graph.n_edges == 0


def test_only_loop_closures_count_as_ties() -> None:
    """The chain edges between consecutive keyframes must not hide a pruned loop closure."""
    graph = KeyframeGraph(PoseGraphConfig())
    graph.add_node(np.eye(4))
    graph.add_node(np.eye(4))
    graph.add_odometry_edge(1, 0, np.eye(4))
    assert graph.add_registration_edge(1, 0, np.eye(4), np.eye(6), loop_closure=False)
    assert not graph.has_loop_closure(1, 0)
    assert graph.add_registration_edge(1, 0, np.eye(4), np.eye(6), loop_closure=True)
    assert graph.has_loop_closure(1, 0)
    assert not graph.has_loop_closure(0, 1)  # direction matters


def test_an_edge_without_information_is_not_added() -> None:
    graph = KeyframeGraph(PoseGraphConfig())
    graph.add_node(np.eye(4))
    graph.add_node(np.eye(4))
    assert not graph.add_registration_edge(1, 0, np.eye(4), np.zeros((6, 6)), loop_closure=True)
    assert graph.n_edges == 0
    assert graph.loop_closures == 0


def test_revision_counts_pose_changes() -> None:
    graph = KeyframeGraph(PoseGraphConfig())
    graph.add_node(np.eye(4))
    moved = np.eye(4)
    moved[0, 3] = 1.0
    graph.add_node(moved)
    graph.add_odometry_edge(1, 0, moved)
    before = graph.revision
    graph.set_pose(1, moved)
    graph.optimize()
    assert graph.revision == before + 2
