"""The 100-frame torus and 100 ray-traced frames on threads here, on a 2-process
LocalCluster, and on 2 workers of a scheduler in another process: one table from one run.

    python benchmarks/cluster.py            # every frame of both scenes, best of 3
    python benchmarks/cluster.py --quick    # 20 frames, once

Input: ``scenes/perf_torus.mdl`` (rasterized) and ``scenes/perf_raytrace_anim.mdl`` (traced:
shadows, a mirror ball).
Knows: how to start each cluster (outside the timing; each is warmed by a short render, so
workers have imported Moviola) and how to time a whole render with files and the GIF, every
frame rendered (``force``).
Output: a table on stdout: seconds per render, ms per frame, and the overhead per frame of
each cluster against the local threads.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import moviola
from moviola.compiler import compile_file

HERE = Path(__file__).resolve().parent
TORUS = HERE / "scenes" / "perf_torus.mdl"
TRACED = HERE / "scenes" / "perf_raytrace_anim.mdl"


@contextlib.contextmanager
def local_cluster() -> Iterator[Any]:
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None, silence_logs=logging.CRITICAL) as cluster, \
            Client(cluster) as client:
        yield client


@contextlib.contextmanager
def scheduler_process(folder: Path) -> Iterator[Any]:
    """A ``dask scheduler`` process and a ``dask worker`` process with 2 worker processes."""
    from distributed import Client

    info = folder / "scheduler.json"
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler",
                               "--scheduler-file", str(info), "--port", "0",
                               "--no-dashboard"], **quiet)]  # type: ignore[call-overload]
    try:
        while not info.exists():
            time.sleep(0.05)
        address = json.loads(info.read_text())["address"]
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nworkers", "2",
             "--nthreads", "1", "--no-dashboard"], **quiet))  # type: ignore[call-overload]
        with Client(address) as client:
            client.wait_for_workers(2, timeout=120)
            yield client
    finally:
        for proc in procs:
            proc.terminate()
            proc.wait(timeout=60)


def best_of(runs: int, render: Callable[[Path], None], folder: Path) -> float:
    times = []
    for k in range(runs):
        started = time.perf_counter()
        render(folder / f"run{k}")
        times.append(time.perf_counter() - started)
    return min(times)


def measure(script: Path, frames: int, runs: int) -> list[tuple[str, float]]:
    """Seconds of a whole render of ``frames`` frames of ``script`` in each place."""
    program = compile_file(script)
    indices, warm = range(frames), range(2)
    rows: list[tuple[str, float]] = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)

        def on(where: Any, name: str) -> None:
            def render(out: Path, frames: range = indices) -> None:
                moviola.render_program(program, out, frames=frames, force=True,
                                       **({"workers": 2} if where is None else
                                          {"cluster": where}))
            render(folder / f"{name}-warm", warm)
            rows.append((name, best_of(runs, render, folder / name)))

        on(None, "threads here (2)")
        with local_cluster() as client:
            on(client, "LocalCluster, 2 processes")
        with scheduler_process(folder) as client:
            on(client, "scheduler process, 2 workers")
    return rows


def table(title: str, rows: list[tuple[str, float]], frames: int) -> None:
    base = rows[0][1]
    print(title)
    print(f"{'where':<30} {'s':>7} {'ms/frame':>9} {'overhead ms/frame':>18}")
    for name, seconds in rows:
        print(f"{name:<30} {seconds:>7.2f} {1000 * seconds / frames:>9.1f} "
              f"{1000 * (seconds - base) / frames:>18.1f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    frames = 20 if args.quick else 100
    runs = 1 if args.quick else 3
    table(f"perf_torus.mdl, {frames} frames of 500x500 with files and the GIF, best of {runs}",
          measure(TORUS, frames, runs), frames)
    table(f"perf_raytrace_anim.mdl, {frames} ray-traced frames of 300x300 (shadows, a mirror), "
          f"with files and the GIF, best of {runs}", measure(TRACED, frames, runs), frames)


if __name__ == "__main__":
    main()
