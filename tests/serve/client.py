"""A minimal client of the playground's websocket protocol, for the load and abuse tests."""

from __future__ import annotations

import contextlib
import json
from collections.abc import Iterator
from typing import Any

from websockets.sync.client import ClientConnection, connect

TIMEOUT = 60.0  # bounds every wait: a hung server fails the test instead of hanging it


def dial(url: str, source: str = "127.0.0.1", **kwargs: Any) -> ClientConnection:
    """A websocket to the server from the loopback address ``source`` (127.0.0.x: a client
    of its own, as the server counts them)."""
    return connect(url, open_timeout=TIMEOUT, max_size=2**26, compression=None,
                   source_address=(source, 0), **kwargs)


@contextlib.contextmanager
def open_page(url: str, source: str = "127.0.0.1"
              ) -> Iterator[tuple[ClientConnection, dict[str, Any]]]:
    """A connected page and the server's hello; closed after the block."""
    with dial(url, source) as ws:
        hello = json.loads(ws.recv(timeout=TIMEOUT))
        assert hello["type"] == "hello", hello
        yield ws, hello


def edit(ws: ClientConnection, seq: int, source: str) -> dict[str, Any]:
    """Send an edit and wait for its result (results of earlier edits are skipped)."""
    ws.send(json.dumps({"type": "edit", "seq": seq, "source": source}))
    return result_of(ws, seq)


def result_of(ws: ClientConnection, seq: int) -> dict[str, Any]:
    """The result of edit ``seq`` (results of earlier ones are skipped)."""
    while True:
        message = json.loads(ws.recv(timeout=TIMEOUT))
        if message["type"] == "result" and message["seq"] == seq:
            return message  # type: ignore[no-any-return]
        assert message["type"] == "result", message


def errors(result: dict[str, Any]) -> list[dict[str, Any]]:
    return [d for d in result["diagnostics"] if d["severity"] == "error"]
