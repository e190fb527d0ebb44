"""The pages of ``moviola serve``: one per open editor (websocket), each with its own folder.

Input: a new connection (``Pages.open``), its edits, uploads and downloads.
Knows: what belongs to one page and must not leak to another: a temporary folder (its
uploads, and the only place a render may write), its latest script, its render task (a newer
edit cancels it, killing the process running it), whether a download is being made (one at
a time), its rate limit (a token bucket: an edit
beyond it waits, and a later edit replaces it while it waits, so typing fast costs nothing and
the last state is always rendered), and the bytes it has uploaded. Page ids are random and
unguessable (they name a page in its upload and download addresses).
At most ``max_pages`` are open, ``max_pages_per_client`` from one address.
Output: ``Page`` objects; closing a page (or the server) cancels its render and deletes its
folder.
"""

from __future__ import annotations

import asyncio
import contextlib
import secrets
import shutil
import tempfile
import time
from collections.abc import Coroutine
from pathlib import Path
from typing import Any

from moviola.serve.limits import ServeLimits


class Bucket:
    """A token bucket: ``rate`` takes a second on average, ``burst`` at once."""

    def __init__(self, rate: float, burst: int) -> None:
        self.rate = rate
        self.burst = burst
        self._tokens = float(burst)
        self._stamp = time.monotonic()

    def _refill(self) -> None:
        now = time.monotonic()
        self._tokens = min(self.burst, self._tokens + (now - self._stamp) * self.rate)
        self._stamp = now

    async def take(self) -> None:
        """Wait until a token is free, and take it."""
        self._refill()
        while self._tokens < 1:
            await asyncio.sleep((1 - self._tokens) / self.rate)
            self._refill()
        self._tokens -= 1


class Page:
    """One editor's state on the server."""

    def __init__(self, page_id: str, folder: Path, limits: ServeLimits, client: str) -> None:
        self.id = page_id
        self.folder = folder
        self.client = client
        self.bucket = Bucket(limits.renders_per_second, limits.burst)
        self.source = ""
        self.uploaded_bytes = 0
        self.downloading = False  # a GIF or MP4 is being made (one at a time)
        self._task: asyncio.Task[None] | None = None

    def supersede(self, work: Coroutine[Any, Any, None]) -> None:
        """Run ``work`` as the page's render, cancelling the one before it."""
        if self._task is not None and not self._task.done():
            self._task.cancel()
        self._task = asyncio.get_running_loop().create_task(work)

    def close(self) -> None:
        if self._task is not None:
            self._task.cancel()
        shutil.rmtree(self.folder, ignore_errors=True)


class Pages:
    """Every open page, each with a folder under one temporary root (removed on close)."""

    def __init__(self, limits: ServeLimits) -> None:
        self.limits = limits
        self.root = Path(tempfile.mkdtemp(prefix="moviola-serve-"))
        self._pages: dict[str, Page] = {}

    def __len__(self) -> int:
        return len(self._pages)

    def open(self, client: str) -> Page | None:
        """A new page for ``client`` (its address), or None when the server or the client
        has as many pages open as it may."""
        if (len(self._pages) >= self.limits.max_pages
                or sum(p.client == client for p in self._pages.values())
                >= self.limits.max_pages_per_client):
            return None
        page_id = secrets.token_urlsafe(16)
        folder = self.root / page_id
        folder.mkdir(mode=0o700)
        page = Page(page_id, folder, self.limits, client)
        self._pages[page_id] = page
        return page

    def get(self, page_id: str) -> Page | None:
        return self._pages.get(page_id)

    def close(self, page: Page) -> None:
        self._pages.pop(page.id, None)
        page.close()

    def close_all(self) -> None:
        for page in list(self._pages.values()):
            self.close(page)
        with contextlib.suppress(OSError):
            shutil.rmtree(self.root)
