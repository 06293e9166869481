"""Tolerant parsing and strict validation of planner replies."""

from __future__ import annotations

import json

import pytest
from hypothesis import given
from hypothesis import strategies as st

from curiousbot.errors import PlannerReplyError
from curiousbot.planning import SKILLS, Affordances, parse_reply, validate_step
from curiousbot.planning.reply import match_node_id

from . import graphs


@pytest.mark.parametrize(
    ("text", "skill", "node"),
    [
        ('{"skill": "open", "node_id": 3}', "open", 3),
        ('```json\n{"skill": "flip", "node_id": 2, "reason": "r"}\n```', "flip", 2),
        ('I think {"action": "PUSH", "target": "4"} is best.', "push", "4"),
        ('```\n{"skill": "sit", "node": 1}\n```', "sit", 1),
        ('{"note": "thinking"} then {"skill": "lift", "id": 7}', "lift", 7),
        ('{"done": true, "reason": "all clear"}', "done", None),
        ('{"skill": "done", "node_id": null}', "done", None),
    ],
)
def test_replies_in_many_shapes_are_parsed(text, skill, node) -> None:
    parsed = parse_reply(text)
    assert (parsed.skill, parsed.node_id) == (skill, node)


@pytest.mark.parametrize(
    ("text", "skill", "node"),
    [
        # thinking with a draft step, then the final answer
        (
            '<think>maybe {"skill": "flip", "node_id": 2}</think> {"skill": "lift", "node_id": 1}',
            "lift",
            1,
        ),
        (
            '<think>\n{"skill": "flip", "node_id": 2}\nno wait\n</think>\n```json\n'
            '{"skill": "open", "node_id": 3}\n```',
            "open",
            3,
        ),
        # a server that dropped the opening tag
        ('draft {"skill": "flip", "node_id": 2} </think> {"skill": "sit", "node_id": 5}', "sit", 5),
        # a fenced object wins over bare ones before and after it
        (
            'Not {"skill": "flip", "node_id": 2}.\n```json\n{"skill": "lift", "node_id": 1}\n```\n'
            'e.g. {"skill": "push", "node_id": 4}',
            "lift",
            1,
        ),
        # without a fence the last step stated is the answer
        (
            'First idea: {"skill": "flip", "node_id": 2}. Final: {"skill": "lift", "node_id": 1}',
            "lift",
            1,
        ),
        ('{"skill": "lift", "node_id": 1} {"reason": "an afterthought"}', "lift", 1),
        # nested step objects
        ('{"answer": {"skill": "push", "node_id": 4}}', "push", 4),
        # Python dict syntax, as a last resort
        ("{'skill': 'open', 'node_id': 3, 'reason': None}", "open", 3),
        ("Answer: {'skill': 'done', 'node_id': null}", "done", None),
    ],
)
def test_the_final_answer_is_taken_not_a_draft(text, skill, node) -> None:
    parsed = parse_reply(text)
    assert (parsed.skill, parsed.node_id) == (skill, node)


def test_a_reply_that_only_thinks_has_no_step() -> None:
    with pytest.raises(PlannerReplyError, match="no JSON object"):
        parse_reply('<think>{"skill": "flip", "node_id": 2}</think> I am not sure.')


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "empty"),
        ("   \n", "empty"),
        (None, "empty"),
        ("open the cabinet please", "no JSON object"),
        ('{"node_id": 3}', 'no "skill" field'),
        ('{"skill": "open", "node_id": 3', "no JSON object"),
    ],
)
def test_replies_without_a_step_raise(text, message) -> None:
    with pytest.raises(PlannerReplyError, match=message):
        parse_reply(text)


def test_ids_match_in_several_spellings() -> None:
    graph = graphs.household()
    for raw in (4, "4", " 4 ", "id=4", "node 4", "#4", 4.0):
        assert match_node_id(graph, raw) == 4
    for raw in (None, True, "forty", 99, "room"):
        assert match_node_id(graph, raw) is None
    assert match_node_id(graph, "root") == "root"


def test_validation_checks_skill_node_and_fit() -> None:
    graph = graphs.household()
    affordances = Affordances()
    assert validate_step(graph, parse_reply('{"skill": "push", "node_id": 5}'), affordances) == (
        "push",
        5,
    )
    with pytest.raises(PlannerReplyError, match="unknown skill 'grab'; valid skills: open"):
        validate_step(graph, parse_reply('{"skill": "grab", "node_id": 5}'), affordances)
    with pytest.raises(PlannerReplyError, match=r"node_id 77 is not an object.*valid ids: 1, 2"):
        validate_step(graph, parse_reply('{"skill": "push", "node_id": 77}'), affordances)
    with pytest.raises(PlannerReplyError, match="not an object"):
        validate_step(graph, parse_reply('{"skill": "push", "node_id": "root"}'), affordances)
    with pytest.raises(PlannerReplyError, match='needs a "node_id"'):
        validate_step(graph, parse_reply('{"skill": "push"}'), affordances)
    with pytest.raises(PlannerReplyError, match="sofa affords no skill"):
        validate_step(graph, parse_reply('{"skill": "push", "node_id": 1}'), affordances)
    for handle_part in (6, 7, 8):  # cabinet, door, handle all take `open`
        reply = parse_reply(json.dumps({"skill": "open", "node_id": handle_part}))
        assert validate_step(graph, reply, affordances) == ("open", handle_part)


@given(st.text(max_size=200))
def test_parsing_any_text_either_gives_a_step_or_a_clear_error(text: str) -> None:
    try:
        parsed = parse_reply(text)
    except PlannerReplyError as exc:
        assert str(exc)
    else:
        assert isinstance(parsed.skill, str)


@given(st.sampled_from(SKILLS), st.integers(1, 11), st.text(max_size=40))
def test_a_json_step_survives_any_prose_around_it(skill: str, node: int, prose: str) -> None:
    step = json.dumps({"skill": skill, "node_id": node})
    parsed = parse_reply(f"{prose.replace('{', '(')}\n{step}\n")
    assert (parsed.skill, parsed.node_id) == (skill, node)


def test_validation_rejects_explored_nodes() -> None:
    graph = graphs.lift_cloth()
    graph.node(2).explored = True
    affordances = Affordances()
    assert validate_step(graph, parse_reply('{"skill": "lift", "node_id": 1}'), affordances)
    with pytest.raises(PlannerReplyError, match=r"node 2 \(cloth\) is explored already"):
        validate_step(graph, parse_reply('{"skill": "lift", "node_id": 2}'), affordances)
