"""Ctrl-C in the middle of a real render, then ``--resume``: clean stop, complete files, same bytes.

A 40-frame lit, shaded animation renders on two worker processes; once a few frames exist the
test sends SIGINT to the ``moviola`` process (as a terminal's Ctrl-C reaches the parent; the
workers ignore it), then resumes and compares every file with an uninterrupted render.
"""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

from PIL import Image

from reliability.subprocesses import cli_env, moviola_command, run_cli

SCRIPT = Path(__file__).parent / "scripts" / "lit_spin.mdl"
# Heavy enough (~80 ms a frame) that the SIGINT lands long before the 40th frame.
FLAGS = ("--workers", "2", "--steps", "200", "-q")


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


def test_ctrl_c_stops_cleanly_and_resume_gives_identical_bytes(tmp_path: Path) -> None:
    interrupted, reference = tmp_path / "interrupted", tmp_path / "reference"
    # The uninterrupted render first: it also fills the Numba cache the others then load.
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

    resumed = run_cli("render", SCRIPT, "-o", interrupted, "--resume", *FLAGS)
    assert resumed.returncode == 0, resumed.stderr
    got, want = _files(interrupted), _files(reference)
    assert sorted(got) == sorted(want) and len(want) == 41
    assert [name for name in want if got[name] != want[name]] == []
