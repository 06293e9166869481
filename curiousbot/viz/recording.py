"""A rerun recording of a run (`recording.rrd`): what the robot saw and what it made of it.

`RunRecorder.on_frame` is an `ExplorationRun` `on_frame` callback: at every perceived frame
it logs, on the timelines `frame` (a count) and `robot_time` (the robot's clock):

- `world/camera`: the camera pose the pose estimator gave (SLAM world frame), its pinhole,
  the colour image (`world/camera/rgb`, JPEG) and the depth (`world/camera/depth`, mm);
- `world/robot`: the base pose (odometry corrected by SLAM) and `world/robot_path`, the
  path so far;
- `world/objects/<id>`: each node's points and box in its own colour (a node's colour
  stays the same over the whole recording), labelled with label, id and `[obstruction]`;
  nodes merged away are cleared;
- `world/graph_edges`: the graph's edges as lines from parent to child center, and
  `graph`: the same graph as a node-link diagram (rerun's graph view);
- every `voxel_every` frames and at the end, `world/voxel_map/unknown` (the occluded
  voxels as points) and `map/topdown` (the top-down picture of `curiousbot.viz.topdown`).

The file is written to a temporary name beside the target and renamed when the recorder
closes, so an interrupted run never leaves a half recording under the final name. Open it
with `rerun recording.rrd` (docs/reports.md). Needs the `viz` extra (rerun-sdk).
"""

from __future__ import annotations

import hashlib
import logging
import math
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

from curiousbot.errors import MissingDependencyError
from curiousbot.graph.node import NodeId
from curiousbot.graph.object_graph import ObjectGraph
from curiousbot.mapping import VoxelMap
from curiousbot.mapping.labels import VoxelLabel
from curiousbot.robots.base import SE2Pose
from curiousbot.viz.topdown import topdown_rgb

if TYPE_CHECKING:
    from curiousbot.agent import Explorer, PerceptionStep

log = logging.getLogger(__name__)

RECORDING_FILE = "recording.rrd"
APPLICATION_ID = "curiousbot"


class RecordingConfig(BaseModel):
    """How much of each frame goes into the recording (size versus detail)."""

    model_config = ConfigDict(extra="forbid")

    jpeg_quality: int = Field(85, ge=1, le=100, description="Colour images as JPEG.")
    depth_stride: int = Field(2, ge=1, le=16, description="Keep every n-th depth pixel.")
    max_points_per_node: int = Field(1500, ge=1, description="Node points kept per frame.")
    voxel_every: int = Field(5, ge=1, description="Frames between voxel-map logs.")
    max_voxel_points: int = Field(40_000, ge=1, description="Unknown voxels logged at most.")


def _rerun() -> Any:
    try:
        import rerun
    except ImportError:
        raise MissingDependencyError(
            "rerun-sdk (for --record)", "install it with pip install 'curiousbot[viz]'"
        ) from None
    return rerun


def node_color(node_id: NodeId) -> tuple[int, int, int]:
    """A stable, well-saturated colour per node id (the same in every frame and run)."""
    digest = hashlib.sha256(repr(node_id).encode("utf-8")).digest()
    hue = digest[0] / 255.0
    # HSV with s = 0.75, v = 0.9 to RGB
    h6 = hue * 6.0
    sector, fraction = int(h6) % 6, h6 - math.floor(h6)
    v, s = 0.9, 0.75
    p, q, t = v * (1 - s), v * (1 - s * fraction), v * (1 - s * (1 - fraction))
    rgb = [(v, t, p), (q, v, p), (p, v, t), (p, q, v), (t, p, v), (v, p, q)][sector]
    return (int(rgb[0] * 255), int(rgb[1] * 255), int(rgb[2] * 255))


def _entity(node_id: NodeId) -> str:
    """An entity path part for a node id (ids may hold `/`: drawer parts)."""
    return str(node_id).replace("/", "__").replace(" ", "_") or "_"


class RunRecorder:
    """Logs a run into a rerun recording file (module docstring)."""

    def __init__(
        self,
        path: str | Path,
        explorer: Explorer,
        config: RecordingConfig | None = None,
        *,
        recording_id: str | None = None,
    ) -> None:
        self._rr = _rerun()
        self.path = Path(path)
        self.explorer = explorer
        self.config = config or RecordingConfig()
        for stale in self.path.parent.glob(f".{self.path.name}.*.tmp"):  # a killed run's
            stale.unlink(missing_ok=True)
        self._temp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        self._stream = self._rr.RecordingStream(APPLICATION_ID, recording_id=recording_id)
        self._stream.save(str(self._temp))
        self._frames = 0
        self._path_world: list[tuple[float, float]] = []
        self._logged_nodes: set[str] = set()
        self._closed = False
        self._log_static()

    # -- the stream ------------------------------------------------------------------------
    def _log(self, entity: str, *archetypes: Any, static: bool = False) -> None:
        for archetype in archetypes:
            self._stream.log(entity, archetype, static=static)

    def _log_static(self) -> None:
        rr = self._rr
        self._log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)

    # -- callbacks -------------------------------------------------------------------------
    def on_frame(self, step: PerceptionStep) -> None:
        """Log one perceived frame and the state of the graph and map after it."""
        if self._closed:
            return
        rr = self._rr
        self._frames += 1
        self._stream.set_time("frame", sequence=self._frames)
        self._stream.set_time("robot_time", duration=float(step.frame.t))
        self._log_camera(step)
        self._log_robot()
        graph = self.explorer.graph
        self._log_objects(graph)
        self._log_edges(graph)
        if self._frames % self.config.voxel_every == 1 or self.config.voxel_every == 1:
            self._log_voxel_map()
        self._log("status", rr.TextLog(f"frame {self._frames}: {len(graph) - 1} nodes"))

    def _log_camera(self, step: PerceptionStep) -> None:
        rr = self._rr
        frame = step.frame
        pose = step.world_T_camera
        world_T_camera = np.asarray(
            frame.world_T_camera_odom if pose is None else pose, dtype=np.float64
        )
        self._log(
            "world/camera",
            rr.Transform3D(translation=world_T_camera[:3, 3], mat3x3=world_T_camera[:3, :3]),
        )
        k = frame.intrinsics
        self._log(
            "world/camera",
            rr.Pinhole(
                image_from_camera=k.matrix,
                resolution=[k.width, k.height],
                camera_xyz=rr.ViewCoordinates.RDF,
                image_plane_distance=0.3,
            ),
        )
        self._log(
            "world/camera/rgb",
            rr.Image(frame.rgb).compress(jpeg_quality=self.config.jpeg_quality),
        )
        stride = self.config.depth_stride
        depth_mm = np.clip(frame.depth_m * 1000.0, 0, np.iinfo(np.uint16).max).astype(np.uint16)
        if stride > 1:
            # a sparser image scaled back up to the pinhole's resolution (nearest pixel)
            sparse = depth_mm[::stride, ::stride]
            depth_mm = np.repeat(np.repeat(sparse, stride, axis=0), stride, axis=1)
            depth_mm = depth_mm[: frame.depth_m.shape[0], : frame.depth_m.shape[1]]
        self._log("world/camera/depth", rr.DepthImage(depth_mm, meter=1000.0))

    def _base_pose_world(self) -> SE2Pose:
        explorer = self.explorer
        return SE2Pose.from_matrix(explorer.world_T_odom() @ explorer.robot.odometry().matrix())

    def _log_robot(self) -> None:
        rr = self._rr
        pose = self._base_pose_world()
        self._path_world.append((pose.x, pose.y))
        half = math.sin(pose.yaw / 2.0), math.cos(pose.yaw / 2.0)
        self._log(
            "world/robot",
            rr.Transform3D(translation=[pose.x, pose.y, 0.0], quaternion=[0, 0, half[0], half[1]]),
        )
        self._log(
            "world/robot/base",
            rr.Boxes3D(
                centers=[[0.0, 0.0, 0.3]],
                half_sizes=[[0.55, 0.25, 0.3]],
                colors=[(40, 110, 220)],
                labels=["robot"],
            ),
            rr.Arrows3D(
                origins=[[0.0, 0.0, 0.6]], vectors=[[0.6, 0.0, 0.0]], colors=[(40, 110, 220)]
            ),
        )
        path = np.array([(x, y, 0.02) for x, y in self._path_world], dtype=np.float32)
        self._log("world/robot_path", rr.LineStrips3D([path], colors=[(40, 110, 220)]))

    def _log_objects(self, graph: ObjectGraph) -> None:
        rr = self._rr
        rng = np.random.default_rng(0)  # the same subsample of the same points every frame
        current: set[str] = set()
        for node in graph.non_root_nodes():
            name = f"world/objects/{_entity(node.id)}"
            current.add(name)
            color = node_color(node.id)
            label = f"{node.label} ({node.id})" + (" [obstruction]" if node.obstruction else "")
            points = node.points
            if len(points) > self.config.max_points_per_node:
                keep = rng.choice(len(points), self.config.max_points_per_node, replace=False)
                points = points[np.sort(keep)]
            if len(points):
                self._log(name, rr.Points3D(points, colors=[color], radii=0.008))
            if node.bounds_min is not None and node.bounds_max is not None:
                low, high = np.asarray(node.bounds_min), np.asarray(node.bounds_max)
                self._log(
                    f"{name}/box",
                    rr.Boxes3D(
                        centers=[(low + high) / 2.0],
                        half_sizes=[(high - low) / 2.0],
                        colors=[(230, 40, 40) if node.obstruction else color],
                        labels=[label],
                        radii=0.012 if node.obstruction else 0.004,
                    ),
                )
        for gone in self._logged_nodes - current:
            self._log(gone, rr.Clear(recursive=True))
        self._logged_nodes = current

    def _log_edges(self, graph: ObjectGraph) -> None:
        rr = self._rr
        strips, labels, colors = [], [], []
        ids = [str(node.id) for node in graph]
        node_labels = [node.label for node in graph]
        edges = []
        for edge in graph.edges():
            edges.append((str(edge.parent), str(edge.child)))
            parent, child = graph.node(edge.parent), graph.node(edge.child)
            if parent.centroid is None or child.centroid is None:
                continue
            strips.append(np.array([parent.centroid, child.centroid], dtype=np.float32))
            labels.append(edge.relation.value)
            colors.append(node_color(edge.child))
        if strips:
            self._log(
                "world/graph_edges",
                rr.LineStrips3D(strips, labels=labels, colors=colors, radii=0.005),
            )
        else:
            self._log("world/graph_edges", rr.Clear(recursive=False))
        self._log(
            "graph",
            rr.GraphNodes(
                ids,
                labels=[f"{lab} ({i})" for lab, i in zip(node_labels, ids, strict=True)],
                colors=[node_color(node.id) for node in graph],
            ),
            rr.GraphEdges(edges, graph_type="directed"),
        )

    def _log_voxel_map(self) -> None:
        rr = self._rr
        space_map = self.explorer.constructor.space_map
        if not isinstance(space_map, VoxelMap):
            return
        grid = space_map.grid
        index = np.argwhere(space_map.labels == VoxelLabel.UNKNOWN)
        if len(index) > self.config.max_voxel_points:
            keep = np.linspace(0, len(index) - 1, self.config.max_voxel_points).astype(np.int64)
            index = index[keep]
        centers: NDArray[np.float64] = np.asarray(grid.origin) + (index + 0.5) * grid.voxel_size_m
        self._log(
            "world/voxel_map/unknown",
            rr.Points3D(centers, colors=[(214, 120, 60)], radii=grid.voxel_size_m / 2.0),
        )
        picture = topdown_rgb(
            space_map.labels,
            np.asarray(grid.origin, dtype=np.float64),
            float(grid.voxel_size_m),
            np.asarray(self._path_world, dtype=np.float64).reshape(-1, 2),
        )
        self._log("map/topdown", rr.Image(picture))

    # -- the end -----------------------------------------------------------------------
    def close(self) -> Path:
        """Log the final map, write the file and give it its final name; returns the path."""
        if self._closed:
            return self.path
        if self._frames:
            self._log_voxel_map()
        self._closed = True
        self._stream.flush()
        self._stream.disconnect()
        os.replace(self._temp, self.path)
        log.info("recording written: %s (%d frames)", self.path, self._frames)
        return self.path

    def abort(self) -> None:
        """Stop without a recording (the run failed): the temporary file is removed."""
        if self._closed:
            return
        self._closed = True
        try:
            self._stream.disconnect()
        finally:
            self._temp.unlink(missing_ok=True)


@contextmanager
def recording(out_dir: str | Path | None, explorer: Explorer) -> Iterator[RunRecorder | None]:
    """A `RunRecorder` writing `out_dir/recording.rrd` for the block (None: no recording):
    closed when the block ends, aborted (no file) when it raises."""
    if out_dir is None:
        yield None
        return
    recorder = RunRecorder(Path(out_dir) / RECORDING_FILE, explorer)
    try:
        yield recorder
    except BaseException:
        recorder.abort()
        raise
    recorder.close()
