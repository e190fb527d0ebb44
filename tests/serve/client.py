"""A minimal client of the playground's websocket protocol, for the load and abuse tests."""

from __future__ import annotations

import contextlib
import json
from collections.abc import Iterator
from typing import Any

from websockets.sync.client import ClientConnection, connect

TIMEOUT = 60.0  # bounds every wait: a hung server fails the test instead of hanging it


@contextlib.contextmanager
def open_page(url: str) -> Iterator[tuple[ClientConnection, dict[str, Any]]]:
    """A connected page and the server's hello; closed after the block."""
    with connect(url, open_timeout=TIMEOUT, max_size=2**26) as ws:
        hello = json.loads(ws.recv(timeout=TIMEOUT))
        assert hello["type"] == "hello"
        yield ws, hello


def edit(ws: ClientConnection, seq: int, source: str) -> dict[str, Any]:
    """Send an edit and wait for its result (results of earlier edits are skipped)."""
    ws.send(json.dumps({"type": "edit", "seq": seq, "source": source}))
    while True:
        message = json.loads(ws.recv(timeout=TIMEOUT))
        if message["type"] == "result" and message["seq"] == seq:
            return message  # type: ignore[no-any-return]
        assert message["type"] == "result", message


def errors(result: dict[str, Any]) -> list[dict[str, Any]]:
    return [d for d in result["diagnostics"] if d["severity"] == "error"]
