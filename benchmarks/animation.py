"""The torus animation as a whole process: Moviola against llvmpipe and the course's C engine.

    python benchmarks/animation.py                                  # against llvmpipe, 11 rounds
    python benchmarks/animation.py --c-engine /tmp/mdl-c-anim/mdl   # and the C engine, 3 runs

Input: ``benchmarks/scenes/perf_torus.mdl`` (100 frames of a 20,000-triangle torus, 500x500);
optionally the course's C engine completed for animation (built outside this repository:
benchmarks/README.md, "The anchors").
Knows: how each case is timed, by the wall clock: (a) ``moviola
render`` as a whole process, the console script of this environment as the README installs
it (PNG frames and the GIF; the environment as a newcomer's: ``PYTHONDONTWRITEBYTECODE``
dropped, so the bytecode an untimed first run wrote is used); (b) llvmpipe's render only, in
a process of its own each round (so that no process holds a GL context while Moviola runs):
the same triangles uploaded once, untimed, then per frame the model matrix, the draw with a
depth test and per-vertex lighting, and the read-back (``gl_reference.py``); (c) the
C engine as a whole process, its ``convert`` processes included (a frame's PNG each, then
the GIF, which it leaves running when it exits: this process adopts and waits for them).
(d) where Moviola's time goes: ``moviola render --frame 0``, the same process making one
frame (start-up, compile, the checks, a frame, exit), whose difference from (a) is what the
other 99 frames, their files and the GIF cost. (a), (b) and (d) run once a round, the order
turned each round, and the ratio is taken in each round: the machine may be shared, and a
round sees the same load.
Output: a table on stdout: median, lowest and highest seconds of each, and the ratios
against each anchor with the spread of the paired ones.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SCENE = HERE / "scenes" / "perf_torus.mdl"
_PR_SET_CHILD_SUBREAPER = 36


def newcomer_env() -> dict[str, str]:
    """This environment as a newcomer's would be: Python writes and reads bytecode."""
    return {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def moviola_command() -> list[str]:
    """The ``moviola`` console script beside this interpreter (the README's install)."""
    script = Path(sys.executable).with_name("moviola")
    if not script.is_file():
        raise SystemExit(f"{script}: no moviola command (pip install -e '.[bench]' first)")
    return [str(script)]


def moviola_run(scene: Path, *extra: str) -> float:
    """Wall seconds of one ``moviola render`` of ``scene`` into a new folder (checked: the
    100 frames and the GIF; with ``extra`` flags, a frame at least)."""
    with tempfile.TemporaryDirectory(prefix="moviola-anim-") as out:
        started = time.perf_counter()
        subprocess.run([*moviola_command(), "render", str(scene), "-o", out, "--quiet", *extra],
                       env=newcomer_env(), check=True)
        seconds = time.perf_counter() - started
        frames = list(Path(out).rglob("*.png"))
        if not frames or not extra and (len(frames) != 100 or not list(Path(out).glob("*.gif"))):
            raise SystemExit(f"moviola wrote {len(frames)} frames and no GIF")
        return seconds


def gl_child(scene: Path) -> None:
    """In a process of its own: llvmpipe's render of ``scene``'s 100 frames, untimed once (the
    context, the uploads), then timed; prints the seconds and the renderer as JSON."""
    sys.path.insert(0, str(HERE))
    from run import gl_time

    from moviola.compiler import compile_source

    program = compile_source(scene.read_text(), str(scene))
    frames = range(program.frames)
    gl_time(program, 100, frames[:2])
    ms, name = gl_time(program, 100, frames)
    print(json.dumps({"seconds": ms * len(frames) / 1000, "renderer": name}))


def gl_run(scene: Path) -> tuple[float, str]:
    """llvmpipe's render-only seconds of ``scene`` from a new process (as Moviola's are: no
    process of the benchmark holds a GL context while the other side runs), and the renderer."""
    out = subprocess.run([sys.executable, __file__, "--gl-child", str(scene)], check=True,
                         capture_output=True, text=True).stdout
    got = json.loads(out.splitlines()[-1])
    return float(got["seconds"]), str(got["renderer"])


def c_engine_run(engine: Path, scene: Path) -> float:
    """Wall seconds of the C engine making the animation, until its last ``convert`` ends."""
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(_PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0)  # orphaned converts come to us
    with tempfile.TemporaryDirectory(prefix="moviola-c-anim-") as work:
        shutil.copy(scene, Path(work, "scene.mdl"))
        Path(work, "anim").mkdir()
        env = {**os.environ, "PATH": os.pathsep.join(["/usr/bin", os.environ.get("PATH", "")])}
        started = time.perf_counter()
        subprocess.run([str(engine), "scene.mdl"], cwd=work, env=env, check=True,
                       stdout=subprocess.DEVNULL)
        while True:  # the GIF's convert, left running by the engine
            try:
                os.wait()
            except ChildProcessError:
                break
        seconds = time.perf_counter() - started
        gifs = list(Path(work).glob("*.gif"))
        if len(list(Path(work, "anim").glob("*.png"))) != 100 or not gifs:
            raise SystemExit("the C engine wrote no animation")
        return seconds


def spread(values: list[float]) -> str:
    return (f"{statistics.median(values):8.3f}{min(values):8.3f}{max(values):8.3f}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--pairs", type=int, default=11, help="rounds (Moviola, llvmpipe)")
    parser.add_argument("--c-engine", type=Path, help="the C engine completed for animation")
    parser.add_argument("--c-runs", type=int, default=3)
    parser.add_argument("--gl-child", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.gl_child:
        gl_child(args.gl_child)
        return 0
    moviola_run(SCENE)  # untimed: bytecode written, files in the page cache
    renderer = gl_run(SCENE)[1]
    cases = {"ours": lambda: moviola_run(SCENE), "gl": lambda: gl_run(SCENE)[0],
             "one": lambda: moviola_run(SCENE, "--frame", "0")}
    times: dict[str, list[float]] = {name: [] for name in cases}
    for i in range(args.pairs):
        names = list(cases)
        for name in names[i % 3:] + names[:i % 3]:  # the order turned each round
            times[name].append(cases[name]())
        print(f"round {i + 1}/{args.pairs}", file=sys.stderr)
    ours, gl, one = times["ours"], times["gl"], times["one"]
    c = [c_engine_run(args.c_engine.resolve(), SCENE) for _ in range(args.c_runs)
         ] if args.c_engine else []
    ratios = [m / g for m, g in zip(ours, gl, strict=True)]
    print(f"perf_torus.mdl: 100 frames, 20,000 triangles, 500x500; {os.cpu_count()} cores")
    print(f"{'seconds':<44}{'median':>8}{'low':>8}{'high':>8}")
    print(f"{'moviola render, whole process (PNGs + GIF)':<44}{spread(ours)}")
    print(f"{'llvmpipe, render + read-back only':<44}{spread(gl)}")
    print(f"{'moviola render --frame 0 (fixed costs)':<44}{spread(one)}")
    rest = [m - o for m, o in zip(ours, one, strict=True)]
    print(f"{'  the 99 other frames: the two rows above':<44}{spread(rest)}")
    if c:
        print(f"{'C engine, whole process (PNGs + GIF)':<44}{spread(c)}")
    print(f"moviola / llvmpipe, paired: median {statistics.median(ratios):.2f}x "
          f"(low {min(ratios):.2f}, high {max(ratios):.2f}; {len(ratios)} rounds; goal <= 1.0)")
    if c:
        print(f"moviola / C engine, medians: {statistics.median(ours) / statistics.median(c):.3f}x")
    print(f"llvmpipe: {renderer}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
