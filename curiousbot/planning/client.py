"""One OpenAI-compatible chat endpoint (OpenAI, vLLM, Ollama, llama.cpp server, ...).

Settings come from the config, else from the environment:
`CURIOUSBOT_LLM_BASE_URL` (or `OPENAI_BASE_URL`), `CURIOUSBOT_LLM_MODEL`,
`CURIOUSBOT_LLM_API_KEY` (or `OPENAI_API_KEY`). Timeouts and retries with exponential
backoff on 429, 5xx, timeouts and dropped connections are the `openai` client's own
(`max_retries`, honouring `Retry-After`). The key is held as a `SecretStr`, is never
logged or recorded, and is scrubbed from error messages before they travel further.

Servers differ in what they send back: the reply content may be a string, a list of
content parts or something else entirely, and a 200 response may carry a broken body.
`complete` always returns text or None, and every failure is an `EndpointError`.
"""

from __future__ import annotations

import json
import logging
import os
import time
from collections.abc import Mapping
from typing import Any
from urllib.parse import urlsplit, urlunsplit

from pydantic import BaseModel, ConfigDict, Field, SecretStr, ValidationError

from curiousbot.errors import CuriousbotError, MissingDependencyError

log = logging.getLogger(__name__)

ENV_BASE_URL = ("CURIOUSBOT_LLM_BASE_URL", "OPENAI_BASE_URL")
ENV_MODEL = ("CURIOUSBOT_LLM_MODEL",)
ENV_API_KEY = ("CURIOUSBOT_LLM_API_KEY", "OPENAI_API_KEY")
DEFAULT_MODEL = "gpt-4o"  # the paper's planner model
NO_KEY = "no-key"  # local servers (vLLM, Ollama, llama.cpp) accept any key
MIN_REDACTED_KEY_CHARS = 8
"""Shorter keys (`k`, `EMPTY`: placeholders of local servers) are not secrets, and
replacing every occurrence of them would garble replies and errors."""


class EndpointError(CuriousbotError):
    """The endpoint could not be reached or kept failing after its retries."""


class EndpointConfig(BaseModel):
    """Where the model is served and how patiently to talk to it."""

    model_config = ConfigDict(extra="forbid")

    base_url: str | None = Field(None, description="OpenAI-compatible base URL (…/v1).")
    model: str | None = Field(None, description=f"Model name; default {DEFAULT_MODEL!r}.")
    api_key: SecretStr | None = Field(None, description="API key; never logged.")
    timeout_s: float = Field(30.0, gt=0.0, description="Per-request timeout in seconds.")
    max_retries: int = Field(3, ge=0, description="Retries on 429/5xx/timeouts, with backoff.")
    temperature: float = Field(0.0, ge=0.0, le=2.0)
    max_tokens: int | None = Field(None, gt=0, description="Reply length cap (None: unset).")
    json_mode: bool = Field(
        False, description="Ask for a JSON reply (response_format json_object), if served."
    )


def _first_env(env: Mapping[str, str], names: tuple[str, ...]) -> str | None:
    for name in names:
        value = env.get(name)
        if value:
            return value
    return None


def content_text(content: Any) -> str | None:
    """The text of a reply's `content`: a string as is; of a list of content parts, the
    text parts joined (image, audio or reasoning parts left out); None for anything else
    (a number, an object, no content)."""
    if isinstance(content, str):
        return content
    if not isinstance(content, list):
        return None
    texts: list[str] = []
    for part in content:
        if isinstance(part, str):
            texts.append(part)
            continue
        if isinstance(part, Mapping):
            kind, text = part.get("type"), part.get("text")
        else:
            kind, text = getattr(part, "type", None), getattr(part, "text", None)
        if kind in (None, "text", "output_text") and isinstance(text, str):
            texts.append(text)
    return "".join(texts) if texts else None


def safe_url(url: str | None) -> str | None:
    """The URL without user info, query or fragment (safe to log and record)."""
    if url is None:
        return None
    parts = urlsplit(url)
    host = parts.hostname or ""
    netloc = f"{host}:{parts.port}" if parts.port else host
    return urlunsplit((parts.scheme, netloc, parts.path, "", ""))


class ChatEndpoint:
    """A thin wrapper over `openai.OpenAI` that returns the reply text of one request."""

    def __init__(
        self, config: EndpointConfig | None = None, env: Mapping[str, str] | None = None
    ) -> None:
        config = config or EndpointConfig()
        env = os.environ if env is None else env
        self.base_url = config.base_url or _first_env(env, ENV_BASE_URL)
        self.model = config.model or _first_env(env, ENV_MODEL) or DEFAULT_MODEL
        key = config.api_key.get_secret_value() if config.api_key else _first_env(env, ENV_API_KEY)
        if not key and not self.base_url:
            raise MissingDependencyError(
                "an LLM endpoint",
                "set CURIOUSBOT_LLM_API_KEY (or OPENAI_API_KEY) for OpenAI, or "
                "CURIOUSBOT_LLM_BASE_URL for a local server (vLLM, Ollama, llama.cpp); "
                "or use --planner rule",
            )
        self._api_key = SecretStr(key or NO_KEY)
        self.config = config
        try:
            import openai
        except ImportError:  # pragma: no cover - openai is a core dependency
            raise MissingDependencyError("the openai package", "pip install openai") from None
        self._openai = openai
        self._client = openai.OpenAI(
            api_key=self._api_key.get_secret_value(),
            base_url=self.base_url,
            timeout=config.timeout_s,
            max_retries=config.max_retries,
        )

    def __repr__(self) -> str:
        return f"ChatEndpoint(base_url={safe_url(self.base_url)!r}, model={self.model!r})"

    def describe(self) -> dict[str, Any]:
        """What a run file may record about the endpoint (never the key)."""
        return {"base_url": safe_url(self.base_url), "model": self.model}

    def redact(self, text: str) -> str:
        """The text with the key replaced by `***` (keys shorter than 8 characters are
        placeholders, left as they are)."""
        key = self._api_key.get_secret_value()
        if key == NO_KEY or len(key) < MIN_REDACTED_KEY_CHARS:
            return text
        return text.replace(key, "***")

    def complete(self, messages: list[dict[str, Any]]) -> str | None:
        """The reply text of one chat completion (None when the reply had no text).

        Raises `EndpointError` when the request still fails after the client's retries,
        or when the server's answer cannot be read as a chat completion.
        """
        options: dict[str, Any] = {"temperature": self.config.temperature}
        if self.config.max_tokens is not None:
            options["max_tokens"] = self.config.max_tokens
        if self.config.json_mode:
            options["response_format"] = {"type": "json_object"}
        start = time.perf_counter()
        try:
            completion = self._client.chat.completions.create(
                model=self.model,
                messages=messages,  # type: ignore[arg-type]  # plain dicts, as the API takes
                **options,
            )
        except self._openai.OpenAIError as exc:
            kind = type(exc).__name__
            message = self.redact(str(exc))[:300]
            log.warning("LLM request to %s failed: %s: %s", safe_url(self.base_url), kind, message)
            raise EndpointError(f"{kind}: {message}") from None
        except (json.JSONDecodeError, ValidationError, UnicodeDecodeError) as exc:
            # A 200 response whose body is not a chat completion: the openai client
            # raises these, not an OpenAIError.
            kind = type(exc).__name__
            message = self.redact(str(exc))[:300]
            where = safe_url(self.base_url)
            log.warning("LLM reply from %s unreadable: %s: %s", where, kind, message)
            raise EndpointError(f"unreadable response ({kind}: {message})") from None
        log.debug("LLM reply in %.2f s", time.perf_counter() - start)
        choices = getattr(completion, "choices", None)
        if not isinstance(choices, list):
            kind = type(completion).__name__
            raise EndpointError(f"unreadable response: a JSON {kind}, not a chat completion")
        if not choices:
            return None
        first = getattr(choices[0], "message", None)
        return content_text(getattr(first, "content", None))
