"""Fixtures: a scripted OpenAI-compatible server and planners pointed at it."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import pytest

from curiousbot.planning import EndpointConfig, LLMPlanner, LLMPlannerConfig

from .fake_llm_server import FakeLLMServer, Turn

SECRET_KEY = "sk-test-DO-NOT-LEAK-4f9a7c"


@pytest.fixture
def llm_server() -> Iterator[Callable[[list[Turn]], FakeLLMServer]]:
    """Start a server with a script; every server started is shut down afterwards."""
    started: list[FakeLLMServer] = []

    def start(script: list[Turn]) -> FakeLLMServer:
        server = FakeLLMServer(script).__enter__()
        started.append(server)
        return server

    yield start
    for server in started:
        server.__exit__(None, None, None)


def endpoint_for(server: FakeLLMServer, timeout_s: float = 2.0, retries: int = 1) -> EndpointConfig:
    return EndpointConfig(
        base_url=server.base_url,
        model="scripted-model",
        api_key=SECRET_KEY,
        timeout_s=timeout_s,
        max_retries=retries,
    )


def llm_planner(server: FakeLLMServer, **overrides) -> LLMPlanner:
    endpoint = endpoint_for(server, overrides.pop("timeout_s", 2.0), overrides.pop("retries", 1))
    return LLMPlanner(LLMPlannerConfig(endpoint=endpoint, **overrides))
