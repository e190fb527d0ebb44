"""``moviola serve`` itself: loopback by default, a token required elsewhere and checked on
every route, the pages' folders removed when it stops."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import httpx
import pytest
from websockets.exceptions import InvalidStatus

from moviola.serve.command import loopback
from serve.client import edit, errors, open_page
from serve.server import REPO, start, stop


@pytest.mark.parametrize(("host", "expected"), [
    ("127.0.0.1", True), ("127.8.0.1", True), ("::1", True), ("localhost", True),
    ("0.0.0.0", False), ("192.168.1.10", False), ("::", False), ("example.org", False)])
def test_loopback(host: str, expected: bool) -> None:
    assert loopback(host) is expected


@pytest.mark.parametrize("flags", [["--host", "0.0.0.0"], ["--host", "10.0.0.1", "--port", "1"]])
def test_another_host_without_a_token_is_refused(flags: list[str]) -> None:
    run = subprocess.run([sys.executable, "-m", "moviola", "serve", *flags], timeout=60,
                         capture_output=True, text=True, env={"PYTHONPATH": str(REPO / "src")})
    assert run.returncode == 2
    assert "give it a --token" in run.stderr and "Traceback" not in run.stderr


def test_the_token_guards_every_route_and_stopping_removes_the_pages(tmp_path: Path) -> None:
    server = start(tmp_path, "--token", "s3cret-for-class")
    try:
        for path in ("/", "/api/examples", "/api/examples/06_robot.mdl"):
            assert httpx.get(server.url + path).status_code == 403
            ok = httpx.get(server.url + path, params={"token": "s3cret-for-class"})
            assert ok.status_code == 200
        assert "06_robot.mdl" in httpx.get(server.url + "/api/examples",
                                           headers={"Authorization": "Bearer s3cret-for-class"}
                                           ).json()
        with pytest.raises(InvalidStatus), open_page(server.ws + "?token=wrong"):
            pass
        with open_page(server.ws + "?token=s3cret-for-class") as (_ws, hello):
            assert hello["page"]
            roots = list(server.tmp.glob("moviola-serve-*"))
            assert len(roots) == 1 and (roots[0] / hello["page"]).is_dir()
    finally:
        stop(server)
    assert list(server.tmp.glob("moviola-serve-*")) == []
    assert list(server.cwd.iterdir()) == []


def test_a_render_past_its_memory_is_stopped_and_the_next_renders(tmp_path: Path) -> None:
    server = start(tmp_path, "--memory-mib", "400", "--workers", "1")
    try:
        with open_page(server.ws) as (ws, _):
            # 130 frames of 1000x1000 are kept for the player: 370 MiB on top of the render
            # process (about 190 MiB), past 400; a still fits easily.
            result = edit(ws, 1, "screen 1000 1000\nframes 130\nbasename big\n"
                                 "vary k 0 129 0 1\nsphere 500 500 0 400 k\n")
            assert not result["ok"]
            assert "400 MiB" in errors(result)[0]["message"], result["diagnostics"]
            assert edit(ws, 2, "box 0 0 0 1 1 1\n")["ok"]
    finally:
        stop(server)



@pytest.mark.parametrize(("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_serve_says_it_stopped_and_exits_with_the_code_of_what_stopped_it(
        tmp_path: Path, sig: int, code: int) -> None:
    server = start(tmp_path)
    server.process.send_signal(sig)
    try:
        _, stderr = server.process.communicate(timeout=60)
    finally:
        stop(server)
    assert server.process.returncode == code, stderr
    assert stderr.decode().strip().endswith("stopped serving")
    assert b"Traceback" not in stderr
