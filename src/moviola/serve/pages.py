"""The pages of ``moviola serve``: one per open editor (websocket), each with its own folder.

Input: a new connection (``Pages.open``, with its client and token), its edits, uploads,
downloads and result fetches.
Knows: what belongs to one page and must not leak to another: a temporary folder (its
uploads, its latest large result, the only place a render may write), its latest script, its
render task (a newer edit cancels it, killing the process running it), whether a download is
being made (one at a time), its rate limit (a token bucket: an edit beyond it waits, and a
later edit replaces it while it waits, so typing fast costs nothing and the last state is
always rendered), the bytes per second its websocket may bring (another bucket), the bytes
its uploads hold and reserve, and when it was last active. Page ids are random and
unguessable (they name a page in its upload and download addresses).
Who may hold how many: at most ``max_pages`` pages, ``max_pages_per_client`` for one client
(an address, or an IPv6 /64: one machine's addresses) and, when the server has several
tokens, for one token. When the server is full, a newcomer takes the place of the page idle
longest of the client holding the most, if that client holds more than the newcomer would;
a page idle for ``idle_seconds`` is closed (``Pages.idle``).
Output: ``Page`` objects, or why none; closing a page (or the server) cancels its render,
hangs up its websocket and deletes its folder.
"""

from __future__ import annotations

import asyncio
import contextlib
import ipaddress
import secrets
import shutil
import tempfile
import time
from collections import Counter
from collections.abc import Callable, Coroutine
from pathlib import Path
from typing import Any

from moviola.serve.limits import ServeLimits

# The page folder's subfolders of the server's own files: large results, downloads being made
# (an upload's name never starts with a dot, nor makes a folder).
RESULTS = ".results"
DOWNLOADS = ".downloads"
# Websocket close codes the page tells apart (4000-4999 are the application's own).
CLOSED_IDLE = 4001
CLOSED_FOR_ROOM = 4002
TRY_LATER = 1013  # the standard "try again later": the server is full


def client_of(address: str) -> str:
    """Who a connection's address stands for: an IPv4 address, or an IPv6 /64 (one network's
    machine, which holds the whole block); a name that is no address stands for itself."""
    try:
        ip = ipaddress.ip_address(address)
    except ValueError:
        return address
    if isinstance(ip, ipaddress.IPv6Address):
        if ip.ipv4_mapped is not None:
            return str(ip.ipv4_mapped)
        return str(ipaddress.ip_network(f"{ip}/64", strict=False))
    return str(ip)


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

    async def take(self, amount: float = 1) -> None:
        """Wait until ``amount`` tokens are free (at most ``burst``), and take them."""
        amount = min(amount, self.burst)
        self._refill()
        while self._tokens < amount:
            await asyncio.sleep((amount - self._tokens) / self.rate)
            self._refill()
        self._tokens -= amount


class Page:
    """One editor's state on the server."""

    def __init__(self, page_id: str, folder: Path, limits: ServeLimits, client: str,
                 token: str | None) -> None:
        self.id = page_id
        self.folder = folder
        self.client = client
        self.token = token
        self.limits = limits
        self.bucket = Bucket(limits.renders_per_second, limits.burst)
        # The bytes its websocket brings: the session reads on once they are paid for.
        self.intake = Bucket(limits.received_bytes_per_second, limits.received_bytes_per_second)
        self.source = ""
        self.uploads: dict[str, int] = {}  # name: bytes stored
        self.reserved = 0  # bytes reserved by uploads streaming in
        self.downloading = False  # a GIF or MP4 is being made (one at a time)
        self.result_file: str | None = None  # the latest large result, in RESULTS
        self.last_active = time.monotonic()
        # Hangs up the page's websocket (code, reason); set by the websocket's handler.
        self.hangup: Callable[[int, str], None] | None = None
        self._task: asyncio.Task[None] | None = None

    def touch(self) -> None:
        self.last_active = time.monotonic()

    def reserve(self, wanted: int) -> bool:
        """Reserve ``wanted`` bytes of the page's upload quota, if that many are left."""
        if wanted > self.limits.max_uploads_bytes - sum(self.uploads.values()) - self.reserved:
            return False
        self.reserved += wanted
        return True

    def upload_room(self) -> int:
        """The most one more upload may bring: the body cap, or what is left of the quota."""
        left = self.limits.max_uploads_bytes - sum(self.uploads.values()) - self.reserved
        return max(0, min(self.limits.max_body_bytes, left))

    def supersede(self, work: Coroutine[Any, Any, None]) -> None:
        """Run ``work`` as the page's render, cancelling the one before it."""
        if self._task is not None and not self._task.done():
            self._task.cancel()
        self._task = asyncio.get_running_loop().create_task(work)

    def keep_result(self, file: str | None) -> None:
        """``file`` (``RESULTS/NAME`` in the folder, or none) is the page's result now: every
        other file there (the result it replaces, what a cancelled render left) is deleted."""
        self.result_file = file
        with contextlib.suppress(OSError):
            for path in (self.folder / RESULTS).iterdir():
                if f"{RESULTS}/{path.name}" != file:
                    path.unlink()

    def close(self, code: int | None = None, reason: str = "") -> None:
        if self._task is not None:
            self._task.cancel()
        if code is not None and self.hangup is not None:
            self.hangup(code, reason)
        self.hangup = None
        shutil.rmtree(self.folder, ignore_errors=True)


class Pages:
    """Every open page, each with a folder under one temporary root (removed on close)."""

    def __init__(self, limits: ServeLimits, per_token: bool = False) -> None:
        self.limits = limits
        self.per_token = per_token  # several tokens: each is capped as a client is
        self.root = Path(tempfile.mkdtemp(prefix="moviola-serve-"))
        self.scratch = self.root / "scratch"  # an empty folder for renders of no page
        self.scratch.mkdir(mode=0o700)
        self._pages: dict[str, Page] = {}

    def __len__(self) -> int:
        return len(self._pages)

    def open(self, client: str, token: str | None = None) -> Page | str:
        """A new page for ``client`` (see ``client_of``), or why it gets none."""
        cap = self.limits.max_pages_per_client
        held = Counter(p.client for p in self._pages.values())
        if held[client] >= cap:
            return f"too many pages open from your address ({cap}); close one first"
        if self.per_token and sum(p.token == token for p in self._pages.values()) >= cap:
            return f"too many pages open with this token ({cap}); close one first"
        if len(self._pages) >= self.limits.max_pages and not self._make_room(client, held):
            return (f"too many pages open on this server ({self.limits.max_pages}); "
                    "try again in a minute")
        page_id = secrets.token_urlsafe(16)
        folder = self.root / page_id
        folder.mkdir(mode=0o700)
        page = Page(page_id, folder, self.limits, client, token)
        self._pages[page_id] = page
        return page

    def _make_room(self, client: str, held: Counter[str]) -> bool:
        """Close the page idle longest of the client holding the most pages, if it holds
        more than ``client`` would with one more."""
        heaviest, count = held.most_common(1)[0]
        if count <= held[client] + 1:
            return False
        victim = min((p for p in self._pages.values() if p.client == heaviest),
                     key=lambda p: p.last_active)
        self.close(victim, CLOSED_FOR_ROOM, "closed to make room for another client: your "
                   "address holds the most pages")
        return True

    def get(self, page_id: str) -> Page | None:
        return self._pages.get(page_id)

    def close(self, page: Page, code: int | None = None, reason: str = "") -> None:
        self._pages.pop(page.id, None)
        page.close(code, reason)

    def idle(self) -> None:
        """Close every page idle for ``idle_seconds``."""
        deadline = time.monotonic() - self.limits.idle_seconds
        minutes = self.limits.idle_seconds / 60
        for page in [p for p in self._pages.values() if p.last_active < deadline]:
            self.close(page, CLOSED_IDLE, f"closed after {minutes:g} minutes without an "
                       "edit; type to open it again")

    def close_all(self) -> None:
        for page in list(self._pages.values()):
            self.close(page)
        with contextlib.suppress(OSError):
            shutil.rmtree(self.root)
