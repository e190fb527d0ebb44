"""``moviola serve`` itself: loopback by default, a token required elsewhere and checked on
every route, only the host names it serves, limits that are positive finite numbers, a busy
port said plainly or the next free one taken, SIGINT however it comes, idle pages closed, the
pages' folders removed when it stops."""

from __future__ import annotations

import contextlib
import re
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import httpx
import pytest
from websockets.exceptions import ConnectionClosed, InvalidStatus

from moviola import cli
from moviola.serve.command import DEFAULT_PORT, PORT_TRIES, loopback
from serve.client import TIMEOUT, dial, edit, errors, open_page
from serve.server import REPO, Server, launch, start, stop, wait_ready


def moviola_serve(*flags: str, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    """``moviola serve`` run to its end (a refusal ends it before any render process)."""
    return subprocess.run([sys.executable, "-m", "moviola", "serve", *flags], timeout=timeout,
                          capture_output=True, text=True, env={"PYTHONPATH": str(REPO / "src")})


@pytest.mark.parametrize(("host", "expected"), [
    ("127.0.0.1", True), ("127.8.0.1", True), ("::1", True), ("localhost", True),
    ("0.0.0.0", False), ("192.168.1.10", False), ("::", False), ("example.org", False)])
def test_loopback(host: str, expected: bool) -> None:
    assert loopback(host) is expected


@pytest.mark.parametrize(("flags", "said"), [
    (["--host", "0.0.0.0"], "give it a --token"),
    (["--host", "10.0.0.1", "--port", "1"], "give it a --token"),
    (["--host", "0.0.0.0", "--token", "random"], "--allowed-host"),
    (["--token", "short"], "at least 8 characters"),
    (["--port", "70000"], "not a port number"),
])
def test_flags_that_cannot_serve_are_refused(flags: list[str], said: str) -> None:
    run = moviola_serve(*flags)
    assert run.returncode == 2, run.stderr
    assert said in run.stderr and "Traceback" not in run.stderr


@pytest.mark.parametrize("flag", ["--workers", "--max-frames", "--max-pixels",
                                  "--render-seconds", "--memory-mib", "--renders-per-second",
                                  "--idle-seconds", "--held-seconds", "--port"])
@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "-1", "0", "many"])
def test_a_limit_must_be_a_positive_finite_number(flag: str, value: str,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exited:
        cli.main(["serve", f"{flag}={value}"])
    assert exited.value.code == 2
    assert f"argument {flag}: must be a positive" in capsys.readouterr().err


def test_nan_seconds_are_refused_by_the_command() -> None:
    run = moviola_serve("--render-seconds", "nan")
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert "argument --render-seconds: must be a positive finite number, not 'nan'" in run.stderr


def test_the_token_guards_every_route_and_stopping_removes_the_pages(tmp_path: Path) -> None:
    server = start(tmp_path, "--token", "s3cret-for-class", "--allowed-host", "Class.Example")
    try:
        for path in ("/", "/api/examples", "/api/examples/06_robot.mdl"):
            assert httpx.get(server.url + path).status_code == 403
            ok = httpx.get(server.url + path, params={"token": "s3cret-for-class"})
            assert ok.status_code == 200
        assert "06_robot.mdl" in httpx.get(server.url + "/api/examples",
                                           headers={"Authorization": "Bearer s3cret-for-class"}
                                           ).json()
        with pytest.raises(InvalidStatus) as refused, open_page(server.ws + "?token=wrong"):
            pass
        assert refused.value.response.status_code == 403
        assert b"a valid token is needed" in refused.value.response.body
        with open_page(server.ws + "?token=s3cret-for-class") as (_ws, hello):
            assert hello["page"]
            roots = list(server.tmp.glob("moviola-serve-*"))
            assert len(roots) == 1 and (roots[0] / hello["page"]).is_dir()
        # The name given with --allowed-host is served (any case); no other is, token or not.
        good = {"Host": f"class.example:{server.port}"}
        assert httpx.get(server.url + "/?token=s3cret-for-class", headers=good).status_code == 200
        bad = httpx.get(server.url + "/?token=s3cret-for-class",
                        headers={"Host": f"other.example:{server.port}"})
        assert bad.status_code == 403 and "does not answer to the host name" in bad.text
    finally:
        stop(server)
    assert list(server.tmp.glob("moviola-serve-*")) == []
    assert list(server.cwd.iterdir()) == []
    assert "Traceback" not in server.log_text()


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


def test_an_idle_page_is_closed_and_its_folder_freed(tmp_path: Path) -> None:
    server = start(tmp_path, "--idle-seconds", "1.5")
    try:
        with open_page(server.ws) as (ws, hello), open_page(server.ws) as (busy, _):
            folder = next(server.tmp.glob(f"moviola-serve-*/{hello['page']}"))
            began = time.monotonic()
            seq = 0
            with pytest.raises(ConnectionClosed) as closed:
                while time.monotonic() < began + TIMEOUT:
                    seq += 1  # the other page keeps editing: it stays open
                    assert edit(busy, seq, "box 0 0 0 1 1 1\n")["ok"]
                    with contextlib.suppress(TimeoutError):
                        ws.recv(timeout=0.3)
            assert closed.value.rcvd is not None and closed.value.rcvd.code == 4001
            assert "without an edit" in closed.value.rcvd.reason
            assert not folder.exists()
            assert edit(busy, seq + 1, "box 0 0 0 1 1 1\n")["ok"]
    finally:
        stop(server)


def ignore_sigint() -> None:
    """What a shell does for a job a script starts with ``&``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@pytest.mark.parametrize(("sig", "code", "ready", "preexec"), [
    (signal.SIGINT, 130, True, None),  # Ctrl-C
    (signal.SIGINT, 130, True, ignore_sigint),  # kill -INT of a job a script started
    (signal.SIGINT, 130, False, None),  # while it starts
    (signal.SIGTERM, 143, True, None),
], ids=["ctrl-c", "kill-int-from-a-script", "while-starting", "sigterm"])
def test_serve_says_it_stopped_and_exits_with_the_code_of_what_stopped_it(
        tmp_path: Path, sig: int, code: int, ready: bool,
        preexec: Callable[[], None] | None) -> None:
    server = launch(tmp_path, preexec_fn=preexec)
    try:
        if ready:
            wait_ready(server)
        else:  # the render processes take seconds to start: it comes meanwhile
            deadline = time.monotonic() + TIMEOUT
            while "starting the render processes" not in server.log_text():
                assert time.monotonic() < deadline and server.process.poll() is None
                time.sleep(0.05)
        server.process.send_signal(sig)
        server.process.wait(timeout=60)
    finally:
        stop(server)
    log = server.log_text()
    assert server.process.returncode == code, log
    assert log.strip().endswith("stopped serving"), log
    assert "Traceback" not in log


def test_a_busy_port_is_said_plainly(tmp_path: Path) -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        run = moviola_serve("--port", str(port))
    assert run.returncode == 2
    assert f"port {port} is in use" in run.stderr and "Traceback" not in run.stderr
    assert "open http" not in run.stderr


def test_without_a_port_the_next_free_one_is_served_and_printed(tmp_path: Path) -> None:
    taken = socket.socket()
    try:
        taken.bind(("127.0.0.1", DEFAULT_PORT))  # if another program has it, all the same
        taken.listen()
    except OSError:
        pass
    log = tmp_path / "serve.log"
    try:
        with log.open("wb") as out:
            process = subprocess.Popen(
                [sys.executable, "-m", "moviola", "serve"], cwd=tmp_path, stderr=out,
                env={"PYTHONPATH": str(REPO / "src"), "TMPDIR": str(tmp_path)})
        try:
            deadline = time.monotonic() + 180
            while not (found := re.search(r"open http://localhost:(\d+)/", log.read_text())):
                assert process.poll() is None and time.monotonic() < deadline, log.read_text()
                time.sleep(0.2)
            port = int(found.group(1))
            assert DEFAULT_PORT < port < DEFAULT_PORT + PORT_TRIES
            assert httpx.get(f"http://127.0.0.1:{port}/api/health").json() == {"ok": True}
        finally:
            process.terminate()
            process.wait(timeout=60)
    finally:
        taken.close()


def test_a_websocket_of_a_client_over_its_cap_hears_too_many_pages(server: Server) -> None:
    with contextlib.ExitStack() as pages:
        for _ in range(60):
            pages.enter_context(dial(server.ws, "127.0.0.7"))
        with dial(server.ws, "127.0.0.7") as extra, pytest.raises(ConnectionClosed) as closed:
            while True:
                extra.recv(timeout=TIMEOUT)
        assert closed.value.rcvd is not None and closed.value.rcvd.code == 1013
        assert "too many pages open from your address (60)" in closed.value.rcvd.reason
        with open_page(server.ws, "127.0.0.8") as (ws, _):  # another client: welcome
            assert edit(ws, 1, "box 0 0 0 1 1 1\n")["ok"]
    assert "Traceback" not in server.log_text()


def test_a_server_full_of_equal_clients_says_too_many_pages(server: Server) -> None:
    with contextlib.ExitStack() as pages:
        for n in range(200):  # one page each for two hundred clients: no one holds more
            pages.enter_context(dial(server.ws, f"127.0.{1 + n // 250}.{1 + n % 250}"))
        with dial(server.ws, "127.0.3.1") as extra, pytest.raises(ConnectionClosed) as closed:
            while True:
                extra.recv(timeout=TIMEOUT)
    assert closed.value.rcvd is not None and closed.value.rcvd.code == 1013
    assert "too many pages open on this server (200)" in closed.value.rcvd.reason
    with open_page(server.ws, "127.0.3.1") as (ws, _):  # room again once they left
        assert edit(ws, 1, "box 0 0 0 1 1 1\n")["ok"]
