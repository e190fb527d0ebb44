"""One page's websocket session: edits in, renders out.

Input: the page's websocket and its ``Page``; messages ``{"type": "edit", "seq": N,
"source": "..."}`` (JSON text, at most ``max_message_bytes``).
Knows: the protocol. First the server says ``hello`` (the page's id, the limits, whether MP4
downloads work). Each edit supersedes the page's previous render (cancelled, its process
killed) and waits for the page's rate limit; its result is ``{"type": "result", "seq": N,
"ok", "diagnostics", ...}`` with the frames as base64 PNG, or only the diagnostics (its JSON
written by the render process: the event loop never encodes a long animation). A message
that is not such an edit gets ``{"type": "error", "message"}`` and the session goes on.
Output: messages on the websocket until the page closes it.
"""

from __future__ import annotations

import contextlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from starlette.websockets import WebSocket, WebSocketDisconnect

from moviola.serve.limits import ServeLimits
from moviola.serve.pages import Page
from moviola.serve.pool import Renderer
from moviola.serve.worker import Job


async def run(ws: WebSocket, page: Page, renderer: Renderer, models_dir: Path | None,
              limits: ServeLimits, mp4: bool) -> None:
    await ws.send_json({"type": "hello", "page": page.id, "mp4": mp4, "limits": {
        "frames": limits.max_frames, "pixels": limits.max_pixels, "steps": limits.steps,
        "triangles": limits.max_mesh_triangles, "seconds": limits.render_seconds,
        "memory_mib": limits.memory_mib, "message_bytes": limits.max_message_bytes}})
    while True:
        try:
            message = await ws.receive()
        except WebSocketDisconnect:
            return
        if message["type"] == "websocket.disconnect":
            return
        edit = parse(message, limits.max_message_bytes)
        if isinstance(edit, str):
            await ws.send_json({"type": "error", "message": edit})
            continue
        seq, source = edit
        page.source = source
        page.supersede(_render(ws, page, renderer, Job("preview", source, page.folder,
                                                       models_dir, limits), seq))


def parse(message: Mapping[str, Any], max_bytes: int) -> tuple[int, str] | str:
    """(seq, source) of an edit message, or what is wrong with the message."""
    text = message.get("text")
    if text is None:
        return "send edits as JSON text messages, not binary"
    if len(text) > max_bytes:
        return f"message too large (more than {max_bytes} bytes)"
    try:
        data = json.loads(text)
    except ValueError:
        return "a message must be JSON: {\"type\": \"edit\", \"seq\": N, \"source\": \"...\"}"
    if not isinstance(data, dict) or data.get("type") != "edit":
        return "unknown message: expected {\"type\": \"edit\", ...}"
    seq, source = data.get("seq"), data.get("source")
    if not isinstance(seq, int) or isinstance(seq, bool) or not isinstance(source, str):
        return "an edit needs an integer seq and a string source"
    return seq, source


async def _render(ws: WebSocket, page: Page, renderer: Renderer, job: Job, seq: int) -> None:
    await page.bucket.take()
    result = await renderer.run(job)
    # The render process wrote the message's JSON (job.reply); an error of the server's own
    # (a timeout) is a small dictionary.
    body = result.get("json") or json.dumps(result)
    with contextlib.suppress(WebSocketDisconnect, RuntimeError):  # the page closed meanwhile
        await ws.send_text(f'{{"type": "result", "seq": {seq}, ' + body[1:])
