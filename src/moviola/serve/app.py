"""The ``moviola serve`` web application (Starlette, ASGI).

Input: HTTP requests and websocket messages from the playground page.
Knows: the routes: ``/`` the page, ``/static/`` its bundle, ``/api/examples`` the example
scripts, ``/ws`` a page's session (edits in, renders out), ``/api/pages/{id}/uploads/{name}``
a mesh upload, ``/api/pages/{id}/download.gif|mp4`` an animation file; the token every route
asks for when one is set (query ``token=`` or ``Authorization: Bearer``); the size caps of
bodies and messages; that a websocket from another site's page is refused (its ``Origin``).
The renders themselves are ``render.Renderer``'s, the pages' state ``pages.Pages``'.
Output: ``create_app(config)``, an ASGI application.
"""

from __future__ import annotations

import contextlib
import hmac
import importlib.util
import sys
from collections.abc import AsyncIterator
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlsplit

from starlette.applications import Starlette
from starlette.requests import HTTPConnection, Request
from starlette.responses import FileResponse, JSONResponse, PlainTextResponse, Response
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.websockets import WebSocket

from moviola import settings
from moviola.compiler.places import leaves
from moviola.output import files
from moviola.serve import session
from moviola.serve.limits import ServeLimits
from moviola.serve.pages import Pages
from moviola.serve.pool import Renderer
from moviola.serve.worker import Job

STATIC = Path(__file__).resolve().parent / "static"
# The page runs only its own script, talks only to this server, and is framed by no one
# (CodeMirror writes its styles into <style> elements, hence the inline styles).
CSP = ("default-src 'self'; img-src 'self' blob: data:; style-src 'self' 'unsafe-inline'; "
       "connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'")


@dataclass(frozen=True)
class ServeConfig:
    token: str | None = None
    models_dir: Path | None = None
    examples_dir: Path | None = None
    limits: ServeLimits = field(default_factory=ServeLimits)
    ready: str | None = None  # printed on stderr once the render processes are warm


@dataclass
class State:
    """What the routes share: the configuration, the pages, the render processes."""

    config: ServeConfig
    pages: Pages
    renderer: Renderer


def create_app(config: ServeConfig) -> Starlette:
    """The application; its lifespan starts the render processes and, at the end, kills them
    and deletes every page's folder."""

    @contextlib.asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        state = State(config, Pages(config.limits), Renderer(config.limits))
        app.state.moviola = state
        await state.renderer.start()
        if config.ready is not None:
            print(config.ready, file=sys.stderr, flush=True)
        try:
            yield
        finally:
            state.pages.close_all()
            await state.renderer.stop()

    routes = [
        Route("/", index),
        Route("/api/health", health),
        Route("/api/examples", examples),
        Route("/api/examples/{name}", example),
        Route("/api/pages/{page}/uploads/{name}", upload, methods=["POST"]),
        Route("/api/pages/{page}/download.{kind}", download),
        WebSocketRoute("/ws", websocket),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]
    return Starlette(routes=routes, lifespan=lifespan)


def _state(conn: HTTPConnection) -> State:
    return conn.app.state.moviola


def authorized(conn: HTTPConnection) -> bool:
    """The token matches (compared in constant time), or none is set."""
    token = _state(conn).config.token
    if token is None:
        return True
    given = conn.query_params.get("token", "")
    bearer = conn.headers.get("authorization", "")
    if bearer.lower().startswith("bearer "):
        given = bearer[7:]
    return hmac.compare_digest(given.encode(), token.encode())


def _denied() -> Response:
    return PlainTextResponse("a valid token is needed: open the address moviola serve printed",
                             status_code=403)


async def index(request: Request) -> Response:
    if not authorized(request):
        return _denied()
    return FileResponse(STATIC / "index.html", headers={
        "Cache-Control": "no-store", "Content-Security-Policy": CSP,
        "X-Content-Type-Options": "nosniff", "Referrer-Policy": "no-referrer"})


async def health(request: Request) -> Response:
    state = _state(request)
    return JSONResponse({"ok": True, "pages": len(state.pages),
                         "rendering": state.renderer.running})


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
    """A mesh file for this page's scripts, saved in the page's folder under its plain name."""
    state = _state(request)
    page = state.pages.get(request.path_params["page"])
    if not authorized(request) or page is None:
        return _denied()
    name = request.path_params["name"]
    if leaves(name) or "/" in name or "\\" in name or name.startswith("."):
        return PlainTextResponse(f"'{name}' is not a plain file name", status_code=400)
    if Path(name).suffix.lower() not in settings.MESH_FORMATS:
        return PlainTextResponse("mesh files are " + ", ".join(settings.MESH_FORMATS),
                                 status_code=400)
    cap = max(0, min(state.config.limits.max_body_bytes,
                     state.config.limits.max_uploads_bytes - page.uploaded_bytes))
    body = await _body(request, cap)
    if body is None:
        return PlainTextResponse(f"too large: a page may upload {cap} more bytes",
                                 status_code=413, headers={"Connection": "close"})
    try:
        files.write_atomic(files.confined(page.folder, page.folder / name), body,
                           root=page.folder)  # made inside the folder held open
    except OSError as exc:  # EscapeError among them
        return PlainTextResponse(f"cannot store '{name}': {exc}", status_code=400)
    page.uploaded_bytes += len(body)
    return JSONResponse({"name": name, "bytes": len(body)})


async def _body(request: Request, cap: int) -> bytes | None:
    """The request's body, or None as soon as it is known to exceed ``cap`` bytes (by its
    Content-Length, or while it streams in: the rest is never read)."""
    declared = request.headers.get("content-length", "")
    if declared.isdigit() and int(declared) > cap:
        return None
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > cap:
            return None
        chunks.append(chunk)
    return b"".join(chunks)


async def download(request: Request) -> Response:
    """The page's animation (its last script) as a GIF or MP4 file."""
    state = _state(request)
    page = state.pages.get(request.path_params["page"])
    if not authorized(request) or page is None:
        return _denied()
    kind = request.path_params["kind"]
    if kind not in ("gif", "mp4"):
        return PlainTextResponse("downloads are .gif and .mp4", status_code=404)
    if kind == "mp4" and not mp4_available():
        return PlainTextResponse("MP4 needs the mp4 extra on the server", status_code=501)
    if page.downloading:  # one at a time: a page must not hold every render process
        return PlainTextResponse("a download is being made already; wait for it",
                                 status_code=429)
    page.downloading = True
    try:
        await page.bucket.take()
        job = Job(kind, page.source, page.folder, state.config.models_dir, state.config.limits)
        result = await state.renderer.run(job)
    finally:
        page.downloading = False
    if not result["ok"]:
        return JSONResponse(result, status_code=422)
    media = "image/gif" if kind == "gif" else "video/mp4"
    return Response(result["data"], media_type=media, headers={
        "Content-Disposition": f'attachment; filename="moviola.{kind}"'})


def mp4_available() -> bool:
    return importlib.util.find_spec("imageio_ffmpeg") is not None


def same_origin(conn: HTTPConnection) -> bool:
    """No ``Origin`` (not a browser), or one naming this server's own host and port."""
    origin = conn.headers.get("origin")
    return origin is None or urlsplit(origin).netloc == conn.headers.get("host")


async def websocket(ws: WebSocket) -> None:
    state = _state(ws)
    if not authorized(ws) or not same_origin(ws):
        await ws.close(code=1008, reason="not allowed: a valid token and this site's page")
        return
    page = state.pages.open(ws.client.host if ws.client else "")
    if page is None:
        await ws.close(code=1013, reason="too many pages open; try again later")
        return
    try:
        await ws.accept()
        await session.run(ws, page, state.renderer, state.config.models_dir,
                          state.config.limits, mp4_available())
    finally:
        state.pages.close(page)
