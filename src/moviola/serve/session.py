"""One page's websocket session: edits in, renders out.

Input: the page's websocket and its ``Page``; messages ``{"type": "edit", "seq": N,
"source": "...", "view": V, "until_line": L}`` (``view`` and ``until_line`` optional: a
pipeline view, the script as it stands after line L) and ``{"type": "pickmap", "seq": N,
"frame": F}`` (JSON text, at most ``max_message_bytes``).
Knows: the protocol. First the server says ``hello`` (the page's id, the limits, whether MP4
downloads work, the pipeline views, the longest link a share may make). Each edit
supersedes the page's previous render (cancelled, its process killed) and waits for the
page's rate limit and its client's turn; its result is ``{"type": "result", "seq": N, "ok",
"diagnostics", ...}`` with the frames as base64 PNG, or, for a result
past ``inline_bytes``, ``frames_url`` and ``frame_bytes``: the frames' PNGs one after the other,
for the page to fetch over HTTP (the latest result only; a newer one deletes it). A result
still waiting to go out when a newer one comes (a page that does not read) is dropped for it.
Its JSON was written by the render process: the event loop never encodes an animation. A
pick map (``moviola.teach.pickmaps``) is of the last edit's script, view and line; its answer
is ``{"type": "pickmap", "seq": N, ...}``, and a newer request supersedes it. A message that
is not such an edit or request (not JSON, nested too deep, not UTF-8, binary) gets
``{"type": "error", "message"}`` and the session goes on. The next message is read only once
the page's intake (``received_bytes_per_second``) has room for the last one.
Output: messages on the websocket until the page closes it (or the server does).
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import secrets
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple, TypeGuard

from starlette.websockets import WebSocket, WebSocketDisconnect

from moviola.serve.limits import ServeLimits
from moviola.serve.pages import RESULTS, Page
from moviola.serve.pool import Renderer
from moviola.serve.worker import Job
from moviola.settings import VIEWS
from moviola.teach.links import MAX_LINK

GONE = (WebSocketDisconnect, RuntimeError, OSError)  # the page went away, or was closed


class Edit(NamedTuple):
    seq: int
    source: str
    view: str | None = None  # a pipeline view (settings.VIEWS) instead of the picture
    until_line: int | None = None  # the script as it stands after this line


class PickMapAsk(NamedTuple):
    seq: int
    frame: int


async def run(ws: WebSocket, page: Page, renderer: Renderer, models_dir: Path | None,
              limits: ServeLimits, mp4: bool) -> None:
    try:
        await ws.send_json({"type": "hello", "page": page.id, "mp4": mp4, "views": list(VIEWS),
                            "limits": {
            "frames": limits.max_frames, "pixels": limits.max_pixels, "steps": limits.steps,
            "triangles": limits.max_mesh_triangles, "seconds": limits.render_seconds,
            "memory_mib": limits.memory_mib, "message_bytes": limits.max_message_bytes,
            "idle_seconds": limits.idle_seconds, "link_chars": MAX_LINK}})
    except GONE:
        return
    last = Edit(0, "")
    picking: asyncio.Task[None] | None = None
    try:
        while True:
            try:
                message = await ws.receive()
            except GONE:
                return
            if message["type"] == "websocket.disconnect":
                return
            # Paid for before the next is read: a flood waits in TCP, not in the event loop.
            await page.intake.take(len(message.get("text") or message.get("bytes") or ""))
            page.touch()
            edit = parse(message, limits.max_message_bytes)
            if isinstance(edit, str):
                with contextlib.suppress(*GONE):
                    await ws.send_json({"type": "error", "message": edit})
                continue
            if isinstance(edit, PickMapAsk):
                if picking is not None:
                    picking.cancel()
                job = Job("pickmap", last.source, page.folder, models_dir, limits,
                          view=last.view, until_line=last.until_line, frame=edit.frame)
                picking = asyncio.get_running_loop().create_task(
                    _pickmap(ws, page, renderer, job, edit.seq))
                continue
            last = edit
            page.source = edit.source
            job = Job("preview", edit.source, page.folder, models_dir, limits,
                      file=f"{RESULTS}/{secrets.token_hex(8)}.frames", view=edit.view,
                      until_line=edit.until_line)
            page.supersede(_render(ws, page, renderer, job, edit.seq))
    finally:
        if picking is not None:
            picking.cancel()


def parse(message: Mapping[str, Any], max_bytes: int) -> Edit | PickMapAsk | str:
    """The edit or pick-map request of a message, or what is wrong with the message."""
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
    if not isinstance(data, dict) or data.get("type") not in ("edit", "pickmap"):
        return "unknown message: expected {\"type\": \"edit\", ...}"
    seq = data.get("seq")
    if data["type"] == "pickmap":
        frame = data.get("frame", 0)
        if not _whole(seq) or not _whole(frame) or frame < 0:
            return "a pick map needs an integer seq and a frame number (0 or more)"
        return PickMapAsk(seq, frame)
    source, view, line = data.get("source"), data.get("view"), data.get("until_line")
    if not _whole(seq) or not isinstance(source, str):
        return "an edit needs an integer seq and a string source"
    if view is not None and view not in VIEWS:
        return "view is one of " + ", ".join(VIEWS) + " (or null: the picture)"
    if line is not None and not _whole(line):
        return "until_line is a line number (or null: the whole script)"
    return Edit(seq, source, view, line)


def _whole(value: object) -> TypeGuard[int]:
    return isinstance(value, int) and not isinstance(value, bool)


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


async def _pickmap(ws: WebSocket, page: Page, renderer: Renderer, job: Job, seq: int
                   ) -> None:
    await page.bucket.take()
    result = await renderer.run(job, page.client)
    body = result.get("json") or json.dumps(result)
    with contextlib.suppress(*GONE):
        await ws.send_text(f'{{"type": "pickmap", "seq": {seq}, ' + body[1:])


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
