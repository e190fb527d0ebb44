"""Start and stop a real ``moviola serve`` on 127.0.0.1 (a free port), in a process of its
own, for the browser, load and abuse tests: its current folder and TMPDIR are fresh temporary
folders, so a test can check that nothing was written anywhere else."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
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
    process: subprocess.Popen[bytes]

    @property
    def ws(self) -> str:
        return self.url.replace("http://", "ws://") + "/ws"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def start(root: Path, *flags: str) -> Server:
    cwd, tmp, models = root / "cwd", root / "tmp", root / "models"
    for folder in (cwd, tmp):
        folder.mkdir()
    shutil.copytree(REPO / "examples" / "models", models)
    port = free_port()
    env = {**os.environ, "TMPDIR": str(tmp), "PYTHONPATH": str(REPO / "src")}
    process = subprocess.Popen(
        [sys.executable, "-m", "moviola", "serve", "--port", str(port), "--models", str(models),
         "--examples", str(REPO / "examples"), *flags], cwd=cwd, env=env,
        stderr=subprocess.PIPE)
    server = Server(f"http://127.0.0.1:{port}", cwd, tmp, models, process)
    deadline = time.monotonic() + 180  # about 3 s; generous for a loaded CI machine
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise RuntimeError(f"moviola serve ended: {process.stderr.read().decode()}")
        try:
            if httpx.get(server.url + "/api/health", timeout=2).status_code == 200:
                return server
        except httpx.HTTPError:
            time.sleep(0.2)
    process.kill()
    raise RuntimeError("moviola serve did not answer within 180 s")


def stop(server: Server) -> None:
    server.process.terminate()
    try:
        server.process.wait(timeout=20)
    except subprocess.TimeoutExpired:
        server.process.kill()
        server.process.wait()
    if server.process.stderr is not None:
        server.process.stderr.close()


