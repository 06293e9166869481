from curiousbot.graph import ObjectGraph, ObjectNode, serialize


def test_serializer_output_on_a_hand_made_graph() -> None:
    g = ObjectGraph()
    g.add_node(ObjectNode(3, "cabinet", obstruction=True))
    g.add_node(ObjectNode(4, "door"), 3, "of")
    g.add_node(ObjectNode(5, "handle", explored=True), 4, "of")
    g.add_node(ObjectNode(1, "table", obstruction=True))
    g.add_node(ObjectNode(2, "cup"), 1, "on")
    g.add_node(ObjectNode(10, "chair", explored=True))
    g.add_node(ObjectNode(11, "toy"), 10, "behind")
    g.add_edge(1, 11, "under")  # reached twice: printed in full once, then referenced
    expected = (
        "[0] room (id=root)\n"
        "  [1] table (id=1) on room(id=root) [obstruction] unexplored\n"
        "    [2] cup (id=2) on table(id=1) unexplored\n"
        "    [2] toy (id=11) under table(id=1) unexplored\n"
        "  [1] cabinet (id=3) on room(id=root) [obstruction] unexplored\n"
        "    [2] door (id=4) of cabinet(id=3) unexplored\n"
        "      [3] handle (id=5) of door(id=4) explored\n"
        "  [1] chair (id=10) on room(id=root) explored\n"
        "    [2] toy (id=11) behind chair(id=10) (see above)\n"
    )
    assert serialize(g) == expected


def test_actions_follow_and_string_ids_sort_after_ints() -> None:
    g = ObjectGraph()
    g.add_node(ObjectNode("b", "box", obstruction=True))
    g.add_node(ObjectNode(2, "cloth"))
    text = serialize(g, actions=lambda n: {"box": ["flip"], "cloth": ["lift"]}.get(n.label, []))
    assert text.splitlines()[1:] == [
        "  [1] cloth (id=2) on room(id=root) unexplored actions: lift",
        "  [1] box (id=b) on room(id=root) [obstruction] unexplored actions: flip",
    ]
