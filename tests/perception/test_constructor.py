"""The graph constructor on synthetic ray-cast frames: nodes, relations, memory, obstruction."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from synthetic import (
    BOOK,
    CABINET,
    CUP,
    HANDLE,
    TABLE,
    VIEW_POSES,
    Box,
    BoxScene,
    look_at,
    standard_scene,
)

from curiousbot.graph import ObjectGraph, Relation
from curiousbot.mapping import VoxelMap, VoxelMapConfig
from curiousbot.perception import (
    Detection,
    GraphConstructor,
    GraphConstructorConfig,
    PerceptionError,
)
from curiousbot.robots.base import CameraIntrinsics
from curiousbot.robots.sim import SimDetector, SimDetectorConfig

K = CameraIntrinsics.from_fov(320, 240, np.deg2rad(70))
EXACT = SimDetector(SimDetectorConfig(noise=False))


def nodes_by_label(graph: ObjectGraph) -> dict[str, list]:
    out: dict[str, list] = {}
    for node in graph.non_root_nodes():
        out.setdefault(node.label, []).append(node)
    return out


def parent_of(graph: ObjectGraph, node_id) -> tuple:
    parents = graph.parents(node_id)
    assert len(parents) == 1, parents
    parent_id, relation = parents[0]
    return graph.node(parent_id).label, relation


@pytest.fixture(scope="module")
def explored():
    """The standard scene seen from three poses, with a voxel map."""
    scene = standard_scene()
    constructor = GraphConstructor(space_map=VoxelMap())
    for pose in VIEW_POSES:
        frame = scene.render(pose, K)
        constructor.update(frame, pose, EXACT.detect(frame.rgb, frame))
    return scene, constructor


def test_three_views_give_one_node_per_visible_object(explored):
    _, constructor = explored
    labels = sorted(n.label for n in constructor.graph.non_root_nodes())
    assert labels == sorted(
        ["table", "cup", "book", "cabinet", "door", "handle", "drawer_unit", "drawer", "handle"]
    )
    assert constructor.update_count == 3
    for node in constructor.graph.non_root_nodes():
        assert node.num_observations >= 2, node  # fused, not re-created


def test_node_geometry_matches_the_scene(explored):
    scene, constructor = explored
    cup = nodes_by_label(constructor.graph)["cup"][0]
    box = next(b for b in scene.boxes if b.segment == CUP)
    assert np.all(cup.bounds_min >= np.asarray(box.lo) - 0.03)
    assert np.all(cup.bounds_max <= np.asarray(box.hi) + 0.03)
    door = nodes_by_label(constructor.graph)["door"][0]
    assert abs(door.normal[1]) > 0.9  # the door faces -y, towards the cameras
    assert door.normal[1] < 0


def test_relations_handles_of_doors_and_drawers_objects_on_table(explored):
    _, constructor = explored
    graph = constructor.graph
    by_label = nodes_by_label(graph)
    assert parent_of(graph, by_label["cup"][0].id) == ("table", Relation.ON)
    assert parent_of(graph, by_label["book"][0].id) == ("table", Relation.ON)
    assert parent_of(graph, by_label["door"][0].id) == ("cabinet", Relation.OF)
    assert parent_of(graph, by_label["drawer"][0].id) == ("drawer_unit", Relation.OF)
    owners = sorted(parent_of(graph, h.id) for h in by_label["handle"])
    assert owners == [("door", Relation.OF), ("drawer", Relation.OF)]
    for label in ("table", "cabinet", "drawer_unit"):
        assert parent_of(graph, by_label[label][0].id) == ("room", Relation.ON)


def test_closed_containers_and_table_are_obstructions(explored):
    _, constructor = explored
    by_label = nodes_by_label(constructor.graph)
    assert by_label["cabinet"][0].obstruction
    assert by_label["cabinet"][0].unknown_volume_m3 > 0.05
    assert by_label["table"][0].obstruction  # the space under it is hidden from standing
    assert not by_label["cup"][0].obstruction
    assert not any(h.obstruction for h in by_label["handle"])


def test_opening_the_cabinet_reveals_a_toy_inside_and_clears_the_obstruction():
    scene = standard_scene()
    # The map alone must clear the obstruction: explored nodes are not cleared here.
    config = GraphConstructorConfig(explored_clears_obstruction=False)
    constructor = GraphConstructor(config, space_map=VoxelMap())
    for pose in VIEW_POSES[:2]:
        frame = scene.render(pose, K)
        constructor.update(frame, pose, EXACT.detect(frame.rgb, frame))
    by_label = nodes_by_label(constructor.graph)
    cabinet = by_label["cabinet"][0]
    door = by_label["door"][0]
    handle = next(h for h in by_label["handle"] if parent_of(constructor.graph, h.id)[0] == "door")
    assert cabinet.obstruction and "toy" not in by_label
    hidden_before = cabinet.unknown_volume_m3
    closed_door_y = door.centroid[1]

    constructor.notify_action("open", handle.id)
    opened = standard_scene(door_open=True)
    for pose in (look_at([2.2, 2.3, 1.2], [2.2, 3.8, 0.3]), VIEW_POSES[0]):
        frame = opened.render(pose, K)
        stats = constructor.update(frame, pose, EXACT.detect(frame.rgb, frame))
        assert not stats.merged
    graph = constructor.graph
    by_label = nodes_by_label(graph)
    assert len(by_label["toy"]) == 1
    assert parent_of(graph, by_label["toy"][0].id) == ("cabinet", Relation.INSIDE)
    # The door swung open: the same node moved, no duplicate door, stale points gone.
    assert [d.id for d in by_label["door"]] == [door.id]
    assert by_label["door"][0].centroid[1] < closed_door_y - 0.3
    assert len(by_label["handle"]) == 2
    assert not graph.node(cabinet.id).obstruction
    assert graph.node(cabinet.id).unknown_volume_m3 < 0.3 * hidden_before  # inside seen
    assert graph.node(cabinet.id).explored and graph.node(handle.id).explored


def test_pushed_chair_is_updated_not_duplicated_and_reveals_a_toy_behind():
    def room(chair_x: float) -> BoxScene:
        scene = BoxScene()
        scene.add(1, "chair", (chair_x, 2.0, 0.0), (chair_x + 0.5, 2.5, 0.9))
        scene.add(2, "toy", (1.35, 2.7, 0.0), (1.55, 2.9, 0.15))
        return scene

    pose = look_at([1.45, 0.5, 1.0], [1.45, 3.0, 0.4])
    constructor = GraphConstructor(space_map=VoxelMap())
    before = room(1.2).render(pose, K)
    constructor.update(before, pose, EXACT.detect(before.rgb, before))
    chairs = nodes_by_label(constructor.graph)["chair"]
    assert len(chairs) == 1 and "toy" not in nodes_by_label(constructor.graph)
    chair_id = chairs[0].id
    assert chairs[0].obstruction and chairs[0].attributes["obstruction_region"] == "behind"

    constructor.notify_action("push", chair_id)
    after = room(2.1).render(pose, K)
    stats = constructor.update(after, pose, EXACT.detect(after.rgb, after))
    graph = constructor.graph
    chairs = nodes_by_label(graph)["chair"]
    assert [c.id for c in chairs] == [chair_id]
    assert chair_id in stats.moved
    assert chairs[0].bounds_min[0] > 1.9  # only the new position's points are left
    toy = nodes_by_label(graph)["toy"][0]
    assert parent_of(graph, toy.id) == ("chair", Relation.BEHIND)


def test_objects_seen_through_are_removed_from_memory():
    scene = BoxScene().add(1, "box", (1.2, 2.0, 0.0), (1.6, 2.4, 0.4))
    pose = look_at([1.4, 0.5, 1.0], [1.4, 3.0, 0.3])
    constructor = GraphConstructor()
    frame = scene.render(pose, K)
    constructor.update(frame, pose, EXACT.detect(frame.rgb, frame))
    assert len(constructor.graph) == 2
    gone = BoxScene().render(pose, K)  # somebody took the box away
    stats = constructor.update(gone, pose, EXACT.detect(gone.rgb, gone))
    assert len(stats.removed) == 1 and len(constructor.graph) == 1


def test_iou_association_threshold_and_labels():
    scene = BoxScene()
    scene.add(1, "cup", (1.0, 2.0, 0.0), (1.1, 2.1, 0.12))
    scene.add(2, "cup", (1.6, 2.0, 0.0), (1.7, 2.1, 0.12))
    pose = look_at([1.35, 1.0, 0.8], [1.35, 2.05, 0.0])
    frame = scene.render(pose, K)
    detections = EXACT.detect(frame.rgb, frame)
    constructor = GraphConstructor()
    constructor.update(frame, pose, detections)
    assert len(constructor.graph.non_root_nodes()) == 2  # two cups far apart: two nodes
    constructor.update(frame, pose, detections)
    assert len(constructor.graph.non_root_nodes()) == 2  # seen again: fused
    relabelled = [Detection("bottle", d.score, d.mask) for d in detections]
    paper = GraphConstructor(GraphConstructorConfig(relabel_iou=None))
    paper.update(frame, pose, detections)
    paper.update(frame, pose, relabelled)
    assert sorted(n.label for n in paper.graph.non_root_nodes()) == [
        "bottle",
        "bottle",
        "cup",
        "cup",
    ]  # paper: other label, C = 0, new nodes
    constructor.update(frame, pose, relabelled)  # default: a vote (2 cup vs 1 bottle)
    assert sorted(n.label for n in constructor.graph.non_root_nodes()) == ["cup", "cup"]
    constructor.update(frame, pose, relabelled)
    constructor.update(frame, pose, relabelled)  # 3 bottle votes beat 2 cup votes
    assert sorted(n.label for n in constructor.graph.non_root_nodes()) == ["bottle", "bottle"]
    low = [Detection("ball", 0.1, d.mask) for d in detections]  # not above 0.1: ignored
    assert constructor.update(frame, pose, low).num_detections == 0


@pytest.mark.parametrize("bad", [np.nan, np.inf, 0.0, -2.0])
def test_bad_depth_frames_do_not_crash_or_corrupt(bad: float):
    scene = standard_scene()
    vmap = VoxelMap(VoxelMapConfig(voxel_size_m=0.05))
    constructor = GraphConstructor(space_map=vmap)
    pose = VIEW_POSES[0]
    frame = scene.render(pose, K)
    detections = EXACT.detect(frame.rgb, frame)
    constructor.update(frame, pose, detections)
    labels_before = vmap.labels.copy()
    nodes_before = {n.id: n.points.copy() for n in constructor.graph.non_root_nodes()}
    broken = replace(frame, depth_m=np.full_like(frame.depth_m, bad))
    stats = constructor.update(broken, pose, detections)
    assert stats.created == () and stats.removed == ()
    np.testing.assert_array_equal(vmap.labels, labels_before)
    for node in constructor.graph.non_root_nodes():
        np.testing.assert_array_equal(node.points, nodes_before[node.id])
    # Partly broken: NaN stripes; still fuses without new nodes.
    partly = frame.depth_m.copy()
    partly[::3] = np.nan
    stats = constructor.update(replace(frame, depth_m=partly), pose, detections)
    assert stats.created == () and len(stats.fused) >= 5


def test_bad_input_raises_perception_errors():
    constructor = GraphConstructor()
    frame = standard_scene().render(VIEW_POSES[0], K)
    with pytest.raises(PerceptionError, match="4x4"):
        constructor.update(frame, np.eye(3), [])
    with pytest.raises(PerceptionError, match="mask"):
        constructor.update(frame, VIEW_POSES[0], [Detection("cup", 0.5, np.ones((10, 10), bool))])
    with pytest.raises(PerceptionError, match=r"valid: .*open"):
        constructor.notify_action("dance", "root")
    with pytest.raises(PerceptionError, match="no node 42"):
        constructor.notify_action("open", 42)
    with pytest.raises(PerceptionError, match="score"):
        Detection("cup", 1.5, np.ones((2, 2), bool))


def test_config_carries_the_paper_values():
    config = GraphConstructorConfig()
    assert config.min_score == 0.1 and config.new_node_iou == 0.15
    assert {TABLE, CUP, BOOK, CABINET, HANDLE} <= set(standard_scene().labels)


def test_opened_drawer_stays_one_part_of_its_unit_and_reveals_a_cup_inside():
    def dresser(out_m: float) -> BoxScene:
        scene = BoxScene()
        scene.add(1, "drawer_unit", (1.0, 3.5, 0.0), (2.0, 4.0, 0.8))  # against the wall
        x0 = 1.1
        front_y = 3.5 - out_m
        scene.add(2, "drawer", (x0, front_y - 0.02, 0.3), (1.9, front_y, 0.46))
        scene.add(3, "handle", (1.4, front_y - 0.06, 0.37), (1.6, front_y - 0.02, 0.41))
        if out_m > 0:  # the pulled-out box: bottom and sides, with a cup in it
            scene.boxes.append(Box(2, (x0, front_y, 0.30), (1.9, 3.5, 0.32)))
            scene.boxes.append(Box(2, (x0, front_y, 0.30), (x0 + 0.02, 3.5, 0.5)))
            scene.boxes.append(Box(2, (1.88, front_y, 0.30), (1.9, 3.5, 0.5)))
            scene.add(4, "cup", (1.45, front_y + 0.1, 0.32), (1.53, front_y + 0.18, 0.42))
        return scene

    constructor = GraphConstructor()
    far = look_at([1.5, 1.5, 1.2], [1.5, 3.6, 0.4])
    frame = dresser(0.0).render(far, K)
    constructor.update(frame, far, EXACT.detect(frame.rgb, frame))
    graph = constructor.graph
    drawer = nodes_by_label(graph)["drawer"][0]
    handle = nodes_by_label(graph)["handle"][0]
    assert parent_of(graph, drawer.id) == ("drawer_unit", Relation.OF)

    constructor.notify_action("open", handle.id)
    opened = dresser(0.35)
    for pose in (far, look_at([1.5, 2.4, 1.1], [1.5, 3.3, 0.3])):
        frame = opened.render(pose, K)
        constructor.update(frame, pose, EXACT.detect(frame.rgb, frame))
        assert parent_of(graph, drawer.id) == ("drawer_unit", Relation.OF)
    by_label = nodes_by_label(graph)
    assert [d.id for d in by_label["drawer"]] == [drawer.id]  # moved, then views fused
    assert parent_of(graph, drawer.id) == ("drawer_unit", Relation.OF)  # off its box now
    assert parent_of(graph, handle.id) == ("drawer", Relation.OF)
    assert parent_of(graph, by_label["cup"][0].id) == ("drawer", Relation.INSIDE)


def test_a_part_moved_off_its_owner_keeps_its_owner():
    def unit(front_y: float) -> BoxScene:
        scene = BoxScene()
        scene.add(1, "drawer_unit", (1.0, 3.5, 0.0), (2.0, 4.0, 0.8))
        scene.add(2, "drawer", (1.1, front_y - 0.02, 0.3), (1.9, front_y, 0.46))
        return scene

    pose = look_at([1.5, 1.5, 1.0], [1.5, 3.6, 0.4])
    constructor = GraphConstructor()
    frame = unit(3.5).render(pose, K)
    constructor.update(frame, pose, EXACT.detect(frame.rgb, frame))
    drawer = nodes_by_label(constructor.graph)["drawer"][0]
    assert parent_of(constructor.graph, drawer.id) == ("drawer_unit", Relation.OF)
    constructor.notify_action("open", drawer.id)
    frame = unit(3.1).render(pose, K)  # only the front is seen, 0.4 m off the unit
    stats = constructor.update(frame, pose, EXACT.detect(frame.rgb, frame))
    assert stats.moved == (drawer.id,)
    assert drawer.bounds_max[1] < 3.2
    assert parent_of(constructor.graph, drawer.id) == ("drawer_unit", Relation.OF)


def test_partial_views_within_one_footprint_merge_but_stacked_boxes_stay_apart():
    pose = look_at([1.5, 0.6, 1.2], [1.5, 2.3, 0.3])
    upper = BoxScene().add(1, "sofa", (1.0, 2.0, 0.35), (2.0, 2.8, 0.85))
    lower = BoxScene().add(1, "sofa", (1.6, 2.0, 0.0), (1.9, 2.2, 0.45))  # its front leg
    constructor = GraphConstructor(GraphConstructorConfig(carve_stale_points=False))
    for scene in (upper, lower):
        frame = scene.render(pose, K)
        constructor.update(frame, pose, EXACT.detect(frame.rgb, frame))
    assert [n.label for n in constructor.graph.non_root_nodes()] == ["sofa"]

    stacked = BoxScene()
    stacked.add(1, "box", (1.2, 2.0, 0.0), (1.7, 2.5, 0.3))
    stacked.add(2, "box", (1.3, 2.1, 0.3), (1.6, 2.4, 0.55))
    constructor = GraphConstructor()
    frame = stacked.render(pose, K)
    constructor.update(frame, pose, EXACT.detect(frame.rgb, frame))
    boxes = constructor.graph.non_root_nodes()
    assert len(boxes) == 2
    top = max(boxes, key=lambda n: n.bounds_max[2])
    assert parent_of(constructor.graph, top.id) == ("box", Relation.ON)


def test_detector_confusions_are_label_votes_in_the_constructor():
    """Every pair SimDetector confuses is one the constructor treats as similar."""
    similar = GraphConstructorConfig().similar_labels
    for label, others in SimDetectorConfig().confusions.items():
        for other in others:
            assert any(label in group and other in group for group in similar), (label, other)


def test_a_book_detected_as_box_is_a_vote_not_a_ghost_node():
    scene = standard_scene()
    pose = VIEW_POSES[0]
    frame = scene.render(pose, K)
    constructor = GraphConstructor()
    constructor.update(frame, pose, EXACT.detect(frame.rgb, frame))
    book = nodes_by_label(constructor.graph)["book"][0]
    before = len(constructor.graph)
    # A partial view of the book under the confused label: too little overlap for the IoU
    # vote, but wholly inside the book's box.
    mask = frame.truth.segmentation == BOOK
    cols = np.nonzero(mask.any(axis=0))[0]
    mask[:, : (cols[0] + cols[-1]) // 2] = False
    stats = constructor.update(frame, pose, [Detection("box", 0.35, mask)])
    assert stats.created == () and stats.fused == (book.id,)
    assert len(constructor.graph) == before
    assert constructor.graph.node(book.id).label == "book"
    assert constructor.graph.node(book.id).attributes["label_votes"]["box"] == 0.35


@pytest.mark.parametrize("clears", [True, False])
def test_explored_nodes_are_no_obstruction_only_when_configured(clears: bool):
    scene = standard_scene()
    config = GraphConstructorConfig(explored_clears_obstruction=clears)
    constructor = GraphConstructor(config, space_map=VoxelMap())
    frame = scene.render(VIEW_POSES[0], K)
    constructor.update(frame, VIEW_POSES[0], EXACT.detect(frame.rgb, frame))
    table = nodes_by_label(constructor.graph)["table"][0]
    assert table.obstruction
    constructor.notify_action("sit", table.id)
    constructor.update(frame, VIEW_POSES[0], EXACT.detect(frame.rgb, frame))  # same view
    assert table.explored and table.unknown_volume_m3 > 0.01  # nothing new was seen
    assert table.obstruction is not clears


@pytest.mark.parametrize(
    ("skill", "cover", "hidden", "relation"),
    [("flip", "box", "toy", Relation.INSIDE), ("lift", "cloth", "ball", Relation.UNDER)],
)
def test_objects_revealed_by_flip_and_lift_get_their_interaction_edges(
    skill: str, cover: str, hidden: str, relation: Relation
):
    def room(cover_x: float) -> BoxScene:
        scene = BoxScene()
        height = 0.3 if cover == "box" else 0.2
        scene.add(1, cover, (cover_x, 2.0, 0.0), (cover_x + 0.4, 2.4, height))
        scene.add(2, hidden, (1.3, 2.1, 0.0), (1.5, 2.3, 0.15))  # inside the cover's box
        return scene

    pose = look_at([1.4, 0.6, 1.2], [1.4, 2.6, 0.0])
    constructor = GraphConstructor(space_map=VoxelMap())
    before = room(1.2).render(pose, K)
    constructor.update(before, pose, EXACT.detect(before.rgb, before))
    graph = constructor.graph
    (cover_node,) = nodes_by_label(graph)[cover]
    assert hidden not in nodes_by_label(graph)
    assert parent_of(graph, cover_node.id) == ("room", Relation.ON)

    constructor.notify_action(skill, cover_node.id)
    after = room(1.9).render(pose, K)  # flipped / lifted, put down beside
    stats = constructor.update(after, pose, EXACT.detect(after.rgb, after))
    by_label = nodes_by_label(graph)
    assert [n.id for n in by_label[cover]] == [cover_node.id] and cover_node.id in stats.moved
    (hidden_node,) = by_label[hidden]
    assert parent_of(graph, hidden_node.id) == (cover, relation)
    assert constructor.interaction_parent(hidden_node.id) == (cover_node.id, relation)
    assert graph.node(cover_node.id).explored


def test_a_flipped_box_does_not_take_the_next_box_seen_off_its_node():
    """After a flip, a view of the neighboring box that overlaps its node too little for
    the IoU rule (a drifted or partial view) is that box, not the flipped one (which
    landed out of this view): the flipped box keeps its node, the neighbor stays."""

    def room(b_y: float, with_a: bool) -> BoxScene:
        scene = BoxScene()
        if with_a:
            scene.add(1, "box", (1.2, 2.0, 0.0), (1.6, 2.4, 0.25))
        scene.add(2, "box", (1.2, b_y, 0.0), (1.6, b_y + 0.4, 0.25))
        return scene

    pose = look_at([1.4, 0.6, 1.4], [1.4, 2.8, 0.0])
    constructor = GraphConstructor(space_map=VoxelMap())
    before = room(2.9, with_a=True).render(pose, K)
    constructor.update(before, pose, EXACT.detect(before.rgb, before))
    a, _ = sorted(nodes_by_label(constructor.graph)["box"], key=lambda n: n.centroid[1])
    a_center = a.centroid.copy()

    constructor.notify_action("flip", a.id)
    after = room(3.35, with_a=False).render(pose, K)  # box b seen 0.45 m off its node
    constructor.update(after, pose, EXACT.detect(after.rgb, after))
    graph = constructor.graph
    assert np.linalg.norm(graph.node(a.id).centroid[:2] - a_center[:2]) < 0.2
    assert all(n.centroid[1] > 2.7 for n in nodes_by_label(graph)["box"] if n.id != a.id)


def test_a_collected_object_is_moved_in_place_far_off_and_loses_its_reveal_parent():
    """collect carries the toy 2.2 m to the blanket: beyond the 1.5 m a pushed object is
    looked for, yet the same node takes the sighting, and `under table` no longer holds."""

    def room(toy_x: float) -> BoxScene:
        scene = BoxScene(size=(5.0, 4.0, 2.0))
        scene.add(1, "table", (0.6, 2.0, 0.40), (1.6, 2.7, 0.45))
        scene.add(2, "toy", (toy_x, 2.2, 0.0), (toy_x + 0.2, 2.4, 0.2))
        return scene

    pose = look_at([2.2, 0.6, 0.9], [2.2, 2.3, 0.1])
    constructor = GraphConstructor()
    before = room(1.0).render(pose, K)
    constructor.update(before, pose, EXACT.detect(before.rgb, before))
    by_label = nodes_by_label(constructor.graph)
    table_id = by_label["table"][0].id
    toy_id = by_label["toy"][0].id
    constructor.notify_action("sit", table_id)  # the toy counts as revealed under the table
    constructor.update(before, pose, EXACT.detect(before.rgb, before))
    constructor._interactions._parents[toy_id] = (table_id, Relation.UNDER)

    constructor.notify_action("collect", toy_id)
    after = room(3.2).render(pose, K)
    stats = constructor.update(after, pose, EXACT.detect(after.rgb, after))
    graph = constructor.graph
    toys = nodes_by_label(graph)["toy"]
    assert [t.id for t in toys] == [toy_id]
    assert toy_id in stats.moved
    assert toys[0].centroid[0] > 3.1
    assert constructor.interaction_parent(toy_id) is None
    assert parent_of(graph, toy_id) != (table_id, Relation.UNDER)


def test_a_pushed_object_far_off_is_a_new_node():
    """Without a carrying skill the search radius holds: a sighting 2.2 m off is another
    object."""
    scene_a = BoxScene(size=(5.0, 4.0, 2.0)).add(1, "toy", (1.0, 2.2, 0.0), (1.2, 2.4, 0.2))
    scene_b = BoxScene(size=(5.0, 4.0, 2.0)).add(1, "toy", (3.2, 2.2, 0.0), (3.4, 2.4, 0.2))
    pose = look_at([2.2, 0.6, 0.9], [2.2, 2.3, 0.1])
    constructor = GraphConstructor()
    first = scene_a.render(pose, K)
    constructor.update(first, pose, EXACT.detect(first.rgb, first))
    toy_id = nodes_by_label(constructor.graph)["toy"][0].id
    constructor.notify_action("push", toy_id)
    second = scene_b.render(pose, K)
    stats = constructor.update(second, pose, EXACT.detect(second.rgb, second))
    assert toy_id not in stats.moved
    assert len(stats.created) == 1
