"""``moviola watch``: a render per save, diagnostics on a bad save, and the watch goes on.

Every wait is bounded. A save can land before the watcher is listening (watchfiles starts
after the first render), so the tests save again until the effect shows, up to a deadline.
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from moviola.watch import watch

TIMEOUT = 90.0  # generous: the machine running the tests may be loaded
GOOD = "screen 40 40\nsphere 20 20 0 10\nsave {name}\n"
BAD = "screen 40 40\nsphre 20 20 0 10\n"


def until(condition: Callable[[], bool], save: Callable[[], None] | None = None,
          timeout: float = TIMEOUT) -> bool:
    """Poll ``condition``; call ``save`` now and then (a save may have been missed)."""
    deadline = time.monotonic() + timeout
    next_save = 0.0
    while time.monotonic() < deadline:
        if condition():
            return True
        if save is not None and time.monotonic() >= next_save:
            save()
            next_save = time.monotonic() + 1.5
        time.sleep(0.05)
    return condition()


class Lines:
    """Collects a stream's lines on a thread, so reading never blocks the test."""

    def __init__(self, stream: object) -> None:
        self.lines: list[str] = []
        self.thread = threading.Thread(target=self._read, args=(stream,), daemon=True)
        self.thread.start()

    def _read(self, stream: object) -> None:
        for line in stream:  # type: ignore[attr-defined]
            self.lines.append(line)

    def has(self, text: str) -> bool:
        return any(text in line for line in self.lines)

    def __str__(self) -> str:
        return "".join(self.lines)


def replace_file(path: Path, text: str) -> None:
    """Save the way many editors do: write a temporary file, then rename it over the script."""
    tmp = path.with_name(path.name + ".tmp~")
    tmp.write_text(text)
    os.replace(tmp, path)


@pytest.fixture
def watcher(tmp_path: Path):  # type: ignore[no-untyped-def]
    script = tmp_path / "s.mdl"
    script.write_text(GOOD.format(name="first.png"))
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONUNBUFFERED": "1", "NO_COLOR": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "moviola", "watch", str(script), "-o",
                             str(out)], stderr=subprocess.PIPE, stdout=subprocess.DEVNULL,
                            text=True, env=env, cwd=tmp_path)
    lines = Lines(proc.stderr)
    try:
        yield script, out, proc, lines
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=20)
        lines.thread.join(timeout=20)  # the pipe's end: then it may be closed
        proc.stderr.close()  # type: ignore[union-attr]


def test_watch_renders_every_save_and_survives_a_bad_one(watcher) -> None:  # type: ignore[no-untyped-def]
    script, out, proc, lines = watcher
    assert until(lambda: (out / "first.png").is_file()), f"no first render:\n{lines}"
    assert until(lambda: lines.has("watching")), str(lines)

    assert until(lambda: lines.has("unknown command 'sphre'"),
                 lambda: script.write_text(BAD)), f"no diagnostic:\n{lines}"
    assert proc.poll() is None, f"a bad save ended the watch:\n{lines}"

    assert until(lambda: (out / "second.png").is_file(),
                 lambda: script.write_text(GOOD.format(name="second.png"))), str(lines)
    assert until(lambda: lines.has("second.png")), "the new output path is printed"

    assert until(lambda: (out / "third.png").is_file(),
                 lambda: replace_file(script, GOOD.format(name="third.png"))), (
        f"a save by rename was missed:\n{lines}")
    assert proc.poll() is None


class Notes:
    def __init__(self) -> None:
        self.messages: list[str] = []

    def info(self, message: str) -> None:
        self.messages.append(message)

    def error(self, message: str) -> None:
        self.messages.append("error: " + message)


def test_a_crash_inside_a_render_does_not_end_the_watch(tmp_path: Path) -> None:
    script = tmp_path / "s.mdl"
    script.write_text("v0")
    calls: list[int] = []

    def render_once() -> int:
        calls.append(len(calls))
        if len(calls) == 2:
            raise RuntimeError("boom")
        return 0

    notes = Notes()
    result: list[int] = []
    thread = threading.Thread(
        target=lambda: result.append(watch(script, render_once, notes, stop_after=2)),
        daemon=True)
    thread.start()
    saves = iter(range(10**6))
    assert until(lambda: len(calls) >= 3, lambda: script.write_text(f"v{next(saves)}"))
    thread.join(timeout=TIMEOUT)
    assert result == [0]
    assert any("internal error: RuntimeError: boom" in m for m in notes.messages)


def test_a_deleted_script_is_waited_for(tmp_path: Path) -> None:
    script = tmp_path / "s.mdl"
    script.write_text("v0")
    calls: list[int] = []
    notes = Notes()
    thread = threading.Thread(
        target=lambda: watch(script, lambda: calls.append(1) or 0, notes, stop_after=1),
        daemon=True)
    thread.start()
    assert until(lambda: any("gone" in m for m in notes.messages),
                 lambda: (script.write_text("x"), script.unlink())), notes.messages
    assert len(calls) == 1, "a deletion is not a save"
    assert until(lambda: len(calls) == 2, lambda: script.write_text("back"))
    thread.join(timeout=TIMEOUT)
    assert not thread.is_alive()


def test_a_missing_folder_is_not_watched(tmp_path: Path) -> None:
    notes = Notes()
    code = watch(tmp_path / "nowhere" / "s.mdl", lambda: 66, notes)
    assert code == 66
    assert not any("watching" in m for m in notes.messages)
