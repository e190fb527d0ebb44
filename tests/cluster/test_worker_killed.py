"""A worker process killed by its pid mid-render: every frame is still there, same bytes; all
of them killed, at start-up or mid-render, again and again: exit 69 and the documented line."""

from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import threading
import time
from pathlib import Path
from typing import Any

import moviola
from cluster.scenes import SLOW, files_of
from reliability.subprocesses import assert_clean_failure, cli_env, moviola_command


def _kill_one_worker_when_frames_exist(client: Any, anim: Path, frames: int) -> threading.Thread:
    pids = list(client.run(os.getpid).values())
    assert len(pids) == 2

    def kill() -> None:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and len(list(anim.glob("*.png"))) < frames:
            time.sleep(0.01)
        os.kill(pids[0], signal.SIGKILL)

    thread = threading.Thread(target=kill, daemon=True)
    thread.start()
    return thread


def test_a_killed_worker_loses_no_frame(client: Any, tmp_path: Path) -> None:
    killer = _kill_one_worker_when_frames_exist(client, tmp_path / "cluster" / "anim", 3)
    result = moviola.render_source(SLOW, tmp_path / "cluster", cluster=client)
    killer.join(timeout=5)
    assert not killer.is_alive()
    assert len(list((tmp_path / "cluster" / "anim").glob("*.png"))) == 24
    assert result.reused == []
    moviola.render_source(SLOW, tmp_path / "local", workers=2)
    want, got = files_of(tmp_path / "local"), files_of(tmp_path / "cluster")
    assert sorted(got) == sorted(want)
    assert [name for name in want if got[name] != want[name]] == []


def _descendants(pid: int) -> list[int]:
    """Every process below ``pid`` (a local cluster's nannies and their workers)."""
    kids = [int(p) for p in subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)],
                                           capture_output=True, text=True).stdout.split()]
    return kids + [g for k in kids for g in _descendants(k)]


def _render_killing_its_cluster(tmp_path: Path, when_frames: int | None
                                ) -> subprocess.CompletedProcess[str]:
    """``moviola render --cluster local:2`` whose worker processes are all killed, again and
    again: from their start (``when_frames`` None) or once that many frames are written."""
    script = tmp_path / "slow.mdl"
    script.write_text(SLOW)
    anim = tmp_path / "out" / "anim"
    proc = subprocess.Popen(moviola_command("render", script, "-o", tmp_path / "out",
                                            "--cluster", "local:2"),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=cli_env())
    deadline = time.monotonic() + 120
    while proc.poll() is None and time.monotonic() < deadline:
        if when_frames is None or len(list(anim.glob("*.png"))) >= when_frames:
            for pid in _descendants(proc.pid):
                with contextlib.suppress(OSError):
                    if "resource_tracker" not in Path(f"/proc/{pid}/cmdline").read_text():
                        os.kill(pid, signal.SIGKILL)
        time.sleep(0.02)
    stdout, stderr = proc.communicate(timeout=60)
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


def test_workers_killed_as_they_start_is_exit_69_and_one_line(tmp_path: Path) -> None:
    done = _render_killing_its_cluster(tmp_path, None)
    assert_clean_failure(done, 69)
    assert done.stderr.startswith("error: cannot start a local Dask cluster of 2 workers: "
                                  "its processes died as they started"), done.stderr
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr


def test_workers_killed_mid_render_each_time_is_the_documented_line(tmp_path: Path) -> None:
    done = _render_killing_its_cluster(tmp_path, 2)
    assert_clean_failure(done, 69)
    assert re.fullmatch(r"error: frame \d+ failed: the workers rendering it died each time "
                        r"\(.*\)\n", done.stderr), done.stderr
    assert not list((tmp_path / "out").rglob("*.part"))
