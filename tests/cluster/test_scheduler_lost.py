"""The scheduler (a ``dask scheduler`` process, with ``dask worker`` processes) stopped in the
middle of a ``moviola render --cluster``: a clear error, only complete files; a rerun
finishes the rest and renders nothing that was written."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from cluster.scenes import SLOW, files_of, stamps
from moviola import cli
from moviola.output import keys
from reliability.subprocesses import assert_clean_failure, cli_env, moviola_command, run_cli


def _dask(*args: str | Path) -> subprocess.Popen[bytes]:
    return subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_" + str(args[0]),
                             *map(str, args[1:])], env=cli_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


@pytest.fixture
def scheduler(tmp_path: Path) -> Iterator[tuple[str, subprocess.Popen[bytes]]]:
    """A scheduler in its own process and two single-threaded worker processes."""
    info = tmp_path / "scheduler.json"
    procs = [_dask("scheduler", "--scheduler-file", info, "--port", "0", "--no-dashboard")]
    try:
        deadline = time.monotonic() + 60
        while not info.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        address = json.loads(info.read_text())["address"]
        procs.append(_dask("worker", address, "--nworkers", "2", "--nthreads", "1",
                           "--no-dashboard"))
        yield address, procs[0]
    finally:
        for proc in procs:
            if proc.poll() is None:
                proc.kill()
            proc.wait(timeout=30)


def test_the_scheduler_going_away_stops_cleanly_and_a_rerun_finishes(
        tmp_path: Path, scheduler: tuple[str, subprocess.Popen[bytes]]) -> None:
    address, scheduler_proc = scheduler
    script = tmp_path / "slow.mdl"
    script.write_text(SLOW)
    out = tmp_path / "out"
    render = subprocess.Popen(moviola_command("render", script, "-o", out, "--cluster", address),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env=cli_env())
    deadline = time.monotonic() + 120
    while (time.monotonic() < deadline and render.poll() is None
           and len(list(out.glob("anim/*.png"))) < 3):
        time.sleep(0.01)
    os.kill(scheduler_proc.pid, signal.SIGKILL)
    _, stderr = render.communicate(timeout=120)
    ended = subprocess.CompletedProcess(render.args, render.returncode, "", stderr)
    assert_clean_failure(ended, cli.EXIT_UNAVAILABLE)
    assert f"lost the Dask scheduler at {address}" in stderr, stderr
    assert not list(out.rglob("*.part")) and not (out / "slow.gif").exists()
    written = stamps(out)
    assert 3 <= len(written) < 24
    for name in written:  # each one whole, with its key
        assert keys.stored_key(out / "anim" / name, (240, 240)) is not None

    rerun = run_cli("render", script, "-o", out, "--workers", "2", timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert f"kept {len(written)} frames already current" in rerun.stderr
    after = stamps(out)
    assert {name: after[name] for name in written} == written
    assert run_cli("render", script, "-o", tmp_path / "ref", "--quiet", timeout=300).returncode == 0
    assert files_of(out) == files_of(tmp_path / "ref")


def test_a_scheduler_that_cannot_be_reached_is_one_error_line(tmp_path: Path) -> None:
    script = tmp_path / "slow.mdl"
    script.write_text(SLOW)
    out = run_cli("render", script, "-o", tmp_path / "out", "--cluster", "tcp://127.0.0.1:9")
    assert_clean_failure(out, cli.EXIT_UNAVAILABLE)
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in out.stderr
    assert not (tmp_path / "out").exists()


def test_an_address_dask_cannot_read_is_one_error_line(tmp_path: Path) -> None:
    script = tmp_path / "slow.mdl"
    script.write_text(SLOW)
    out = run_cli("render", script, "-o", tmp_path / "out", "--cluster", "nonsense://x")
    assert_clean_failure(out, cli.EXIT_UNAVAILABLE)
    assert "cannot reach the Dask scheduler at nonsense://x: unknown address scheme" in out.stderr
    assert not (tmp_path / "out").exists()
