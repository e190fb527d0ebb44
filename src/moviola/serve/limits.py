"""What one page of ``moviola serve`` may use: the limits a host sets for a class.

Input: the ``moviola serve`` flags (or defaults).
Knows: every bound the server enforces, stated once: what a script may draw (frames, pixels,
steps, mesh triangles, the animation's memory), what a render may take (seconds of wall time,
bytes of address space), how much a client may send and hold (body and message sizes, renders
and bytes per second, pages, uploads, a result), how long a page or a connection may sit
idle, and how many renders run at once.
Output: one immutable ``ServeLimits``; ``render_limits()`` is the engine's ``Limits`` of it.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from moviola.settings import Limits


@dataclass(frozen=True)
class ServeLimits:
    """Defaults sized for a class of thirty sharing a small server."""

    max_frames: int = 300
    max_pixels: int = 1024 * 1024
    steps: int = 100  # tessellation steps of every render (scripts cannot set them)
    max_mesh_triangles: int = 200_000
    max_animation_mib: float = 400.0  # every frame of an animation is kept for the player
    render_seconds: float = 15.0  # wall time of one render, then its process is killed
    memory_mib: int = 1024  # address space of a render process (RLIMIT_AS)
    max_body_bytes: int = 4 * 1024 * 1024  # an HTTP body (a mesh upload)
    upload_seconds: float = 60.0  # to send one upload's body, then it is refused (408)
    max_message_bytes: int = 256 * 1024  # a websocket message (a script and its wrapping)
    max_uploads_bytes: int = 16 * 1024 * 1024  # all of one page's uploads together
    max_uploads: int = 64  # files one page may upload (each name once; again replaces it)
    # A result's pictures (PNG): up to inline_bytes they ride in the websocket message; above,
    # they wait on disk in the page's folder (the latest result only) for the page to fetch.
    inline_bytes: int = 512 * 1024
    max_result_bytes: int = 64 * 1024 * 1024
    renders_per_second: float = 8.0  # per page; edits beyond it wait and coalesce
    burst: int = 8
    # What a page's websocket may bring, per second (and at once): a student pasting a long
    # script never meets it; a flood of messages waits, read no faster (TCP holds it back).
    received_bytes_per_second: int = 1024 * 1024
    max_pages: int = 200  # open pages (websockets) at once
    # Per client (an address; an IPv6 /64) and per token when several are given: a class
    # behind one router shares an address, so it is generous; it stops one client from
    # holding every page. A full server closes the oldest-idle page of the client holding the
    # most, when that client holds more than the newcomer would.
    max_pages_per_client: int = 60
    idle_seconds: float = 15 * 60.0  # a page without an edit, upload or download is closed
    header_seconds: float = 10.0  # to send a request's head (the websocket's handshake too)
    # An HTTP answer's reader may hold the server's writes back this long in all (a 64 MiB
    # result at 1 MiB/s), then it is cut off: a stopped reader pins no file for long.
    held_seconds: float = 60.0
    # Open connections of one client: its pages' websockets and its browsers' HTTP ones (a
    # class of thirty behind one router: about 7 each).
    max_connections_per_client: int = 256
    concurrency: int = max(1, os.cpu_count() or 1)  # renders by turns; one more is kept free

    def render_limits(self) -> Limits:
        return Limits(max_frames=self.max_frames, max_pixels=self.max_pixels,
                      max_steps=self.steps, max_mesh_triangles=self.max_mesh_triangles,
                      max_animation_gib=self.max_animation_mib / 1024)
