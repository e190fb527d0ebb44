"""Edit-to-picture latency of ``moviola serve``: a still edit of the robot, one page alone and
twenty pages at once; and a newcomer's small render while another client floods the server.

    python benchmarks/serve.py                 # 60 edits alone, 20 pages x 10 edits, 40 abused
    python benchmarks/serve.py --edits 200 --pages 20 --page-edits 20 --abused-edits 100

Input: examples/06_robot.mdl; a real ``moviola serve`` started on 127.0.0.1 (a free port) in a
temporary folder.
Knows: what a student waits for after the editor sends an edit (the page's 50 ms typing pause
comes before it): the edit over the websocket, its render in a warm render process, the PNG
back in the result message, timed from the send to the last byte of the result. Each edit
changes the robot's turn (``rotate y``), so nothing is served from a cache. Alone, one edit
waits for its picture before the next; at once, twenty pages each do the same on threads.
Abused: six pages of one client (127.0.0.1) each render nine thousand tori again and again
(each render runs until it is killed), and a newcomer (127.0.0.5) times ``sphere 250 250 0
100`` edits, one after the other.
Output: median, p95 and max milliseconds on stdout.
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx
from websockets.sync.client import ClientConnection, connect

REPO = Path(__file__).resolve().parents[1]
ROBOT = (REPO / "examples" / "06_robot.mdl").read_text()


def start(folder: Path) -> tuple[subprocess.Popen[bytes], str]:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = {**os.environ, "TMPDIR": str(folder), "PYTHONPATH": str(REPO / "src")}
    process = subprocess.Popen([sys.executable, "-m", "moviola", "serve", "--port", str(port),
                                "--renders-per-second", "1000"], cwd=folder, env=env)
    url = f"http://127.0.0.1:{port}"
    for _ in range(300):
        try:
            if httpx.get(url + "/api/health", timeout=2).status_code == 200:
                return process, url
        except httpx.HTTPError:
            time.sleep(0.2)
    process.kill()
    raise SystemExit("moviola serve did not start")


def edit(ws: ClientConnection, seq: int, angle: int) -> float:
    """Seconds from sending an edit to its result (with the picture) received."""
    source = ROBOT.replace("rotate y 25", f"rotate y {angle}")
    began = time.perf_counter()
    ws.send(json.dumps({"type": "edit", "seq": seq, "source": source}))
    while True:
        message = json.loads(ws.recv(timeout=60))
        if message["type"] == "result" and message["seq"] == seq:
            assert message["ok"] and message["frames"], message
            return time.perf_counter() - began


TORI = "torus 250 250 0 20 200\n" * 9000


def flood(url: str, stop: threading.Event) -> None:
    """One of the abusing client's pages: the heavy script again as soon as it ends."""
    with connect(url.replace("http", "ws") + "/ws", max_size=2**26,
                 source_address=("127.0.0.1", 0)) as ws:
        json.loads(ws.recv(timeout=60))  # hello
        seq = 0
        while not stop.is_set():
            seq += 1
            ws.send(json.dumps({"type": "edit", "seq": seq, "source": TORI}))
            while json.loads(ws.recv(timeout=120)).get("seq") != seq:
                pass


def abused(url: str, count: int, out: list[float]) -> None:
    stop = threading.Event()
    floods = [threading.Thread(target=flood, args=(url, stop)) for _ in range(6)]
    for t in floods:
        t.start()
    time.sleep(2)  # their renders run
    with connect(url.replace("http", "ws") + "/ws", max_size=2**26,
                 source_address=("127.0.0.5", 0)) as ws:
        json.loads(ws.recv(timeout=60))  # hello
        for seq in range(1, count + 1):
            began = time.perf_counter()
            ws.send(json.dumps({"type": "edit", "seq": seq, "source": "sphere 250 250 0 100\n"}))
            while json.loads(ws.recv(timeout=60)).get("seq") != seq:
                pass
            out.append(time.perf_counter() - began)
    stop.set()
    for t in floods:
        t.join()


def page_edits(url: str, count: int, out: list[float], first_angle: int) -> None:
    with connect(url.replace("http", "ws") + "/ws", max_size=2**26) as ws:
        json.loads(ws.recv(timeout=60))  # hello
        edit(ws, 0, first_angle)  # untimed: the page's first render
        for seq in range(1, count + 1):
            out.append(edit(ws, seq, first_angle + seq))


def report(name: str, seconds: list[float]) -> None:
    ms = sorted(s * 1000 for s in seconds)
    p95 = ms[min(len(ms) - 1, round(0.95 * (len(ms) - 1)))]
    print(f"{name:<28} {len(ms):>5} edits  median {statistics.median(ms):7.1f} ms  "
          f"p95 {p95:7.1f} ms  max {ms[-1]:7.1f} ms")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--edits", type=int, default=60)
    parser.add_argument("--pages", type=int, default=20)
    parser.add_argument("--page-edits", type=int, default=10)
    parser.add_argument("--abused-edits", type=int, default=40)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        process, url = start(Path(folder))
        try:
            alone: list[float] = []
            page_edits(url, args.edits, alone, 0)
            together: list[float] = []
            threads = [threading.Thread(target=page_edits,
                                        args=(url, args.page_edits, together, 40 * n))
                       for n in range(args.pages)]
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            newcomer: list[float] = []
            abused(url, args.abused_edits, newcomer)
        finally:
            process.terminate()
            process.wait(timeout=30)
    print(f"moviola serve, robot still edit-to-picture ({os.cpu_count()} cores)")
    report("one page alone", alone)
    report(f"{args.pages} pages at once", together)
    report("newcomer, one client flooding", newcomer)


if __name__ == "__main__":
    main()
