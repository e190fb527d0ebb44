"""Ctrl-C in the middle of a real render, then the same command again: clean stop, complete files,
same bytes.

A 40-frame lit, shaded animation renders on two worker processes; once a few frames exist the
test sends SIGINT to the ``moviola`` process (as a terminal's Ctrl-C reaches the parent; the
workers ignore it), then runs it again and compares every file with an uninterrupted render.
"""

from __future__ import annotations

import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from reliability.subprocesses import cli_env, moviola_command, run_cli

SCRIPT = Path(__file__).parent / "scripts" / "lit_spin.mdl"
# Heavy enough (~80 ms a frame) that the SIGINT lands long before the 40th frame.
FLAGS = ("--workers", "2", "--steps", "200", "--quiet")


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def _interrupt_after_frames(out: Path, frames: int) -> subprocess.CompletedProcess[str]:
    """Start a render, SIGINT it once ``frames`` frames are on disk, return how it ended."""
    proc = subprocess.Popen(moviola_command("render", SCRIPT, "-o", out, *FLAGS),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=cli_env())
    deadline = time.monotonic() + 60
    anim = out / "anim"
    while time.monotonic() < deadline and proc.poll() is None:
        if anim.is_dir() and len(list(anim.glob("*.png"))) >= frames:
            break
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


def test_ctrl_c_stops_cleanly_and_a_rerun_gives_identical_bytes(tmp_path: Path) -> None:
    interrupted, reference = tmp_path / "interrupted", tmp_path / "reference"
    # The uninterrupted render first: the reference bytes.
    assert run_cli("render", SCRIPT, "-o", reference, *FLAGS).returncode == 0
    ended = _interrupt_after_frames(interrupted, 1)

    assert ended.returncode == 130, ended.stderr
    assert ended.stderr.strip() == "error: interrupted", ended.stderr  # one line, no traceback
    assert not list(interrupted.rglob("*.part"))
    assert not (interrupted / "spin.gif").exists()  # the animation needs every frame
    done = sorted((interrupted / "anim").glob("*.png"))
    assert 1 <= len(done) < 40
    for path in done:
        with Image.open(path) as im:
            im.load()  # decodes every row: a truncated file raises here
            assert im.size == (320, 240)

    resumed = run_cli("render", SCRIPT, "-o", interrupted, *FLAGS)
    assert resumed.returncode == 0, resumed.stderr
    got, want = _files(interrupted), _files(reference)
    assert sorted(got) == sorted(want) and len(want) == 42  # 40 frames, GIF, its key
    assert [name for name in want if got[name] != want[name]] == []


ANIM = "screen 20 20 frames 4 basename a vary k 0 3 0 1 move 5 5 0 k sphere 5 5 0 4"


def test_a_rerun_renders_frames_that_do_not_decode_again(tmp_path: Path) -> None:
    script = tmp_path / "a.mdl"
    script.write_text(ANIM)
    assert run_cli("render", script, "-o", tmp_path / "ref", "--quiet").returncode == 0
    assert run_cli("render", script, "-o", tmp_path / "out", "--quiet").returncode == 0
    anim = tmp_path / "out" / "anim"
    (anim / "a000.png").write_bytes(b"")
    (anim / "a001.png").write_bytes(b"garbage")
    (anim / "a002.png").write_bytes((anim / "a002.png").read_bytes()[:100])  # truncated
    out = run_cli("render", script, "-o", tmp_path / "out", "--workers", "1")
    assert out.returncode == 0, out.stderr
    assert _files(tmp_path / "out") == _files(tmp_path / "ref")


def test_a_rerun_with_another_size_renders_those_frames_again(tmp_path: Path) -> None:
    script = tmp_path / "a.mdl"
    script.write_text(ANIM)
    assert run_cli("render", script, "-o", tmp_path, "--quiet").returncode == 0
    (tmp_path / "anim" / "a003.png").unlink()
    out = run_cli("render", script, "-o", tmp_path, "--size", "30x30")
    assert out.returncode == 0, out.stderr
    with Image.open(tmp_path / "a.gif") as gif:
        assert gif.size == (30, 30)
    for frame in sorted((tmp_path / "anim").glob("*.png")):
        with Image.open(frame) as im:
            assert im.size == (30, 30)


def test_a_second_ctrl_c_still_stops_the_render(tmp_path: Path) -> None:
    script = tmp_path / "slow.mdl"
    script.write_text("screen 300 300 frames 30 basename s vary k 0 29 0 1 shading phong "
                      "rotate y 360 k torus 150 150 0 30 100 sphere 150 150 0 80")
    proc = subprocess.Popen(moviola_command("render", script, "-o", tmp_path, "--workers", "2",
                                            "--steps", "300"),
                            stderr=subprocess.PIPE, text=True, env=cli_env())
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not list(tmp_path.glob("anim/*.png")):
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    time.sleep(0.02)  # the second one lands while the running frames finish
    proc.send_signal(signal.SIGINT)
    try:
        _, stderr = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        pytest.fail("the render hung after a second Ctrl-C")
    assert proc.returncode == 130 and "Traceback" not in stderr, stderr
    assert not list(tmp_path.rglob("*.part"))


# SIGINT at the Nth Python call after ``moviola.process.run`` begins (the command's entry):
# a deterministic way to land a Ctrl-C anywhere, from its first import to its exit.
_AT_CALL = """
import os, signal, sys
N = int(sys.argv.pop(1))
calls = -1
def count(frame, event, arg):
    global calls
    if event != "call":
        return
    if calls < 0:
        if frame.f_code.co_name == "run" and frame.f_code.co_filename.endswith("process.py"):
            calls = 0
        return
    calls += 1
    if calls == N:
        os.kill(os.getpid(), signal.SIGINT)
sys.setprofile(count)
import atexit
atexit.register(lambda: N == 0 and print("calls", calls, file=sys.stderr))
from moviola.process import run
sys.argv[0] = "moviola"
run()
"""


def _interrupted_at(call: int, *args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", _AT_CALL, str(call), *map(str, args)],
                          capture_output=True, text=True, env=cli_env(), timeout=120)


def test_ctrl_c_at_any_moment_is_one_line_and_130_never_a_traceback(tmp_path: Path) -> None:
    still = ("render", Path(__file__).parents[2] / "examples" / "06_robot.mdl", "-o",
             tmp_path)
    whole = _interrupted_at(0, *still)
    assert whole.returncode == 0, whole.stderr
    total = int(whole.stderr.split("calls ")[-1])
    # While the command's modules load, parse, compile, draw, write and exit, and among
    # them in a weak reference's callback, where an exception would be lost (call 1287
    # when this was written): each of these once.
    moments = sorted({*np.geomspace(1, 0.95 * total, 24).astype(int), *range(1280, 1296)})
    for call in moments:
        done = _interrupted_at(call, *still)
        assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr, (
            call, done.stderr)
        # -2: after the command is done, Ctrl-C ends the process as it ends any other
        assert done.returncode in (130, -2), (call, done.returncode, done.stderr)
        if done.returncode == 130:
            assert done.stderr.strip().endswith("error: interrupted"), (call, done.stderr)
            assert "internal error" not in done.stderr, (call, done.stderr)


def _ignore_sigint() -> None:
    """What a shell does for a job a script starts with ``&``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


_SWALLOWED = """
import os, signal, sys, time
from moviola import cli
def main(argv, sigterm):
    try:  # as Cython's memoryview code registers its types with collections.abc
        os.kill(os.getpid(), signal.{signal})
        time.sleep(5)
    except:  # noqa: E722
        pass
    return 0
cli._main = main
from moviola.process import run
sys.argv[0] = "moviola"
run()
"""


@pytest.mark.parametrize(("sent", "code", "line"), [("SIGINT", 130, "error: interrupted"),
                                                    ("SIGTERM", 143, "error: terminated")])
def test_a_signal_that_code_on_the_way_catches_and_drops_still_ends_the_command(
        sent: str, code: int, line: str) -> None:
    done = subprocess.run([sys.executable, "-c", _SWALLOWED.format(signal=sent), "render",
                           "x.mdl"], capture_output=True, text=True, env=cli_env(), timeout=60)
    assert done.returncode == code and done.stderr.strip() == line, done


# A Ctrl-C that strikes while a class is made (as a module loads): Python 3.11 raises a
# RuntimeError from it ("Error calling __set_name__"), in a command or as cli itself loads.
_WRAPPED = """
import os, signal, sys, time
WHERE = sys.argv.pop(1)
def wrapped_interrupt():
    try:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(5)
    except KeyboardInterrupt as stop:
        raise RuntimeError("Error calling __set_name__ on 'Field' instance") from stop
class LoadingCli:
    def find_spec(self, name, path=None, target=None):
        if name == "moviola.cli" and WHERE == "while-cli-loads":
            wrapped_interrupt()
if WHERE == "in-the-command":
    from moviola import cli
    cli.cmd_render = lambda args, console: wrapped_interrupt()
sys.meta_path.insert(0, LoadingCli())
from moviola.process import run
sys.argv[0] = "moviola"
run()
"""


@pytest.mark.parametrize("where", ["in-the-command", "while-cli-loads"])
def test_a_ctrl_c_wrapped_in_another_exception_is_a_ctrl_c(where: str, tmp_path: Path) -> None:
    script = tmp_path / "s.mdl"
    script.write_text("sphere 250 250 0 100\n")
    done = subprocess.run([sys.executable, "-c", _WRAPPED, where, "render", str(script),
                           "-o", str(tmp_path)], capture_output=True, text=True,
                          env=cli_env(), timeout=60)
    assert done.returncode == 130 and done.stderr == "error: interrupted\n", done


def test_kill_int_at_any_moment_of_serves_start_stops_it(tmp_path: Path) -> None:
    # Started by a script with ``&`` (SIGINT ignored), a server heeds SIGINT from the first
    # moment its command runs (after signal.signal's own few calls), while its modules load
    # and its render processes start (ready at about 140,000 calls when this was written).
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = str(probe.getsockname()[1])
    for call in sorted({*np.geomspace(5, 100_000, 10).astype(int)}):
        try:
            done = subprocess.run(
                [sys.executable, "-c", _AT_CALL, str(call), "serve", "--port", port],
                capture_output=True, text=True, env={**cli_env(), "TMPDIR": str(tmp_path)},
                timeout=60, preexec_fn=_ignore_sigint)
        except subprocess.TimeoutExpired:
            pytest.fail(f"SIGINT at call {call} was ignored: the server went on serving")
        assert "Traceback" not in done.stderr, (call, done.stderr)
        assert done.returncode == 130, (call, done.returncode, done.stderr)
        assert done.stderr.strip().endswith("stopped serving"), (call, done.stderr)


def test_kill_int_stops_a_watch_a_script_started_in_the_background(tmp_path: Path) -> None:
    script = tmp_path / "w.mdl"
    script.write_text("screen 40 40\nsphere 20 20 0 10\n")
    with subprocess.Popen(
            [sys.executable, "-m", "moviola", "watch", str(script), "-o", str(tmp_path / "out")],
            stderr=subprocess.PIPE, text=True, env=cli_env(), preexec_fn=_ignore_sigint
    ) as watching:
        assert watching.stderr is not None
        try:
            for line in watching.stderr:  # its first render done, it waits for the next save
                if line.startswith("watching"):
                    break
            watching.send_signal(signal.SIGINT)
            code = watching.wait(timeout=30)
        finally:
            watching.kill()
        rest = watching.stderr.read()
    assert code == 130, rest
    assert rest.strip().endswith("stopped watching") and "Traceback" not in rest, rest
