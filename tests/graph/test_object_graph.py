import numpy as np
import pytest

from curiousbot.errors import GraphError
from curiousbot.graph import ObjectGraph, ObjectNode, Relation


def make_cabinet_graph() -> ObjectGraph:
    g = ObjectGraph()
    g.add_node(ObjectNode(1, "cabinet", score=0.5))
    g.add_node(ObjectNode(2, "door"), 1, "of")
    g.add_node(ObjectNode(3, "handle"), 2, Relation.OF)
    return g


def test_nodes_hang_from_the_root_until_they_get_a_parent() -> None:
    g = ObjectGraph()
    g.add_node(ObjectNode(1, "table"))
    g.add_node(ObjectNode(2, "cup"))
    assert g.parents(2) == [("root", Relation.ON)]
    g.add_edge(1, 2, "on")
    assert g.parents(2) == [(1, Relation.ON)]
    g.remove_node(1)
    assert g.parents(2) == [("root", Relation.ON)]


def test_geometry_follows_points() -> None:
    node = ObjectNode(1, "box", points=np.array([[0, 0, 0], [1, 2, 3]]))
    assert node.points.dtype == np.float32
    np.testing.assert_allclose(node.bounds_min, [0, 0, 0])
    np.testing.assert_allclose(node.bounds_max, [1, 2, 3])
    np.testing.assert_allclose(node.centroid, [0.5, 1, 1.5])
    node.merge_points([[3, 3, 3]])
    np.testing.assert_allclose(node.bounds_max, [3, 3, 3])
    np.testing.assert_allclose(node.extent, [3, 3, 3])
    with pytest.raises(ValueError, match="Nx3"):
        node.set_points(np.zeros((4, 2)))


def test_cycles_self_loops_and_root_edits_are_refused() -> None:
    g = make_cabinet_graph()
    with pytest.raises(GraphError, match="cycle"):
        g.add_edge(3, 1, "inside")
    with pytest.raises(GraphError, match="itself"):
        g.add_edge(2, 2, "on")
    with pytest.raises(GraphError, match="root"):
        g.remove_node("root")
    with pytest.raises(GraphError, match="already exists"):
        g.add_node(ObjectNode(1, "chair"))
    with pytest.raises(GraphError, match="no node with id 9; known ids: 1, 2, 3, 'root'"):
        g.node(9)


def test_fuse_merges_points_state_and_edges() -> None:
    g = make_cabinet_graph()
    g.add_node(ObjectNode(4, "cabinet", score=0.9, points=[[1, 1, 1]], num_observations=2))
    g.add_node(ObjectNode(5, "cup"), 4, "inside")
    g.node(1).set_points([[0, 0, 0]])
    g.fuse(1, 4)
    assert 4 not in g
    kept = g.node(1)
    assert kept.score == 0.9 and kept.num_observations == 3 and len(kept.points) == 2
    assert g.children(1) == [(2, Relation.OF), (5, Relation.INSIDE)]


def test_dfs_is_depth_first_in_id_order_and_marks_repeats() -> None:
    g = make_cabinet_graph()
    g.add_node(ObjectNode(4, "chair"))
    g.add_node(ObjectNode(5, "toy"), 1, "inside")
    g.add_edge(4, 5, "behind")
    visits = [(v.node.id, v.depth, v.repeated) for v in g.dfs()]
    assert visits == [
        ("root", 0, False),
        (1, 1, False),
        (2, 2, False),
        (3, 3, False),
        (5, 2, False),
        (4, 1, False),
        (5, 2, True),
    ]
    assert g.depth(3) == 3


def test_set_parent_replaces_all_parents_and_next_id_is_fresh() -> None:
    g = make_cabinet_graph()
    g.add_node(ObjectNode("chair", "chair"))
    g.add_edge("chair", 3, "behind")
    g.set_parent(3, 1, "of")
    assert g.parents(3) == [(1, Relation.OF)]
    assert g.next_id() == 4
