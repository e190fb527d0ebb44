"""A worker process killed by its pid mid-render: every frame is still there, same bytes."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path
from typing import Any

import moviola
from cluster.scenes import SLOW, files_of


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
