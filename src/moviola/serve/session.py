"""One page's websocket session: edits in, renders out.

Input: the page's websocket and its ``Page``; messages ``{"type": "edit", "seq": N,
"source": "..."}`` (JSON text, at most ``max_message_bytes``).
Knows: the protocol. First the server says ``hello`` (the page's id, the limits, whether MP4
downloads work). Each edit supersedes the page's previous render (cancelled, its process
killed) and waits for the page's rate limit and its client's turn; its result is ``{"type":
"result", "seq": N, "ok", "diagnostics", ...}`` with the frames as base64 PNG, or, for a result
past ``inline_bytes``, ``frames_url`` and ``frame_bytes``: the frames' PNGs one after the other,
for the page to fetch over HTTP (the latest result only; a newer one deletes it). A result
still waiting to go out when a newer one comes (a page that does not read) is dropped for it.
Its JSON was written by the render process: the event loop never encodes an animation. A
message that is not such an edit (not JSON, nested too deep, not UTF-8, binary) gets
``{"type": "error", "message"}`` and the session goes on.
Output: messages on the websocket until the page closes it (or the server does).
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import secrets
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from starlette.websockets import WebSocket, WebSocketDisconnect

from moviola.serve.limits import ServeLimits
from moviola.serve.pages import RESULTS, Page
from moviola.serve.pool import Renderer
from moviola.serve.worker import Job

GONE = (WebSocketDisconnect, RuntimeError, OSError)  # the page went away, or was closed


async def run(ws: WebSocket, page: Page, renderer: Renderer, models_dir: Path | None,
              limits: ServeLimits, mp4: bool) -> None:
    try:
        await ws.send_json({"type": "hello", "page": page.id, "mp4": mp4, "limits": {
            "frames": limits.max_frames, "pixels": limits.max_pixels, "steps": limits.steps,
            "triangles": limits.max_mesh_triangles, "seconds": limits.render_seconds,
            "memory_mib": limits.memory_mib, "message_bytes": limits.max_message_bytes,
            "idle_seconds": limits.idle_seconds}})
    except GONE:
        return
    while True:
        try:
            message = await ws.receive()
        except GONE:
            return
        if message["type"] == "websocket.disconnect":
            return
        page.touch()
        edit = parse(message, limits.max_message_bytes)
        if isinstance(edit, str):
            with contextlib.suppress(*GONE):
                await ws.send_json({"type": "error", "message": edit})
            continue
        seq, source = edit
        page.source = source
        job = Job("preview", source, page.folder, models_dir, limits,
                  file=f"{RESULTS}/{secrets.token_hex(8)}.frames")
        page.supersede(_render(ws, page, renderer, job, seq))


def parse(message: Mapping[str, Any], max_bytes: int) -> tuple[int, str] | str:
    """(seq, source) of an edit message, or what is wrong with the message."""
    text = message.get("text")
    if text is None:
        return "send edits as JSON text messages, not binary"
    if len(text) > max_bytes:
        return f"message too large (more than {max_bytes} bytes)"
    if not text.isascii():
        try:
            text.encode("utf-8")
        except UnicodeEncodeError:  # the bytes that were not UTF-8, escaped (``protocols``)
            return "a text message must be UTF-8"
    try:
        data = json.loads(text)
    except (ValueError, RecursionError):
        return "a message must be JSON: {\"type\": \"edit\", \"seq\": N, \"source\": \"...\"}"
    if not isinstance(data, dict) or data.get("type") != "edit":
        return "unknown message: expected {\"type\": \"edit\", ...}"
    seq, source = data.get("seq"), data.get("source")
    if not isinstance(seq, int) or isinstance(seq, bool) or not isinstance(source, str):
        return "an edit needs an integer seq and a string source"
    return seq, source


async def _render(ws: WebSocket, page: Page, renderer: Renderer, job: Job, seq: int) -> None:
    await page.bucket.take()
    result = await renderer.run(job, page.client)
    # The render process wrote the message's JSON (worker.reply); an error of the server's
    # own (a timeout) is a small dictionary.
    body = result.get("json") or json.dumps(result)
    head = f'{{"type": "result", "seq": {seq}, '
    if result.get("file"):
        head += f'"frames_url": "/api/pages/{page.id}/frames/{Path(job.file).name}", '
    page.keep_result(result.get("file"))
    with contextlib.suppress(*GONE):
        await ws.send_text(head + body[1:])


def hangup(ws: WebSocket, tasks: set[asyncio.Task[None]]) -> Any:
    """A ``Page.hangup`` for ``ws``: close it with a code and a reason, in a task of its own
    (kept in ``tasks`` while it runs) that gives up after 10 s on a peer that does not
    read."""

    async def close(code: int, reason: str) -> None:
        with contextlib.suppress(*GONE, TimeoutError):
            async with asyncio.timeout(10):
                await ws.close(code, reason)

    def start(code: int, reason: str) -> None:
        task = asyncio.get_running_loop().create_task(close(code, reason))
        tasks.add(task)
        task.add_done_callback(tasks.discard)

    return start
