"""The constructor's stages on their own: observation, association, label votes, interaction
tracking. (test_constructor.py runs them together through `GraphConstructor.update`.)"""

from __future__ import annotations

import numpy as np
import pytest
from synthetic import CUP, VIEW_POSES, BoxScene, look_at, standard_scene

from curiousbot.graph import ObjectGraph, ObjectNode, Relation
from curiousbot.graph.skill import Skill
from curiousbot.perception import (
    Detection,
    GraphConstructor,
    GraphConstructorConfig,
    Observation,
    PerceptionError,
)
from curiousbot.perception.association import AssociationKind, AssociationRule, Associator
from curiousbot.perception.label_votes import LabelVotes
from curiousbot.perception.relations import SKILL_RELATIONS
from curiousbot.perception.tracks import Tracks
from curiousbot.robots.base import CameraIntrinsics
from curiousbot.robots.sim import SimDetector, SimDetectorConfig

K = CameraIntrinsics.from_fov(160, 120, np.deg2rad(70))
EXACT = SimDetector(SimDetectorConfig(noise=False))


def test_observe_gives_the_points_update_fuses_and_changes_nothing() -> None:
    frame = standard_scene().render(VIEW_POSES[0], K)
    detections = EXACT.detect(frame.rgb, frame)
    constructor = GraphConstructor()
    observations = constructor.observe(frame, VIEW_POSES[0], detections)
    assert len(constructor.graph) == 1 and constructor.update_count == 0
    assert 0 < len(observations) <= len(detections)
    stats = constructor.update(frame, VIEW_POSES[0], detections)
    assert len(stats.created) == len(observations)  # one new node per observation
    for observation, node_id in zip(observations, stats.created, strict=True):
        node = constructor.graph.node(node_id)
        assert node.label == observation.label
        np.testing.assert_array_equal(node.points, observation.points_m)
        low, high = observation.bounds_m
        np.testing.assert_allclose(node.bounds_min, low)
        np.testing.assert_allclose(node.bounds_max, high)
        np.testing.assert_allclose(node.centroid, observation.center_m, atol=1e-4)  # float32 mean


def test_observe_validates_its_input() -> None:
    frame = standard_scene().render(VIEW_POSES[0], K)
    constructor = GraphConstructor()
    with pytest.raises(PerceptionError, match="world_T_camera must be a finite 4x4"):
        constructor.observe(frame, np.full((4, 4), np.nan), [])
    with pytest.raises(PerceptionError, match="mask"):
        constructor.observe(frame, VIEW_POSES[0], [Detection("cup", 0.5, np.ones((3, 3), bool))])
    faint = [Detection(d.label, 0.1, d.mask) for d in EXACT.detect(frame.rgb, frame)]
    assert constructor.observe(frame, VIEW_POSES[0], faint) == []  # not above min_score


def cup_observation(label: str = "cup", shift_m: float = 0.0) -> Observation:
    rng = np.random.default_rng(0)
    points = rng.uniform([1.0, 2.0, 0.0], [1.1, 2.1, 0.12], size=(300, 3))
    points[:, 0] += shift_m
    mask = np.zeros((4, 4), bool)
    return Observation(Detection(label, 0.8, mask), points.astype(np.float32))


def graph_with_a_cup() -> ObjectGraph:
    graph = ObjectGraph()
    graph.add_node(ObjectNode(id=1, label="cup", points=cup_observation().points_m))
    return graph


@pytest.mark.parametrize(
    ("label", "shift_m", "relabel_iou", "kind", "rule"),
    [
        ("cup", 0.0, 0.5, AssociationKind.FUSE, AssociationRule.IOU),
        ("cup", 1.0, 0.5, AssociationKind.NEW, AssociationRule.NONE),  # elsewhere
        ("bottle", 0.0, 0.5, AssociationKind.FUSE, AssociationRule.LABEL_VOTE),
        ("bottle", 0.0, None, AssociationKind.NEW, AssociationRule.NONE),  # the paper's rule
    ],
)
def test_association_decides_without_changing_the_graph(
    label: str,
    shift_m: float,
    relabel_iou: float | None,
    kind: AssociationKind,
    rule: AssociationRule,
) -> None:
    graph = graph_with_a_cup()
    config = GraphConstructorConfig(relabel_iou=relabel_iou)
    associator = Associator(graph, Tracks(graph, config.association_voxel_m), config)
    association = associator.associate(cup_observation(label, shift_m), pending=None)
    assert (association.kind, association.rule) == (kind, rule)
    assert association.node_id == (None if kind is AssociationKind.NEW else 1)
    assert association.keys.size > 0
    assert len(graph) == 2 and graph.node(1).label == "cup"


def test_label_votes_sum_scores_and_ties_keep_the_label() -> None:
    node = ObjectNode(id=1, label="cup", score=0.5)
    votes = LabelVotes(node)
    assert votes.votes == {"cup": 0.5}  # made from the node's label and score
    votes.add("bottle", 0.5)
    assert votes.winner() == "cup"  # a tie keeps the current label
    votes.add("bottle", 0.25)
    assert votes.winner() == "bottle"
    other = ObjectNode(id=2, label="cup")
    LabelVotes.start(other, "cup", 0.4)
    votes.absorb(other)
    assert node.attributes["label_votes"] == {"cup": 0.9, "bottle": 0.75}


def test_skill_relations_are_the_skill_vocabulary() -> None:
    assert dict(SKILL_RELATIONS) == {skill: skill.reveals for skill in Skill}
    assert "check_bottom" not in SKILL_RELATIONS


def test_notify_action_takes_a_skill_or_its_name() -> None:
    scene = BoxScene().add(1, "box", (1.2, 2.0, 0.0), (1.6, 2.4, 0.3))
    pose = look_at([1.4, 0.6, 1.2], [1.4, 2.6, 0.0])
    frame = scene.render(pose, K)
    constructor = GraphConstructor()
    constructor.update(frame, pose, EXACT.detect(frame.rgb, frame))
    (box,) = constructor.graph.non_root_nodes()
    constructor.notify_action(Skill.FLIP, box.id)
    constructor.notify_action(" Lift ", box.id)  # parsed as Skill.parse does
    assert box.explored
    pending = constructor._interactions.pending
    assert pending is not None and pending.skill is Skill.LIFT
    assert pending.relation is Relation.UNDER
    for bad in ("check_bottom", "dance"):
        with pytest.raises(PerceptionError, match=r"unknown skill .*valid: open, flip"):
            constructor.notify_action(bad, box.id)


def test_the_interaction_window_closes() -> None:
    scene = BoxScene().add(CUP, "cup", (1.0, 2.0, 0.0), (1.1, 2.1, 0.12))
    pose = look_at([1.05, 1.0, 0.8], [1.05, 2.05, 0.0])
    frame = scene.render(pose, K)
    config = GraphConstructorConfig(moved_window_updates=3)
    constructor = GraphConstructor(config)
    detections = EXACT.detect(frame.rgb, frame)
    constructor.update(frame, pose, detections)
    (cup,) = constructor.graph.non_root_nodes()
    constructor.notify_action("collect", cup.id)
    for _ in range(3):  # the interaction window is 5 updates, the moved window 3
        assert constructor._interactions.pending is not None
        constructor.update(frame, pose, detections)
    assert constructor._interactions.pending is not None
    for _ in range(2):
        constructor.update(frame, pose, detections)
    assert constructor._interactions.pending is None
