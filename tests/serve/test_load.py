"""Load against a real server of its own, with 127.0.0.x addresses as clients: one client
filling every page and every render process must leave a newcomer a page and a fast render,
and pages that never read their results must not grow the server's memory past its bound.
Bounded: a fixed count of pages and edits, every wait with a timeout."""

from __future__ import annotations

import contextlib
import json
import socket
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import ClientConnection, connect

from serve.client import TIMEOUT, dial, edit, open_page, result_of
from serve.server import Server, descendants, rss_mib, start, stop

# The starvation: nine thousand tori, each page's render runs until it is killed.
TORI = "torus 250 250 0 20 200\n" * 9000
SPHERE = "sphere 250 250 0 100\n"  # the newcomer's small render
RSS_BOUND_MIB = 300  # docs/serve.md states it


def keep_rendering(ws: ClientConnection, stop_at: threading.Event) -> None:
    """Send the heavy script again as soon as its last render ends (killed at its time)."""
    seq = 0
    with contextlib.suppress(ConnectionClosed, TimeoutError):
        assert json.loads(ws.recv(timeout=TIMEOUT))["type"] == "hello"
        while not stop_at.is_set():
            seq += 1
            ws.send(json.dumps({"type": "edit", "seq": seq, "source": TORI}))
            result_of(ws, seq)


def closed_with(ws: ClientConnection) -> int | None:
    """The close code ``ws`` got (its unread messages skipped), or None if it is open."""
    with contextlib.suppress(TimeoutError):
        try:
            while True:
                ws.recv(timeout=0.01)
        except ConnectionClosed as closed:
            return closed.rcvd.code if closed.rcvd is not None else 1006
    return None


def test_a_newcomer_gets_a_page_and_a_fast_render_while_others_abuse(tmp_path: Path) -> None:
    # One process the flooding client may hold, and the one kept for a newcomer.
    server = start(tmp_path, "--render-seconds", "4", "--workers", "1")
    stop_at = threading.Event()
    try:
        with contextlib.ExitStack() as pages:
            # Every page taken: 60 each from 127.0.0.1-.3 (the cap of one client), 20 from .4.
            filled = {a: [pages.enter_context(dial(server.ws, f"127.0.0.{a}"))
                          for _ in range(n)] for a, n in ((1, 60), (2, 60), (3, 60), (4, 20))}
            # Six pages of one client keep every render process it may hold busy.
            abusers = [threading.Thread(target=keep_rendering, args=(ws, stop_at))
                       for ws in filled[1][:6]]
            for thread in abusers:
                thread.start()
            time.sleep(1)  # their renders run
            seconds = []
            with open_page(server.ws, "127.0.0.5") as (ws, _):
                for seq in range(1, 21):
                    began = time.monotonic()
                    assert edit(ws, seq, SPHERE)["ok"]
                    seconds.append(time.monotonic() - began)
            # The newcomer's page was made by closing the oldest-idle page of the client
            # holding the most; none of the others was touched.
            codes = [closed_with(ws) for ws in filled[1][6:]]
            assert codes.count(4002) == 1 and codes.count(None) == len(codes) - 1, codes
            assert all(closed_with(ws) is None for a in (2, 3, 4) for ws in filled[a])
            stop_at.set()
        for thread in abusers:
            thread.join(timeout=TIMEOUT)
    finally:
        stop_at.set()
        stop(server)
    p95 = float(np.percentile(seconds, 95))
    assert p95 <= 2.0, seconds
    assert "Traceback" not in server.log_text()


def noise_mesh(path: Path, triangles: int) -> None:
    """Random triangles over a 1024x1024 canvas: their wireframe is a picture that hardly
    compresses (a large PNG for little render time)."""
    rng = np.random.default_rng(7)
    points = rng.uniform(0, 1024, (3 * triangles, 2))
    path.write_text("".join(f"v {x:.1f} {y:.1f} 0\n" for x, y in points)
                    + "".join(f"f {3 * i + 1} {3 * i + 2} {3 * i + 3}\n"
                              for i in range(triangles)))


@contextlib.contextmanager
def never_reading(server: Server, source: str) -> Iterator[ClientConnection]:
    """A page whose socket takes a few kB and whose reader stops after one message; cut off
    at the end (a close handshake would wait behind what it never read)."""
    sock = socket.socket()
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    sock.bind((source, 0))
    sock.connect(("127.0.0.1", server.port))
    with connect(server.ws, sock=sock, open_timeout=TIMEOUT, max_size=2**26,
                 compression=None, max_queue=1, ping_interval=None) as ws:
        try:
            yield ws
        finally:
            ws.close_socket()


def cpu_seconds(pids: set[int]) -> float:
    total = 0.0
    for pid in pids:
        with contextlib.suppress(OSError, IndexError):
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
            total += int(fields[11]) + int(fields[12])  # utime, stime (clock ticks)
    return total / 100


def wait_idle(server: Server) -> None:
    """Until the render processes have used no CPU for a second."""
    deadline, last = time.monotonic() + 180, -1.0
    while time.monotonic() < deadline:
        now = cpu_seconds(descendants(server.process.pid))
        if now == last:
            return
        last = now
        time.sleep(1)


def test_sixty_pages_that_never_read_keep_the_server_small(tmp_path: Path) -> None:
    server = start(tmp_path)
    noise_mesh(server.models / "noise.obj", 1200)
    still = "screen 1024 1024\nshading wireframe\nmesh :noise.obj\n"  # about 220 kB of PNG
    # Four frames of it: about 900 kB, fetched from disk.
    animation = "frames 4\nbasename n\nvary k 0 3 0 1\nmove 8 0 0 k\n" + still
    try:
        with contextlib.ExitStack() as pages:
            for n in range(60):
                ws = pages.enter_context(never_reading(server, f"127.0.0.{n % 4 + 1}"))
                ws.send(json.dumps({"type": "edit", "seq": 1,
                                    "source": animation if n < 6 else still}))
            wait_idle(server)
            with open_page(server.ws, "127.0.0.9") as (ws, _):  # the server still answers
                result = edit(ws, 1, still)
            assert result["ok"] and len(result["frames"][0]) > 200_000  # a large still, inline
            peak = rss_mib(server.process.pid, "VmHWM")
    finally:
        stop(server)
    assert peak <= RSS_BOUND_MIB, peak
    assert "Traceback" not in server.log_text()
