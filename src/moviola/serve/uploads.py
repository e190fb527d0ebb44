"""An upload to one page of ``moviola serve`` (a mesh, an OBJ's material library, an image):
checked, reserved, streamed to disk.

Input: the upload's request (its body as it streams in), the page and the name it is for.
Knows: that a name must be a plain file name (no folder part, no leading dot, no control
character or NUL, at most ``NAME_MAX`` bytes) with a suffix of ``settings.UPLOAD_FORMATS``,
one of at most ``max_uploads`` (uploading a name again replaces it); that the bytes a body may
bring are reserved against the page's quota before the first one is read (its Content-Length, or all
the room left), so uploads at once cannot together pass the quota; that the body goes to a
temporary file inside the page's folder chunk by chunk (never whole in memory) and replaces
the name only once complete; that a body too large, too slow (``upload_seconds``) or cut off
leaves nothing behind.
Output: the HTTP response (200 with the name and size, or 400, 408, 413 saying why).
"""

from __future__ import annotations

import asyncio
from pathlib import Path

from starlette.requests import ClientDisconnect, Request
from starlette.responses import JSONResponse, PlainTextResponse, Response

from moviola import settings
from moviola.diagnostics import bounded
from moviola.output import files
from moviola.serve.pages import Page

# Bytes of a name: the system's 255, less what the temporary file it streams to adds
# (``.NAME.XXXXXXXX.part``, ``files.atomic_open``).
NAME_MAX = 255 - len("..12345678.part")


def name_problem(name: str) -> str | None:
    """Why ``name`` may not be an upload's name, or None."""
    if (not name or name.startswith(".") or "/" in name or "\\" in name
            or any(ord(c) < 32 or ord(c) == 127 for c in name)):
        return f"'{bounded(name)}' is not a plain file name"
    if len(name.encode("utf-8", "surrogatepass")) > NAME_MAX:
        return f"'{bounded(name)}' is not a plain file name: more than {NAME_MAX} bytes"
    if Path(name).suffix.lower() not in settings.UPLOAD_FORMATS:
        return ("uploads are mesh files, material libraries and images: "
                + ", ".join(settings.UPLOAD_FORMATS))
    return None


class _TooLarge(Exception):
    pass


async def receive(request: Request, page: Page, name: str) -> Response:
    """Store the request's body as the page's upload ``name``."""
    problem = name_problem(name)
    if problem is not None:
        return PlainTextResponse(problem, status_code=400)
    if name not in page.uploads and len(page.uploads) >= page.limits.max_uploads:
        return PlainTextResponse(f"a page may upload {page.limits.max_uploads} files",
                                 status_code=413)
    room = page.upload_room()
    declared = request.headers.get("content-length", "")
    wanted = int(declared) if declared.isdigit() else room
    if wanted > room or not page.reserve(wanted):
        return _too_large(room)
    page.touch()
    try:
        async with asyncio.timeout(page.limits.upload_seconds):
            size = await _store(request, page, name, wanted)
    except _TooLarge:
        return _too_large(room)
    except TimeoutError:
        return PlainTextResponse(f"the upload took longer than {page.limits.upload_seconds:g} "
                                 "s", status_code=408, headers={"Connection": "close"})
    except ClientDisconnect:  # nobody is left to answer
        return Response(status_code=400)
    except OSError as exc:  # the page closed meanwhile (its folder is gone), a full disk
        return PlainTextResponse(f"cannot store '{name}': {exc.strerror or exc}",
                                 status_code=400)
    finally:
        page.reserved -= wanted
    page.uploads[name] = size
    return JSONResponse({"name": name, "bytes": size})


async def _store(request: Request, page: Page, name: str, most: int) -> int:
    """Write the body to ``name`` in the page's folder as it comes; its size."""
    size = 0
    # Made inside the folder held open, and renamed over the name only if the block succeeds.
    with files.atomic_open(page.folder / name, mode=0o600, root=page.folder) as out:
        async for chunk in request.stream():
            size += len(chunk)
            if size > most:
                raise _TooLarge
            out.write(chunk)
    return size


def _too_large(room: int) -> Response:
    return PlainTextResponse(f"too large: a page may upload {room} more bytes",
                             status_code=413, headers={"Connection": "close"})
