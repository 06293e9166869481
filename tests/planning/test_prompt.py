"""The prompt files: seven worked examples covering every skill and relation."""

from __future__ import annotations

from curiousbot.graph import Relation
from curiousbot.graph.serialize import serialize
from curiousbot.planning import (
    SKILLS,
    Affordances,
    PlanContext,
    RulePlanner,
    build_messages,
    load_examples,
)
from curiousbot.planning.prompt import render_query, system_prompt

from . import graphs


def test_seven_examples_cover_every_skill_relation_and_done() -> None:
    examples = load_examples()
    assert len(examples) == 7
    answered = {e.answer.skill for e in examples}
    assert answered == set(SKILLS) | {"done"}
    relations = {edge.relation for e in examples for edge in e.graph.edges()}
    assert {Relation.ON, Relation.OF, Relation.UNDER, Relation.BEHIND, Relation.INSIDE} <= relations
    assert any(e.task == "collect" for e in examples)


def test_every_example_answer_is_what_the_rule_planner_does() -> None:
    # The examples teach the same policy the built-in planner follows.
    for example in load_examples():
        step = RulePlanner().plan(example.graph, None, example.history, example.context)
        assert (step.skill, step.node_id) == (example.answer.skill, example.answer.node_id), (
            example.name
        )


def test_system_prompt_names_the_skills_and_the_format() -> None:
    text = system_prompt()
    for skill in SKILLS:
        assert f"- {skill}:" in text
    for word in ("[obstruction]", "explored", "inside", "behind", '"node_id"', "done"):
        assert word in text


def test_query_holds_task_history_distances_and_graph() -> None:
    graph = graphs.household()
    example = load_examples()[2]
    query = render_query(graph, None, example.history, PlanContext(), Affordances())
    assert query.startswith("Task: explore")
    assert "1. lift node 1: success" in query
    assert "chair (id=5): 1.17" in query
    assert "[1] chair (id=5) on room(id=root) [obstruction] unexplored actions: push" in query
    messages = build_messages(graph, None, (), PlanContext(), Affordances(), 0)
    assert [m["role"] for m in messages] == ["system", "user"]


def test_caller_text_without_actions_is_serialized_again_with_them() -> None:
    graph = graphs.household()
    plain = serialize(graph)  # what the agent passes: no `actions:` annotations
    assert "actions:" not in plain
    query = render_query(graph, plain, (), PlanContext(), Affordances())
    assert "[1] chair (id=5) on room(id=root) [obstruction] unexplored actions: push" in query
    assert query == render_query(graph, None, (), PlanContext(), Affordances())


def test_caller_text_with_actions_is_kept_and_ends_with_a_newline() -> None:
    graph = graphs.household()
    given = serialize(graph, actions=lambda node: ["push"]).rstrip("\n")
    query = render_query(graph, given, (), PlanContext(), Affordances())
    assert given + "\nWhat is the next step?" in query
    assert "[1] sofa (id=1) on room(id=root) [obstruction] unexplored actions: push" in query
