"""What one page of ``moviola serve`` may use: the limits a host sets for a class.

Input: the ``moviola serve`` flags (or defaults).
Knows: every bound the server enforces, stated once: what a script may draw (frames, pixels,
steps, mesh triangles, the animation's memory), what a render may take (seconds of wall time,
bytes of address space), how much a client may send (body and message sizes, renders per
second), and how many renders run at once.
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
    max_message_bytes: int = 256 * 1024  # a websocket message (a script and its wrapping)
    max_uploads_bytes: int = 16 * 1024 * 1024  # all of one page's uploads together
    renders_per_second: float = 8.0  # per page; edits beyond it wait and coalesce
    burst: int = 8
    max_pages: int = 200  # open pages (websockets) at once
    # Per address: a class behind one router shares one, so it is generous; it stops one
    # client from holding every page (and a page's share of the render processes).
    max_pages_per_client: int = 60
    concurrency: int = max(1, os.cpu_count() or 1)  # render processes at once

    def render_limits(self) -> Limits:
        return Limits(max_frames=self.max_frames, max_pixels=self.max_pixels,
                      max_steps=self.steps, max_mesh_triangles=self.max_mesh_triangles,
                      max_animation_gib=self.max_animation_mib / 1024)
