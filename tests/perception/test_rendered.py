"""Graph construction and the voxel map on frames rendered by the MuJoCo simulator.

The simulator is used only to produce frames (and to open a door by script); the
constructor sees frames, poses and detections from the rendered segmentation.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from curiousbot.graph import Relation
from curiousbot.mapping import VoxelMap, VoxelMapConfig
from curiousbot.perception import (
    GraphConstructor,
    GraphConstructorConfig,
)
from curiousbot.robots.base import SE2Pose
from curiousbot.robots.sim import SimDetector, SimDetectorConfig

pytestmark = pytest.mark.sim

sim = pytest.importorskip("curiousbot.sim")
robot_module = pytest.importorskip("curiousbot.robots.sim.robot")

EXACT = SimDetector(SimDetectorConfig(noise=False))


def make(scene_name: str, seed: int = 0, config: GraphConstructorConfig | None = None):
    from curiousbot.sim.world import SimWorld

    scene = sim.load_scene(scene_name, seed=seed)
    world = SimWorld.from_scene(scene)
    robot_config = robot_module.SimRobotConfig.noiseless(hand_camera=False)
    robot = robot_module.SimRobot(world, robot_config, np.random.default_rng(seed))
    size = scene.room.size_m
    vmap = VoxelMap(VoxelMapConfig(workspace_max_m=(size[0], size[1], scene.room.wall_height_m)))
    return scene, world, robot, GraphConstructor(config, space_map=vmap)


def look(robot, constructor, detector=EXACT):
    frame = robot.observe()
    # Poses from the simulator's true camera pose: SLAM is tested on its own.
    return constructor.update(
        frame, frame.truth.world_T_camera_true, detector.detect(frame.rgb, frame)
    )


def tour(scene, robot, constructor, offsets=((0.0, 0.0), (-0.3, 0.25), (0.3, -0.25))):
    start = scene.robot_start
    for dy, dyaw in offsets:
        robot.move_base(SE2Pose(start.x, start.y + dy, start.yaw + dyaw))
        look(robot, constructor)


def only(graph, label):
    nodes = [n for n in graph.non_root_nodes() if n.label == label]
    assert len(nodes) == 1, f"{len(nodes)} nodes labelled {label!r}"
    return nodes[0]


def parent(graph, node):
    ((parent_id, relation),) = graph.parents(node.id)
    return graph.node(parent_id).label, relation


def test_cabinet_seen_from_three_poses_then_opened():
    import mujoco

    # The voxel map alone must clear the obstruction: explored nodes are not cleared here.
    config = GraphConstructorConfig(explored_clears_obstruction=False)
    scene, world, robot, constructor = make("cabinet_corner", config=config)
    tour(scene, robot, constructor)
    graph = constructor.graph
    cabinet, door, handle = (only(graph, label) for label in ("cabinet", "door", "handle"))
    assert parent(graph, door) == ("cabinet", Relation.OF)
    assert parent(graph, handle) == ("door", Relation.OF)
    assert cabinet.obstruction and cabinet.unknown_volume_m3 > 0.03
    hidden_before = cabinet.unknown_volume_m3
    assert not any(n.label == "bottle" for n in graph.non_root_nodes())

    # Scripted open: the hinge to near its limit (what the `open` skill would achieve).
    constructor.notify_action("open", handle.id)
    hinge = world.objects["cabinet"].joints[0]
    joint = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_JOINT, hinge)
    world.data.qpos[world.model.jnt_qposadr[joint]] = 0.95 * world.model.jnt_range[joint][1]
    world.model.dof_damping[world.model.jnt_dofadr[joint]] = 1e6  # stay open
    mujoco.mj_forward(world.model, world.data)
    look(robot, constructor)
    tour(scene, robot, constructor, offsets=((-0.3, 0.25),))

    bottle = only(graph, "bottle")
    assert parent(graph, bottle) == ("cabinet", Relation.INSIDE)
    assert only(graph, "door").id == door.id  # moved, not duplicated
    assert only(graph, "cabinet").id == cabinet.id
    assert graph.node(cabinet.id).explored
    assert not graph.node(cabinet.id).obstruction  # from the map: the inside was seen
    assert graph.node(cabinet.id).unknown_volume_m3 < 0.3 * hidden_before


def test_table_objects_on_it_and_a_ball_revealed_by_sitting():
    scene, _, robot, constructor = make("check_underneath")
    tour(scene, robot, constructor)
    graph = constructor.graph
    table = only(graph, "table")
    assert parent(graph, only(graph, "cup")) == ("table", Relation.ON)
    assert parent(graph, only(graph, "book")) == ("table", Relation.ON)
    assert table.obstruction and table.attributes["obstruction_region"] == "under"
    hidden_before, score_before = table.unknown_volume_m3, table.obstruction_score
    assert not any(n.label == "ball" for n in graph.non_root_nodes())

    constructor.notify_action("sit", table.id)
    robot.move_base(SE2Pose(scene.robot_start.x, scene.robot_start.y, scene.robot_start.yaw))
    robot.sit()
    look(robot, constructor)
    ball = only(graph, "ball")
    assert parent(graph, ball) == ("table", Relation.UNDER)
    # Part of the space under it was seen from low down: the map's evidence dropped ...
    assert table.unknown_volume_m3 < 0.9 * hidden_before
    assert table.obstruction_score < score_before
    # ... and the paper's rule clears it: explored nodes are no obstruction.
    assert table.explored and not table.obstruction


def test_bad_depth_on_a_rendered_frame_changes_nothing():
    _, _, robot, constructor = make("cabinet_corner")
    frame = robot.observe()
    detections = EXACT.detect(frame.rgb, frame)
    constructor.update(frame, frame.truth.world_T_camera_true, detections)
    labels = constructor.space_map.labels.copy()
    counts = {n.id: len(n.points) for n in constructor.graph.non_root_nodes()}
    for bad in (np.nan, np.inf, 0.0):
        broken = replace(frame, depth_m=np.full_like(frame.depth_m, bad))
        stats = constructor.update(broken, frame.truth.world_T_camera_true, detections)
        assert stats.created == () and stats.removed == ()
    np.testing.assert_array_equal(constructor.space_map.labels, labels)
    assert {n.id: len(n.points) for n in constructor.graph.non_root_nodes()} == counts


def test_noisy_detector_still_builds_one_cabinet():
    scene, _, robot, constructor = make("cabinet_corner")
    noisy = SimDetector(rng=np.random.default_rng(11))
    start = scene.robot_start
    for dy, dyaw in ((0.0, 0.0), (-0.3, 0.25), (0.3, -0.25), (0.0, 0.1), (0.15, -0.1)):
        robot.move_base(SE2Pose(start.x, start.y + dy, start.yaw + dyaw))
        look(robot, constructor, noisy)
    labels = [n.label for n in constructor.graph.non_root_nodes()]
    assert labels.count("cabinet") + labels.count("drawer_unit") == 1
    assert labels.count("door") + labels.count("drawer") == 1


def test_dressers_give_one_node_per_drawer_and_handle():
    scene, _, robot, constructor = make("open_drawers")
    tour(scene, robot, constructor)
    graph = constructor.graph
    by_label: dict[str, list] = {}
    for node in graph.non_root_nodes():
        by_label.setdefault(node.label, []).append(node)
    drawers_in_scene = sum(obj.drawers for obj in scene.objects if obj.category == "drawer_unit")
    assert len(by_label["drawer_unit"]) == 2
    assert len(by_label["drawer"]) == drawers_in_scene
    assert len(by_label["handle"]) == drawers_in_scene
    assert all(parent(graph, d) == ("drawer_unit", Relation.OF) for d in by_label["drawer"])
    assert all(parent(graph, h) == ("drawer", Relation.OF) for h in by_label["handle"])
    # Every drawer carries exactly one handle.
    assert sorted(len(graph.children(d.id)) for d in by_label["drawer"]) == [1] * len(
        by_label["drawer"]
    )


def test_pushed_chair_moves_in_memory_and_reveals_the_toy_behind_it():
    import math

    import mujoco

    scene, world, robot, constructor = make("push_boxes")
    start = scene.robot_start
    chair_xy = next(o.pose for o in scene.objects if o.name == "chair")
    facing = math.atan2(chair_xy.y - start.y, chair_xy.x - start.x)
    for yaw in (facing, facing - 0.3):
        robot.move_base(SE2Pose(start.x, start.y, yaw))
        look(robot, constructor)
    graph = constructor.graph
    chair = only(graph, "chair")
    assert chair.obstruction and not any(n.label == "toy" for n in graph.non_root_nodes())
    before_y = chair.centroid[1]

    constructor.notify_action("push", chair.id)
    joint = mujoco.mj_name2id(
        world.model, mujoco.mjtObj.mjOBJ_JOINT, world.objects["chair"].free_joint
    )
    world.data.qpos[world.model.jnt_qposadr[joint] + 1] += 0.8  # scripted push along +y
    mujoco.mj_forward(world.model, world.data)
    world.settle(0.3)
    robot.move_base(SE2Pose(start.x, start.y, facing))
    stats = look(robot, constructor)
    assert stats.moved == (chair.id,)
    assert only(graph, "chair").id == chair.id and chair.centroid[1] > before_y + 0.5
    assert parent(graph, only(graph, "toy")) == ("chair", Relation.BEHIND)


def confusion_group(label: str) -> str:
    """The labels a detector mixes up (categories.SIMILAR_LABELS), joined transitively,
    named by their first label in sorted order."""
    from curiousbot.categories import SIMILAR_LABELS

    group = {label}
    while True:
        grown = group | {x for pair in SIMILAR_LABELS if group & set(pair) for x in pair}
        if grown == group:
            return min(group)
        group = grown


@pytest.mark.parametrize("scene_name", sim.list_scenes())
def test_noisy_detector_gives_one_node_per_visible_object_in_every_scene(scene_name):
    """Detector noise on (misses, confusions, ragged masks, false positives), small images.

    Per group of confusable labels the graph holds at most one node per segment the
    detector could see (30 pixels) plus the false positives it emitted (no duplicates),
    and at least one per segment seen well: 150 pixels or more in two frames after a
    3-pixel erosion (the detector's worst mask shrink, 2 pixels, then back-projection's
    1 pixel: thin slivers may leave no points).
    """
    from collections import Counter

    from scipy import ndimage

    from curiousbot.sim.world import SimWorld

    scene = sim.load_scene(scene_name, seed=0)
    world = SimWorld.from_scene(scene)
    config = robot_module.SimRobotConfig(width=320, height=240, hand_camera=False)
    robot = robot_module.SimRobot(world, config, np.random.default_rng(0))
    size = scene.room.size_m
    vmap = VoxelMap(VoxelMapConfig(workspace_max_m=(size[0], size[1], scene.room.wall_height_m)))
    constructor = GraphConstructor(space_map=vmap)
    noisy = SimDetector(rng=np.random.default_rng(3))
    raw: dict[int, list[int]] = {}
    eroded: dict[int, list[int]] = {}
    labels: dict[int, str] = {}
    false_positives: Counter[str] = Counter()
    start = scene.robot_start
    try:
        for dy, dyaw in ((0.0, 0.0), (-0.3, 0.25), (0.3, -0.25), (0.0, 0.5), (0.0, -0.5)):
            robot.move_base(SE2Pose(start.x, start.y + dy, start.yaw + dyaw))
            frame = robot.observe()
            for segment, label in frame.truth.segment_labels.items():
                mask = frame.truth.segmentation == segment
                if mask.any():
                    labels[segment] = label
                    raw.setdefault(segment, []).append(int(mask.sum()))
                    eroded.setdefault(segment, []).append(
                        int(ndimage.binary_erosion(mask, iterations=3).sum())
                    )
            detections = noisy.detect(frame.rgb, frame)
            for detection in detections:
                if not (detection.mask & (frame.truth.segmentation >= 0)).any():
                    false_positives[confusion_group(detection.label)] += 1
            constructor.update(frame, frame.truth.world_T_camera_true, detections)
    finally:
        world.close()
    nodes = Counter(confusion_group(n.label) for n in constructor.graph.non_root_nodes())
    possible = Counter(confusion_group(labels[s]) for s, px in raw.items() if max(px) >= 30)
    seen_well = Counter(
        confusion_group(labels[s])
        for s, px in eroded.items()
        if sum(count >= 150 for count in px) >= 2
    )
    assert seen_well, "nothing seen well: the test would check nothing"
    for group in set(nodes) | set(possible):
        assert seen_well[group] <= nodes[group] <= possible[group] + false_positives[group], (
            group,
            dict(nodes),
            dict(possible),
            dict(seen_well),
            dict(false_positives),
        )
