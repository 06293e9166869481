"""An OpenAI-compatible endpoint whose "model" reads the graph text it is sent.

A stand-in for a real LLM in the loop tests: it answers every chat request with the
first obstruction of the serialized graph in the last user message and the skill its
label affords (or "done" when none is left), as JSON, the way a model following the
prompt would. It runs `http.server` in a thread on 127.0.0.1 at a free port.
"""

from __future__ import annotations

import json
import re
import threading
import time
from collections.abc import Callable
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

from curiousbot.planning.affordances import Affordances

_LINE = re.compile(r"\[\d+\]\s+(?P<label>[^(]+?)\s+\(id=(?P<id>[^)]+)\)(?P<rest>.*)$")


def choose(graph_text: str) -> dict[str, Any]:
    """The reply of the scripted model to one serialized graph."""
    affordances = Affordances()
    for line in graph_text.splitlines():
        match = _LINE.search(line)
        if match is None or "[obstruction]" not in match["rest"]:
            continue
        skill = affordances.skill_for(match["label"])
        if skill is None or not skill.explores:
            continue
        node: Any = match["id"]
        node = int(node) if node.isdigit() else node
        return {"skill": skill.value, "node_id": node, "reason": f"{match['label']} hides space"}
    return {"skill": "done", "node_id": None, "reason": "no obstruction left"}


class GraphReadingServer:
    """The endpoint; `choose` maps the last user message's text to the reply (default: the
    graph-reading model above; a vision test passes one that answers from the turn count)."""

    def __init__(self, choose: Callable[[str], dict[str, Any]] = choose) -> None:
        self.requests: list[dict[str, Any]] = []
        self.replies: list[dict[str, Any]] = []
        self.choose = choose
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, format: str, *args: Any) -> None:
                pass

            def do_POST(self) -> None:
                length = int(self.headers.get("content-length", 0))
                body = json.loads(self.rfile.read(length) or b"{}")
                server.requests.append(body)
                users = [m for m in body.get("messages", []) if m.get("role") == "user"]
                content = users[-1]["content"] if users else ""
                if isinstance(content, list):  # vision-style parts
                    content = " ".join(p.get("text", "") for p in content if isinstance(p, dict))
                reply = server.choose(str(content))
                server.replies.append(reply)
                payload = {
                    "id": "chatcmpl-test",
                    "object": "chat.completion",
                    "created": int(time.time()),
                    "model": body.get("model", "graph-reader"),
                    "choices": [
                        {
                            "index": 0,
                            "message": {"role": "assistant", "content": json.dumps(reply)},
                            "finish_reason": "stop",
                        }
                    ],
                    "usage": {"prompt_tokens": 1, "completion_tokens": 1, "total_tokens": 2},
                }
                data = json.dumps(payload).encode()
                self.send_response(200)
                self.send_header("content-type", "application/json")
                self.send_header("content-length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

        self._httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.port = self._httpd.server_address[1]
        self._thread = threading.Thread(target=self._httpd.serve_forever, daemon=True)
        self._thread.start()

    @property
    def base_url(self) -> str:
        return f"http://127.0.0.1:{self.port}/v1"

    def close(self) -> None:
        self._httpd.shutdown()
        self._httpd.server_close()
