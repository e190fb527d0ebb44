"""Start and stop a real ``moviola serve`` on 127.0.0.1 (a free port), in a process of its
own, for the browser, load and abuse tests: its current folder and TMPDIR are fresh temporary
folders, so a test can check that nothing was written anywhere else; its stderr goes to a log
file, so a test can check that nothing it did put a traceback there."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import httpx

REPO = Path(__file__).resolve().parents[2]


@dataclass
class Server:
    url: str
    cwd: Path  # the server's current folder
    tmp: Path  # its TMPDIR: the pages' folders are made here
    models: Path  # a copy of examples/models, the one folder scripts may read meshes from
    log: Path  # its stderr
    process: subprocess.Popen[bytes]

    @property
    def ws(self) -> str:
        return self.url.replace("http://", "ws://") + "/ws"

    @property
    def port(self) -> int:
        return int(self.url.rsplit(":", 1)[1])

    def log_text(self) -> str:
        return self.log.read_text(encoding="utf-8", errors="replace")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def launch(root: Path, *flags: str, port: int | None = None,
           preexec_fn: Callable[[], object] | None = None) -> Server:
    """``moviola serve`` started (not yet answering) in ``root``'s fresh folders."""
    cwd, tmp, models = root / "cwd", root / "tmp", root / "models"
    for folder in (cwd, tmp):
        folder.mkdir()
    shutil.copytree(REPO / "examples" / "models", models)
    port = free_port() if port is None else port
    env = {**os.environ, "TMPDIR": str(tmp), "PYTHONPATH": str(REPO / "src")}
    log = root / "serve.log"
    with log.open("wb") as out:
        process = subprocess.Popen(
            [sys.executable, "-m", "moviola", "serve", "--port", str(port), "--models",
             str(models), "--examples", str(REPO / "examples"), *flags], cwd=cwd, env=env,
            stderr=out, preexec_fn=preexec_fn)
    return Server(f"http://127.0.0.1:{port}", cwd, tmp, models, log, process)


def start(root: Path, *flags: str) -> Server:
    server = launch(root, *flags)
    wait_ready(server)
    return server


def wait_ready(server: Server) -> None:
    deadline = time.monotonic() + 180  # about 3 s; generous for a loaded CI machine
    while time.monotonic() < deadline:
        if server.process.poll() is not None:
            raise RuntimeError(f"moviola serve ended: {server.log_text()}")
        try:
            if httpx.get(server.url + "/api/health", timeout=2).status_code == 200:
                return
        except httpx.HTTPError:
            time.sleep(0.2)
    server.process.kill()
    raise RuntimeError("moviola serve did not answer within 180 s")


def stop(server: Server) -> None:
    server.process.terminate()
    try:
        server.process.wait(timeout=20)
    except subprocess.TimeoutExpired:
        server.process.kill()
        server.process.wait()


def _alive(pid: int) -> bool:
    try:  # the state follows the name in parentheses, which may hold spaces
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return False


def descendants(pid: int) -> set[int]:
    """Every live process below ``pid`` (its children, theirs, …; not the dead ones not yet
    reaped), from /proc."""
    found: set[int] = set()
    todo = [pid]
    while todo:
        for task in Path(f"/proc/{todo.pop()}/task").glob("*"):
            try:
                children = (task / "children").read_text().split()
            except OSError:
                continue
            for child in map(int, children):
                if child not in found:
                    found.add(child)
                    todo.append(child)
    return {p for p in found if _alive(p)}


def rss_mib(pid: int, field: str = "VmRSS") -> float:
    """A process's resident memory (``VmRSS``, or its peak ``VmHWM``), in MiB."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) / 1024
    raise LookupError(field)
