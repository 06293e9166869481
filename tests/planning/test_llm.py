"""The LLM planner through the real `openai` client against a scripted local server."""

from __future__ import annotations

import json
import logging

import pytest

from curiousbot.errors import MissingDependencyError
from curiousbot.graph.serialize import serialize
from curiousbot.planning import (
    ChatEndpoint,
    EndpointConfig,
    ExecutedStep,
    LLMPlanner,
    LLMPlannerConfig,
    PlanContext,
    PlanStep,
    PromptError,
)
from curiousbot.planning.client import safe_url

from . import graphs
from .conftest import SECRET_KEY, llm_planner
from .fake_llm_server import Turn

GOOD = '{"skill": "lift", "node_id": 1, "reason": "cloth 1 hides space"}'
GOOD_DONE = '{"skill": "done", "node_id": null, "reason": "nothing left"}'


def test_good_reply_is_the_step(llm_server) -> None:
    server = llm_server([Turn(GOOD)])
    planner = llm_planner(server)
    step = planner.plan(graphs.lift_cloth())
    assert (step.skill, step.node_id, step.planner) == ("lift", 1, "llm")
    assert step.reason == "cloth 1 hides space"
    assert planner.last_record.outcome == "ok"
    request = server.requests[0]
    assert request["model"] == "scripted-model"
    roles = [m["role"] for m in request["messages"]]
    assert roles == ["system"] + ["user", "assistant"] * 7 + ["user"]
    assert "[obstruction]" in request["messages"][-1]["content"]
    assert "cloth (id=1)" in request["messages"][-1]["content"]


def test_reply_wrapped_in_prose_is_parsed(llm_server) -> None:
    prose = (
        "Looking at the graph, the nearest obstruction is the cloth.\n"
        '```json\n{"skill": "Lift", "node_id": "2", "reason": "far cloth"}\n```\nHope this helps!'
    )
    server = llm_server([Turn(prose)])
    step = llm_planner(server).plan(graphs.lift_cloth())
    assert (step.skill, step.node_id) == ("lift", 2)


def test_unknown_skill_is_sent_back_and_repaired(llm_server) -> None:
    server = llm_server([Turn('{"skill": "teleport", "node_id": 1}'), Turn(GOOD)])
    planner = llm_planner(server)
    step = planner.plan(graphs.lift_cloth())
    assert (step.skill, step.node_id, step.planner) == ("lift", 1, "llm")
    record = planner.last_record
    assert record.outcome == "repaired" and len(record.attempts) == 2
    assert "unknown skill 'teleport'" in record.attempts[0].error
    feedback = server.requests[1]["messages"]
    assert feedback[-2] == {"role": "assistant", "content": '{"skill": "teleport", "node_id": 1}'}
    assert "valid skills: open, flip, lift, push, sit, collect" in feedback[-1]["content"]


def test_missing_node_falls_back_to_rules_after_the_repairs(llm_server) -> None:
    bad = '{"skill": "lift", "node_id": 42}'
    server = llm_server([Turn(bad)] * 3)
    planner = llm_planner(server, max_repairs=2)
    step = planner.plan(graphs.lift_cloth())
    assert (step.skill, step.node_id, step.planner) == ("lift", 1, "llm>rule")
    record = planner.last_record
    assert record.outcome == "fallback" and len(server.requests) == 3
    assert all("node_id 42 is not an object" in a.error for a in record.attempts)
    assert "node_id 42" in record.failure


def test_missing_node_stops_cleanly_when_configured(llm_server) -> None:
    server = llm_server([Turn('{"skill": "lift", "node_id": 42}')] * 2)
    planner = llm_planner(server, max_repairs=1, on_failure="stop")
    step = planner.plan(graphs.lift_cloth())
    assert step.done and step.planner == "llm" and "stopped" in step.reason
    assert planner.last_record.outcome == "stopped" and len(server.requests) == 2


def test_skill_that_does_not_fit_the_node_is_rejected(llm_server) -> None:
    server = llm_server([Turn('{"skill": "open", "node_id": 1}'), Turn(GOOD)])
    planner = llm_planner(server)
    planner.plan(graphs.lift_cloth())
    error = planner.last_record.attempts[0].error
    assert "does not fit node 1 (cloth): cloth affords 'lift'" in error


@pytest.mark.parametrize("turn", [Turn(""), Turn(None), Turn(no_choices=True)])
def test_empty_reply_is_repaired(llm_server, turn) -> None:
    server = llm_server([turn, Turn(GOOD)])
    planner = llm_planner(server)
    step = planner.plan(graphs.lift_cloth())
    assert (step.skill, step.node_id) == ("lift", 1)
    assert "empty" in planner.last_record.attempts[0].error


def test_http_500_then_success_is_retried_by_the_client(llm_server) -> None:
    server = llm_server([Turn(status=500), Turn(GOOD)])
    planner = llm_planner(server, retries=2)
    step = planner.plan(graphs.lift_cloth())
    assert (step.skill, step.planner) == ("lift", "llm")
    assert len(server.requests) == 2 and planner.last_record.outcome == "ok"


def test_rate_limit_then_success_is_retried(llm_server) -> None:
    server = llm_server([Turn(status=429), Turn(GOOD)])
    planner = llm_planner(server, retries=1)
    assert planner.plan(graphs.lift_cloth()).planner == "llm"
    assert len(server.requests) == 2 and planner.last_record.outcome == "ok"
    assert len(planner.last_record.attempts) == 1  # the retry is the client's, not a repair


def test_rate_limit_without_retry_after_backs_off_and_succeeds(llm_server) -> None:
    server = llm_server([Turn(status=429, retry_after=False), Turn(GOOD)])
    planner = llm_planner(server, retries=1, timeout_s=2.0)
    step = planner.plan(graphs.lift_cloth())
    assert (step.skill, step.planner) == ("lift", "llm")
    assert len(server.requests) == 2
    assert planner.last_record.elapsed_s < 2.0  # the client's own backoff, about 0.5 s


@pytest.mark.parametrize(
    ("content", "step"),
    [
        (
            [
                {"type": "text", "text": '{"skill": "lift", '},
                {"type": "text", "text": '"node_id": 2}'},
            ],
            ("lift", 2),
        ),
        (
            [{"type": "image_url", "image_url": {"url": "x"}}, {"type": "text", "text": GOOD}],
            ("lift", 1),
        ),
    ],
)
def test_reply_content_as_a_list_of_parts_is_joined(llm_server, content, step) -> None:
    server = llm_server([Turn(content)])
    planner = llm_planner(server)
    decided = planner.plan(graphs.lift_cloth())
    assert (decided.skill, decided.node_id, decided.planner) == (*step, "llm")
    assert planner.last_record.attempts[0].error is None


@pytest.mark.parametrize("content", [42, 3.5, {"skill": "lift"}, [{"type": "image_url"}], True])
def test_reply_content_that_is_not_text_counts_as_empty(llm_server, content) -> None:
    server = llm_server([Turn(content), Turn(GOOD)])
    planner = llm_planner(server)
    step = planner.plan(graphs.lift_cloth())
    assert (step.skill, step.node_id, step.planner) == ("lift", 1, "llm")
    record = planner.last_record
    assert record.outcome == "repaired" and "empty" in record.attempts[0].error


@pytest.mark.parametrize(
    "body", [b'{"id": "x", "choices": [', b"not json at all", b"\xff\xfe", b'"just a string"']
)
def test_broken_200_body_is_an_endpoint_failure_and_falls_back(llm_server, body) -> None:
    server = llm_server([Turn(raw_body=body)])
    planner = llm_planner(server, retries=0)
    step = planner.plan(graphs.lift_cloth())
    assert step.planner == "llm>rule" and step.skill == "lift"
    assert planner.last_record.outcome == "fallback"
    assert "endpoint failed" in planner.last_record.failure
    assert len(server.requests) == 1


def test_short_placeholder_keys_are_not_redacted(llm_server) -> None:
    server = llm_server([])
    for short in ("k", "EMPTY", "1234567"):
        endpoint = ChatEndpoint(EndpointConfig(base_url=server.base_url, api_key=short), env={})
        text = f"Keep {short} and the word kEMPTY1234567 as they are"
        assert endpoint.redact(text) == text
    endpoint = ChatEndpoint(EndpointConfig(base_url=server.base_url, api_key="12345678"), env={})
    assert endpoint.redact("key 12345678 twice 12345678") == "key *** twice ***"


def test_persistent_500_falls_back(llm_server) -> None:
    server = llm_server([Turn(status=500)] * 3)
    planner = llm_planner(server, retries=1)
    step = planner.plan(graphs.lift_cloth())
    assert step.planner == "llm>rule" and step.skill == "lift"
    assert "InternalServerError" in planner.last_record.failure
    assert len(server.requests) == 2  # one try plus one retry, no repair turns


def test_timeout_falls_back_within_bounded_time(llm_server) -> None:
    server = llm_server([Turn(GOOD, delay_s=1.5)] * 2)
    planner = llm_planner(server, timeout_s=0.3, retries=0)
    step = planner.plan(graphs.lift_cloth())
    assert step.planner == "llm>rule"
    record = planner.last_record
    assert "APITimeoutError" in record.failure and record.elapsed_s < 1.5


def test_timeout_stops_cleanly_when_configured(llm_server) -> None:
    server = llm_server([Turn(GOOD, delay_s=1.5)])
    planner = llm_planner(server, timeout_s=0.3, retries=0, on_failure="stop")
    step = planner.plan(graphs.lift_cloth())
    assert step.done and planner.last_record.outcome == "stopped"


def test_open_on_a_cabinet_is_resolved_to_a_handle_not_opened_yet(llm_server) -> None:
    server = llm_server([Turn('{"skill": "open", "node_id": 6, "reason": "closed"}')] * 2)
    graph = graphs.household()
    planner = llm_planner(server)
    context = PlanContext(robot_xy_m=(0.0, 0.0))
    step = planner.plan(graph, context=context)
    assert (step.skill, step.node_id) == ("open", 10)
    assert "cabinet 6" in step.reason
    opened = [ExecutedStep(step, success=True)]
    assert planner.plan(graph, history=opened, context=context).node_id == 8
    assert "1. open node 10: success" in planner.last_record.query
    assert "Object graph:" in planner.last_record.query


def test_done_reply_ends_the_run(llm_server) -> None:
    server = llm_server([Turn('Nothing left. {"skill": "done", "node_id": null}')])
    assert llm_planner(server).plan(graphs.lift_cloth()).done


def test_examples_k_uses_the_first_k(llm_server) -> None:
    server = llm_server([Turn(GOOD), Turn(GOOD)])
    llm_planner(server, examples=3).plan(graphs.lift_cloth())
    llm_planner(server, examples=1).plan(graphs.lift_cloth())
    three, one = (r["messages"] for r in server.requests)
    assert len(three) == 1 + 2 * 3 + 1 and len(one) == 1 + 2 + 1
    assert three[1] == one[1]  # the first example is the same in both
    with pytest.raises(PromptError, match="examples=8 is out of range; valid: 0 to 7"):
        llm_planner(server, examples=8)


def test_the_key_never_reaches_logs_reprs_or_records(llm_server, caplog) -> None:
    caplog.set_level(logging.DEBUG)
    server = llm_server(
        [Turn(status=500), Turn(f"my key is {SECRET_KEY}"), Turn(GOOD), Turn(delay_s=1.0)]
    )
    planner = llm_planner(server, timeout_s=0.3, retries=1)
    planner.plan(graphs.lift_cloth())
    planner.plan(graphs.lift_cloth())
    assert server.headers[0]["authorization"] == f"Bearer {SECRET_KEY}"  # it is sent...
    records = json.dumps([r.to_dict() for r in planner.records])
    texts = [caplog.text, repr(planner), repr(planner.endpoint), repr(planner.config), records]
    texts.append(planner.config.model_dump_json())
    for text in texts:  # ...and nowhere else
        assert SECRET_KEY not in text
    assert "***" in records  # the model echoed the key; the record keeps it redacted


def test_endpoint_settings_come_from_the_environment(llm_server) -> None:
    server = llm_server([Turn(GOOD)])
    env = {
        "CURIOUSBOT_LLM_BASE_URL": server.base_url,
        "CURIOUSBOT_LLM_MODEL": "env-model",
        "OPENAI_API_KEY": SECRET_KEY,
    }
    endpoint = ChatEndpoint(EndpointConfig(timeout_s=2.0), env=env)
    planner = LLMPlanner(LLMPlannerConfig(), endpoint=endpoint)
    assert planner.plan(graphs.lift_cloth()).skill == "lift"
    assert server.requests[0]["model"] == "env-model"
    assert server.headers[0]["authorization"] == f"Bearer {SECRET_KEY}"
    assert planner.last_record.endpoint == {"base_url": server.base_url, "model": "env-model"}


def test_local_server_needs_no_key(llm_server) -> None:
    server = llm_server([Turn(GOOD)])
    endpoint = ChatEndpoint(EndpointConfig(base_url=server.base_url), env={})
    assert LLMPlanner(endpoint=endpoint).plan(graphs.lift_cloth()).skill == "lift"


def test_no_endpoint_at_all_is_a_clear_error() -> None:
    with pytest.raises(MissingDependencyError, match="CURIOUSBOT_LLM_API_KEY"):
        ChatEndpoint(EndpointConfig(), env={})


def test_unreachable_endpoint_falls_back() -> None:
    endpoint = ChatEndpoint(
        EndpointConfig(base_url="http://127.0.0.1:9/v1", timeout_s=0.5, max_retries=0), env={}
    )
    planner = LLMPlanner(endpoint=endpoint)
    step = planner.plan(graphs.lift_cloth())
    assert step.planner == "llm>rule" and "APIConnectionError" in planner.last_record.failure


def test_request_options_reach_the_server(llm_server) -> None:
    server = llm_server([Turn(GOOD)])
    config = EndpointConfig(
        base_url=server.base_url, model="m", temperature=0.2, max_tokens=64, json_mode=True
    )
    LLMPlanner(endpoint=ChatEndpoint(config, env={})).plan(graphs.lift_cloth())
    body = server.requests[0]
    assert body["temperature"] == 0.2 and body["max_tokens"] == 64
    assert body["response_format"] == {"type": "json_object"}


def test_recorded_urls_drop_credentials_and_queries() -> None:
    assert safe_url("https://user:pw@api.example.com:8443/v1?key=abc#x") == (
        "https://api.example.com:8443/v1"
    )
    assert safe_url(None) is None


def test_acting_again_on_an_explored_node_is_rejected(llm_server) -> None:
    graph = graphs.lift_cloth()
    graph.node(1).explored = True
    server = llm_server([Turn(GOOD), Turn('{"skill": "lift", "node_id": 2}')])
    planner = llm_planner(server)
    step = planner.plan(graph)
    assert (step.skill, step.node_id, step.planner) == ("lift", 2, "llm")
    error = planner.last_record.attempts[0].error
    assert "node 1 (cloth) is explored already" in error
    assert "is explored already" in server.requests[1]["messages"][-1]["content"]


def test_an_explored_cabinet_names_its_unexplored_handles(llm_server) -> None:
    graph = graphs.household()
    graph.node(6).explored = graph.node(8).explored = True
    reply = '{"skill": "open", "node_id": 6}'
    server = llm_server([Turn(reply), Turn('{"skill": "open", "node_id": 10}')])
    planner = llm_planner(server)
    assert planner.plan(graph).node_id == 10
    error = planner.last_record.attempts[0].error
    assert "6 (cabinet) is explored already (the robot acted on it)" in error
    assert "its unexplored parts that take 'open': 10;" in error


def test_a_target_that_failed_too_often_is_given_up(llm_server) -> None:
    fail = ExecutedStep(PlanStep("lift", 1), success=False)
    server = llm_server([Turn(GOOD), Turn(GOOD), Turn('{"skill": "lift", "node_id": 2}')])
    planner = llm_planner(server)  # rules.max_failures_per_node = 2
    assert planner.plan(graphs.lift_cloth(), history=[fail]).node_id == 1  # one failure: retry
    step = planner.plan(graphs.lift_cloth(), history=[fail, fail])
    assert (step.node_id, step.planner) == (2, "llm")
    error = planner.last_record.attempts[0].error
    assert "lift on node 1 (cloth) failed 2 times and is given up" in error


def test_open_on_a_cabinet_skips_given_up_handles_then_gives_up(llm_server) -> None:
    graph = graphs.household()
    fail10 = ExecutedStep(PlanStep("open", 10), success=False)
    server = llm_server([Turn('{"skill": "open", "node_id": 6}')] * 2 + [Turn(GOOD_DONE)])
    planner = llm_planner(server, max_repairs=1)
    step = planner.plan(graph, history=[fail10, fail10], context=PlanContext(robot_xy_m=(0, 0)))
    assert (step.skill, step.node_id) == ("open", 8)  # handle 10 is nearer but given up
    opened8 = ExecutedStep(PlanStep("open", 8), success=True)
    step = planner.plan(graph, history=[fail10, fail10, opened8])
    assert (
        "every handle of cabinet 6 was opened or given up" in planner.last_record.attempts[0].error
    )
    assert step.done and planner.last_record.outcome == "repaired"


def test_plain_serialized_text_from_the_agent_gets_the_actions(llm_server) -> None:
    server = llm_server([Turn(GOOD)])
    graph = graphs.lift_cloth()
    llm_planner(server, examples=0).plan(graph, serialize(graph))  # as the agent passes it
    query = server.requests[0]["messages"][-1]["content"]
    assert "cloth (id=1) on room(id=root) [obstruction] unexplored actions: lift\n" in query
    assert query.endswith("unexplored\nWhat is the next step? Reply with one JSON object.")
