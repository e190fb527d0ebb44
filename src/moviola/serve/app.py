"""The ``moviola serve`` web application (Starlette, ASGI).

Input: HTTP requests and websocket messages from the playground page.
Knows: the routes: ``/`` the page (with ``?script=``, its first picture drawn by the server
into the HTML, so that a page loaded to be shot shows it at once), ``/static/`` its bundle,
``/api/examples`` the example scripts, ``/ws`` a page's session (edits in, renders out),
``/api/pages/{id}/uploads/{name}`` a mesh or image upload, ``/api/pages/{id}/frames/{name}`` a large
result's frames, ``/api/pages/{id}/download.gif|mp4`` an animation file; the host names it
answers to (``hosts``); the tokens every route but the bundle asks for when set (query
``token=`` or ``Authorization: Bearer``); the size caps of bodies and messages; that a
refused websocket hears why (a bad token: 403 before it opens; too many pages: closed with
1013 and the reason); that large files go out from disk in chunks, never whole in memory.
``/api/words`` MDL's words for the editor's highlighting (``compiler.vocabulary``).
The renders themselves are ``pool.Renderer``'s, the pages' state ``pages.Pages``'.
Output: ``create_app(config)``, an ASGI application.
"""

from __future__ import annotations

import asyncio
import base64
import contextlib
import hmac
import importlib.util
import os
import secrets
import shutil
import sys
from collections import Counter
from collections.abc import AsyncIterator, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

from starlette.applications import Starlette
from starlette.requests import HTTPConnection, Request
from starlette.responses import (
    HTMLResponse,
    JSONResponse,
    PlainTextResponse,
    Response,
    StreamingResponse,
)
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.types import ASGIApp, Receive, Scope, Send
from starlette.websockets import WebSocket

from moviola.compiler import vocabulary
from moviola.serve import session, uploads
from moviola.serve.hosts import AllowedHosts, HostGuard
from moviola.serve.limits import ServeLimits
from moviola.serve.pages import DOWNLOADS, TRY_LATER, Page, Pages, client_of
from moviola.serve.pool import Renderer
from moviola.serve.worker import Job

STATIC = Path(__file__).resolve().parent / "static"
# The page runs only its own script, talks only to this server, and is framed by no one
# (CodeMirror writes its styles into <style> elements, hence the inline styles).
CSP = ("default-src 'self'; img-src 'self' blob: data:; style-src 'self' 'unsafe-inline'; "
       "connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'")
PAGE_HEADERS = {"Cache-Control": "no-store", "Content-Security-Policy": CSP,
                "X-Content-Type-Options": "nosniff", "Referrer-Policy": "no-referrer"}
# Where index.html holds the place of the picture the server draws for ``?script=``.
PICTURE_MARK = '<img id="initial" hidden'


@dataclass(frozen=True)
class ServeConfig:
    tokens: tuple[str, ...] = ()  # none: no token asked for
    models_dir: Path | None = None
    examples_dir: Path | None = None
    limits: ServeLimits = field(default_factory=ServeLimits)
    hosts: AllowedHosts = field(default_factory=AllowedHosts)
    ready: str | None = None  # printed on stderr once the render processes are warm


@dataclass
class State:
    """What the routes share: the configuration, the pages, the render processes."""

    config: ServeConfig
    pages: Pages
    renderer: Renderer
    tasks: set[asyncio.Task[None]] = field(default_factory=set)  # websockets being closed
    drawing: Counter[str] = field(default_factory=Counter)  # first pictures, by client


def create_app(config: ServeConfig) -> ASGIApp:
    """The application; its lifespan starts the render processes and the idle pages' sweep
    and, at the end, kills them and deletes every page's folder."""

    @contextlib.asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        state = State(config, Pages(config.limits, per_token=len(config.tokens) > 1),
                      Renderer(config.limits))
        app.state.moviola = state
        await state.renderer.start()
        sweep = asyncio.get_running_loop().create_task(_sweep(state.pages))
        if config.ready is not None:
            print(config.ready, file=sys.stderr, flush=True)
        try:
            yield
        finally:
            sweep.cancel()
            state.pages.close_all()
            await state.renderer.stop()

    routes = [
        Route("/", index),
        Route("/api/health", health),
        Route("/api/words", words),
        Route("/api/examples", examples),
        Route("/api/examples/{name}", example),
        Route("/api/pages/{page}/uploads/{name}", upload, methods=["POST"]),
        Route("/api/pages/{page}/frames/{name}", frames),
        Route("/api/pages/{page}/download.{kind}", download),
        WebSocketRoute("/ws", websocket),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]
    return HostGuard(Starlette(routes=routes, lifespan=lifespan), config.hosts)


async def _sweep(pages: Pages) -> None:
    """Close idle pages, checking a few times within the idle time."""
    while True:
        await asyncio.sleep(min(10.0, pages.limits.idle_seconds / 4))
        pages.idle()


def _state(conn: HTTPConnection) -> State:
    return conn.app.state.moviola


def _given_token(conn: HTTPConnection) -> str:
    bearer = conn.headers.get("authorization", "")
    if bearer.lower().startswith("bearer "):
        return bearer[7:]
    return conn.query_params.get("token", "")


def authorized(conn: HTTPConnection) -> bool:
    """A token is given that matches one of the server's (each compared in constant time),
    or the server has none."""
    tokens = _state(conn).config.tokens
    given = _given_token(conn).encode()
    matches = [hmac.compare_digest(given, token.encode()) for token in tokens]
    return not tokens or any(matches)


def _denied() -> Response:
    return PlainTextResponse("a valid token is needed: open the address moviola serve printed",
                             status_code=403)


def _client(conn: HTTPConnection) -> str:
    return client_of(conn.client.host if conn.client else "")


def _page(request: Request) -> Page | None:
    """The request's page, if it exists and the request may use it."""
    page = _state(request).pages.get(request.path_params["page"])
    return page if page is not None and authorized(request) else None


async def index(request: Request) -> Response:
    if not authorized(request):
        return _denied()
    html = (STATIC / "index.html").read_text(encoding="utf-8")
    script = request.query_params.get("script")
    if script:
        png = await _first_picture(_state(request), _client(request), script)
        if png is not None:
            picture = base64.b64encode(png).decode("ascii")
            html = html.replace(PICTURE_MARK, f'<img id="initial" src="data:image/png;base64,'
                                f'{picture}"', 1)
    return HTMLResponse(html, headers=PAGE_HEADERS)


async def _first_picture(state: State, client: str, script: str) -> bytes | None:
    """The first frame of ``script`` as PNG, drawn at the client's turn; None when it has
    errors, is too long, or the client has one being drawn already (the page's own render
    follows in any case)."""
    limits = state.config.limits
    if len(script) > limits.max_message_bytes or state.drawing[client]:
        return None
    state.drawing[client] += 1
    try:
        job = Job("picture", script, state.pages.scratch, state.config.models_dir, limits)
        result = await state.renderer.run(job, client)
    finally:
        state.drawing[client] -= 1
        if not state.drawing[client]:
            del state.drawing[client]
    png = result.get("png")
    return png if result["ok"] and isinstance(png, bytes) else None


async def health(request: Request) -> Response:
    return JSONResponse({"ok": True})  # nothing about the pages or the renders


async def words(request: Request) -> Response:
    """MDL's words for the editor's highlighting, from the command table."""
    if not authorized(request):
        return _denied()
    return JSONResponse(vocabulary.words())


def _example_files(config: ServeConfig) -> dict[str, Path]:
    folder = config.examples_dir
    if folder is None or not folder.is_dir():
        return {}
    return {p.name: p for p in sorted(folder.glob("*.mdl")) if p.is_file()}


async def examples(request: Request) -> Response:
    if not authorized(request):
        return _denied()
    return JSONResponse(sorted(_example_files(_state(request).config)))


async def example(request: Request) -> Response:
    if not authorized(request):
        return _denied()
    path = _example_files(_state(request).config).get(request.path_params["name"])
    if path is None:  # only the listed names: nothing else on disk is reachable
        return PlainTextResponse("no such example", status_code=404)
    return PlainTextResponse(path.read_text(encoding="utf-8", errors="replace"))


async def upload(request: Request) -> Response:
    """A mesh file, material library or image for this page's scripts, saved in the page's
    folder under its plain name."""
    page = _page(request)
    if page is None:
        return _denied()
    return await uploads.receive(request, page, request.path_params["name"])


async def frames(request: Request) -> Response:
    """The frames of the page's latest large result: its PNGs one after the other."""
    page = _page(request)
    if page is None:
        return _denied()
    name = request.path_params["name"]
    if page.result_file is None or Path(page.result_file).name != name:
        return PlainTextResponse("no such result (a newer one replaced it)", status_code=404)
    page.touch()
    sent = _file_response(page.folder / page.result_file, "application/octet-stream",
                          {"Cache-Control": "no-store"})
    return sent or PlainTextResponse("no such result", status_code=404)


async def download(request: Request) -> Response:
    """The page's animation (its last script) as a GIF or MP4 file."""
    page = _page(request)
    if page is None:
        return _denied()
    state = _state(request)
    kind = request.path_params["kind"]
    if kind not in ("gif", "mp4"):
        return PlainTextResponse("downloads are .gif and .mp4", status_code=404)
    if kind == "mp4" and not mp4_available():
        return PlainTextResponse("MP4 needs the mp4 extra on the server", status_code=501)
    if page.downloading:  # one at a time: a page must not hold every render process
        return PlainTextResponse("a download is being made already; wait for it",
                                 status_code=429)
    page.downloading = True
    page.touch()
    shutil.rmtree(page.folder / DOWNLOADS, ignore_errors=True)  # what a cancelled one left
    name = f"{DOWNLOADS}/{secrets.token_hex(8)}.{kind}"
    try:
        await page.bucket.take()
        job = Job(kind, page.source, page.folder, state.config.models_dir,
                  state.config.limits, file=name)
        result = await state.renderer.run(job, page.client)
    finally:
        page.downloading = False
    if not result["ok"]:
        return JSONResponse(result, status_code=422)
    media = "image/gif" if kind == "gif" else "video/mp4"
    sent = _file_response(page.folder / name, media, {
        "Content-Disposition": f'attachment; filename="moviola.{kind}"'}, remove=True)
    return sent or PlainTextResponse("the page closed meanwhile", status_code=404)


def _file_response(path: Path, media: str, headers: dict[str, str],
                   remove: bool = False) -> Response | None:
    """``path`` sent in chunks from its open file (``remove``: its name deleted at once), or
    None if it is not there (the page closed meanwhile)."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | os.O_CLOEXEC)
    except OSError:
        return None
    if remove:
        with contextlib.suppress(OSError):
            path.unlink()
    opened = os.fdopen(fd, "rb")
    size = os.fstat(fd).st_size
    return _FileStream(opened, media_type=media, headers={**headers, "Content-Length": str(size)})


class _FileStream(StreamingResponse):
    """An open file's bytes in chunks, the file closed when the answer ends however it ends
    (a reader gone or cut off leaves its generator unfinished: it would hold the file)."""

    def __init__(self, opened: IO[bytes], media_type: str, headers: dict[str, str]) -> None:
        super().__init__(_chunks(opened), media_type=media_type, headers=headers)
        self.opened = opened

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        try:
            await super().__call__(scope, receive, send)
        finally:
            self.opened.close()


def _chunks(opened: IO[bytes]) -> Iterator[bytes]:
    while chunk := opened.read(1 << 16):
        yield chunk


def mp4_available() -> bool:
    return importlib.util.find_spec("imageio_ffmpeg") is not None


async def websocket(ws: WebSocket) -> None:
    state = _state(ws)
    if not authorized(ws):
        with contextlib.suppress(*session.GONE):
            await ws.send_denial_response(_denied())
        return
    token = _given_token(ws) if state.config.tokens else None
    opened = state.pages.open(_client(ws), token)
    if isinstance(opened, str):  # opened to be closed with the reason, for the page to show
        with contextlib.suppress(*session.GONE):
            await ws.accept()
            await ws.close(TRY_LATER, opened)
        return
    page = opened
    page.hangup = session.hangup(ws, state.tasks)
    try:
        with contextlib.suppress(*session.GONE):
            await ws.accept()
            await session.run(ws, page, state.renderer, state.config.models_dir,
                              state.config.limits, mp4_available())
    finally:
        state.pages.close(page)
