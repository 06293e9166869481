"""GED and Object Recovery on hand-worked examples (costs as in docs/graph-format.md)."""

import pytest

from curiousbot.graph import ObjectGraph, ObjectNode
from curiousbot.graph.examples import household_ground_truth, household_prediction
from curiousbot.graph.metrics import compare_graphs, graph_edit_distance, object_recovery


def cabinet_with_toy() -> ObjectGraph:
    g = ObjectGraph()
    g.add_node(ObjectNode("cab", "cabinet"))
    g.add_node(ObjectNode("door", "door"), "cab", "of")
    g.add_node(ObjectNode("handle", "handle"), "door", "of")
    g.add_node(ObjectNode("toy", "toy"), "cab", "inside")
    g.add_node(ObjectNode("chair", "chair"))
    return g


def test_identical_graphs_with_other_ids_are_zero() -> None:
    pred = ObjectGraph()
    pred.add_node(ObjectNode(10, "chair"))
    pred.add_node(ObjectNode(11, "cabinet"))
    pred.add_node(ObjectNode(12, "door"), 11, "of")
    pred.add_node(ObjectNode(13, "handle"), 12, "of")
    pred.add_node(ObjectNode(14, "toy"), 11, "inside")
    result = compare_graphs(pred, cabinet_with_toy())
    assert result.ged == 0 and result.object_recovery == 1.0
    assert result.matching == {10: "chair", 11: "cab", 12: "door", 13: "handle", 14: "toy"}


def test_an_edge_move_counts_once() -> None:
    pred = cabinet_with_toy()
    pred.set_parent("toy", "chair", "inside")  # other parent, same relation
    assert graph_edit_distance(pred, cabinet_with_toy()) == 1
    pred.set_parent("toy", "chair", "behind")  # other parent and relation: still one move
    assert graph_edit_distance(pred, cabinet_with_toy()) == 1
    pred.set_parent("toy", "cab", "on")  # same parent, other relation
    assert graph_edit_distance(pred, cabinet_with_toy()) == 1
    assert graph_edit_distance(pred, cabinet_with_toy(), move_cost=2) == 1


def test_a_missing_node_with_its_edge_counts_twice() -> None:
    pred = cabinet_with_toy()
    pred.remove_node("toy")
    result = compare_graphs(pred, cabinet_with_toy())
    assert result.ged == 2 and result.node_edits == 1 and result.edge_edits == 1
    assert result.object_recovery == pytest.approx(4 / 5)


def test_an_extra_node_with_its_edge_counts_twice() -> None:
    pred = cabinet_with_toy()
    pred.add_node(ObjectNode("ball", "ball"), "chair", "behind")
    assert graph_edit_distance(pred, cabinet_with_toy()) == 2
    assert object_recovery(pred, cabinet_with_toy()) == 1.0


def test_a_missing_middle_node_moves_its_child() -> None:
    pred = cabinet_with_toy()
    pred.remove_node("door")  # the handle re-hangs on the root
    # add door (1) + its edge (1) + move the handle's edge from root to door (1)
    assert graph_edit_distance(pred, cabinet_with_toy()) == 3


def test_duplicate_labels_take_the_matching_with_fewest_edits() -> None:
    gt = ObjectGraph()
    gt.add_node(ObjectNode("cab_a", "cabinet"))
    gt.add_node(ObjectNode("cab_b", "cabinet"))
    gt.add_node(ObjectNode("cup", "cup"), "cab_b", "inside")
    gt.add_node(ObjectNode("ball", "ball"), "cab_a", "inside")
    pred = ObjectGraph()
    pred.add_node(ObjectNode(1, "cabinet"))
    pred.add_node(ObjectNode(2, "cabinet"))
    pred.add_node(ObjectNode(3, "cup"), 1, "inside")  # id order suggests 1 -> cab_a: wrong
    pred.add_node(ObjectNode(4, "ball"), 2, "inside")
    result = compare_graphs(pred, gt)
    assert result.ged == 0
    assert result.matching[1] == "cab_b" and result.matching[2] == "cab_a"


def test_duplicates_where_one_is_missing() -> None:
    gt = ObjectGraph()
    for name in ("t1", "t2", "t3"):
        gt.add_node(ObjectNode(name, "table"))
    gt.add_node(ObjectNode("cup", "cup"), "t3", "on")
    pred = ObjectGraph()
    pred.add_node(ObjectNode(1, "table"))
    pred.add_node(ObjectNode(2, "table"))
    pred.add_node(ObjectNode(3, "cup"), 2, "on")
    result = compare_graphs(pred, gt)
    assert result.ged == 2  # one table and its floor edge are missing
    assert result.object_recovery == pytest.approx(3 / 4)


def test_eight_duplicates_per_label_stay_exact() -> None:
    gt, pred = ObjectGraph(), ObjectGraph()
    for i in range(8):
        gt.add_node(ObjectNode(f"drawer{i}", "drawer"))
        gt.add_node(ObjectNode(f"handle{i}", "handle"), f"drawer{i}", "of")
        gt.add_node(ObjectNode(f"toy{i}", "toy" if i % 2 else "cup"), f"drawer{i}", "inside")
    order = [3, 6, 0, 7, 1, 5, 2, 4]  # the prediction lists drawers in another order
    for k, i in enumerate(order):
        pred.add_node(ObjectNode(100 + k, "drawer"))
        pred.add_node(ObjectNode(200 + k, "handle"), 100 + k, "of")
        pred.add_node(ObjectNode(300 + k, "toy" if i % 2 else "cup"), 100 + k, "inside")
    pred.set_parent(300, 101, "inside")  # one wrong container
    result = compare_graphs(pred, gt)
    assert result.exact and result.ged == 1


def test_over_eight_duplicates_fall_back_to_an_upper_bound() -> None:
    gt, pred = ObjectGraph(), ObjectGraph()
    for i in range(10):
        gt.add_node(ObjectNode(f"b{i}", "box"))
        gt.add_node(ObjectNode(f"c{i}", "cup"), f"b{i}", "inside")
    for i in reversed(range(10)):  # listed in another order, one cup on the floor
        pred.add_node(ObjectNode(i, "box"))
        pred.add_node(ObjectNode(100 + i, "cup"), None if i == 4 else i, "inside")
    result = compare_graphs(pred, gt)
    assert not result.exact and result.ged == 1  # the true GED is 1: the bound is tight here
    assert "box" in result.approximation and "cup" in result.approximation
    assert result.matching[100] == "c0" and result.matching[0] == "b0"


def test_a_matching_that_meets_the_lower_bound_is_exact_at_any_size() -> None:
    gt, pred = ObjectGraph(), ObjectGraph()
    for i in range(10):
        gt.add_node(ObjectNode(f"b{i}", "box"))
        pred.add_node(ObjectNode(i, "box"))
    result = compare_graphs(pred, gt)
    assert result.exact and result.ged == 0 and result.approximation == ""


def test_household_example() -> None:
    result = compare_graphs(household_prediction(), household_ground_truth())
    # missing shoe + its edge (2); toy 8 hangs on the root instead of behind the chair (1)
    assert result.ged == 3
    assert result.object_recovery == pytest.approx(9 / 10)


def test_neighborhood_features_stay_small_in_a_dense_graph() -> None:
    """A node with 40 cups in each of 40 boxes has 1,600 alike grandchildren: the
    assignment's features count them up to MAX_FEATURE_UNITS, not one feature each (a
    60 x 60 lattice of boxes took 281 s to compare with itself)."""
    from curiousbot.graph.metrics import MAX_FEATURE_UNITS, _child_counts, _features

    g = ObjectGraph()
    g.add_node(ObjectNode(1, "shelf"))
    for box in range(2, 42):
        g.add_node(ObjectNode(box, "box"), 1, "on")
        for cup in range(40):
            g.add_node(ObjectNode(box * 100 + cup, "cup"), box, "inside")
    labels = {node.id: node.label for node in g}
    features = _features(g, 1, labels, None, _child_counts(g))
    grandchildren = [key for key in features if key[0] == "out2"]  # type: ignore[index]
    assert len(grandchildren) == MAX_FEATURE_UNITS
    assert len(features) == 1 + 2 * MAX_FEATURE_UNITS  # the room, 40 boxes, 1,600 cups
