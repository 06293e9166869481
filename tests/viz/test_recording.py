"""The rerun recording of a run, fed frames by hand and read back from the file."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from curiousbot.agent import PerceptionStep
from curiousbot.mapping import VoxelMap, VoxelMapConfig
from curiousbot.mapping.labels import VoxelLabel
from curiousbot.perception.constructor import UpdateStats
from curiousbot.robots.base import CameraIntrinsics, Frame, SE2Pose
from curiousbot.viz.recording import RecordingConfig, RunRecorder, node_color, recording

from .run_folder import example_graph

rerun_chunk = pytest.importorskip("rerun.chunk")


@dataclass
class FakeRobot:
    pose: SE2Pose = field(default_factory=lambda: SE2Pose(0.5, 0.5, 0.0))

    def odometry(self) -> SE2Pose:
        return self.pose


@dataclass
class FakeConstructor:
    space_map: Any


@dataclass
class FakeExplorer:
    """What the recorder reads of an `Explorer`: graph, map, robot pose."""

    graph: Any
    constructor: FakeConstructor
    robot: FakeRobot = field(default_factory=FakeRobot)

    def world_T_odom(self) -> np.ndarray:
        return np.eye(4)


def frame(t: float) -> PerceptionStep:
    k = CameraIntrinsics.from_fov(64, 48, 1.2)
    rgb = np.full((48, 64, 3), 90, np.uint8)
    rgb[10:30, 20:40] = (200, 40, 40)
    depth = np.full((48, 64), 2.0, np.float32)
    pose = np.eye(4)
    pose[:3, 3] = (0.5, 0.5, 1.2)
    stats = UpdateStats({}, 0, (), (), (), (), ())
    return PerceptionStep(Frame(rgb, depth, k, t, pose), stats, world_T_camera=pose)


def explorer() -> FakeExplorer:
    space = VoxelMap(VoxelMapConfig(voxel_size_m=0.1, workspace_max_m=(3.0, 3.0, 1.0)))
    space.labels[10:15, 10:15, 0:5] = VoxelLabel.UNKNOWN
    space.labels[0:10, :, :] = VoxelLabel.FREE
    graph = example_graph()
    rng = np.random.default_rng(0)
    for node in graph.non_root_nodes():  # a few thousand points: the recorder subsamples
        node.set_points(node.centroid + rng.normal(0.0, 0.05, (2000, 3)))
    return FakeExplorer(graph, FakeConstructor(space))


def test_a_recording_holds_images_depth_objects_edges_map_and_pose(tmp_path: Path) -> None:
    fake = explorer()
    recorder = RunRecorder(tmp_path / "recording.rrd", fake, RecordingConfig(voxel_every=2))  # type: ignore[arg-type]
    for index in range(3):
        fake.robot.pose = SE2Pose(0.5 + 0.2 * index, 0.5, 0.1 * index)
        recorder.on_frame(frame(1.0 + index))
    fake.graph.remove_node(7)  # the cup merged away: cleared from the recording
    recorder.on_frame(frame(4.0))
    path = recorder.close()
    assert path == tmp_path / "recording.rrd" and path.stat().st_size > 0
    assert not list(tmp_path.glob(".*.tmp"))
    store = rerun_chunk.RrdReader(str(path)).store()
    schema = store.schema()
    entities = set(schema.entity_paths())
    for entity in (
        "/world/camera",
        "/world/camera/rgb",
        "/world/camera/depth",
        "/world/robot",
        "/world/robot_path",
        "/world/objects/1",
        "/world/objects/1/box",
        "/world/objects/7",
        "/world/graph_edges",
        "/graph",
        "/world/voxel_map/unknown",
        "/map/topdown",
    ):
        assert entity in entities, entity
    timelines = {str(column) for column in schema.index_columns()}
    assert any("frame" in t for t in timelines) and any("robot_time" in t for t in timelines)
    columns = set(schema.column_names())
    assert "/world/objects/7:Clear:is_recursive" in columns  # the merged node was cleared
    assert "/world/camera/depth:DepthImage:buffer" in columns
    assert "/world/camera/rgb:EncodedImage:blob" in columns


def test_an_aborted_recording_leaves_no_file(tmp_path: Path) -> None:
    with pytest.raises(RuntimeError), recording(tmp_path, explorer()) as recorder:  # type: ignore[arg-type]
        assert recorder is not None
        recorder.on_frame(frame(1.0))
        raise RuntimeError("the run failed")
    assert list(tmp_path.iterdir()) == []


def test_no_folder_means_no_recording(tmp_path: Path) -> None:
    with recording(None, explorer()) as recorder:  # type: ignore[arg-type]
        assert recorder is None


def test_node_colors_are_stable_and_distinct() -> None:
    assert node_color(3) == node_color(3)
    colors = {node_color(i) for i in range(12)}
    assert len(colors) >= 10
    assert all(max(c) >= 200 for c in colors)  # saturated enough to see on a dark view
