"""A tiny OpenAI-compatible chat server that answers from a script (for the LLM tests).

Each request to `/v1/chat/completions` pops the next scripted `Turn`: a reply content
(text, or any JSON value such as a list of parts or a number), an HTTP status (with or
without a retry header), an empty choice list, a raw (broken) body or a delay. Requests
are kept for assertions. It runs `http.server` in a thread on 127.0.0.1 at a free port.
"""

from __future__ import annotations

import json
import threading
import time
from dataclasses import dataclass
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any


@dataclass(frozen=True)
class Turn:
    content: Any = None
    status: int = 200
    delay_s: float = 0.0
    no_choices: bool = False
    retry_after: bool = True  # send `retry-after-ms: 10` with an error status
    raw_body: bytes | None = None  # sent as is with status 200 (e.g. broken JSON)


class FakeLLMServer:
    def __init__(self, script: list[Turn]) -> None:
        self.script = list(script)
        self.requests: list[dict[str, Any]] = []
        self.headers: list[dict[str, str]] = []
        self._lock = threading.Lock()
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, format: str, *args: Any) -> None:  # quiet
                pass

            def do_POST(self) -> None:
                length = int(self.headers.get("content-length", 0))
                body = json.loads(self.rfile.read(length) or b"{}")
                with server._lock:
                    server.requests.append(body)
                    server.headers.append({k.lower(): v for k, v in self.headers.items()})
                    turn = server.script.pop(0) if server.script else Turn(status=503)
                if turn.delay_s:
                    time.sleep(turn.delay_s)
                if turn.status != 200:
                    payload = {"error": {"message": f"scripted {turn.status}", "type": "server"}}
                    headers = {"retry-after-ms": "10"} if turn.retry_after else {}
                    self._send(turn.status, payload, headers)
                    return
                if turn.raw_body is not None:
                    self._send(200, turn.raw_body, {})
                    return
                choices = (
                    []
                    if turn.no_choices
                    else [
                        {
                            "index": 0,
                            "message": {"role": "assistant", "content": turn.content},
                            "finish_reason": "stop",
                        }
                    ]
                )
                payload = {
                    "id": "chatcmpl-test",
                    "object": "chat.completion",
                    "created": int(time.time()),
                    "model": body.get("model", "scripted"),
                    "choices": choices,
                    "usage": {"prompt_tokens": 1, "completion_tokens": 1, "total_tokens": 2},
                }
                self._send(200, payload, {})

            def _send(
                self, status: int, payload: dict[str, Any] | bytes, headers: dict[str, str]
            ) -> None:
                data = payload if isinstance(payload, bytes) else json.dumps(payload).encode()
                try:
                    self.send_response(status)
                    self.send_header("content-type", "application/json")
                    self.send_header("content-length", str(len(data)))
                    for key, value in headers.items():
                        self.send_header(key, value)
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the client timed out and hung up

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, args=(0.05,), daemon=True)

    @property
    def base_url(self) -> str:
        host, port = self.httpd.server_address[:2]
        return f"http://{host}:{port}/v1"

    def __enter__(self) -> FakeLLMServer:
        self.thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()
        self.thread.join(timeout=5)
