"""What compiling and rendering cost as the input grows: a straight line, or not.

    python benchmarks/costs.py                 # the whole table, a few minutes
    python benchmarks/costs.py --quick         # 10k and 100k lines, 100 and 1000 frames
    python benchmarks/costs.py --frames-only

Input: generated scripts — N lines of mixed commands (transforms, solids, curves, comments,
knobs); the same commands on one single line of about 10 MB; an animation of N frames at 2x2.
Knows: nothing but the public API; each measurement runs in a fresh process, so its peak
resident memory (``ru_maxrss``) is its own.
Output: tables of size, seconds, microseconds per line (or milliseconds per frame) and peak
memory; a straight line is a constant per-item cost.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HEADER = """frames 10 basename bench
constants shiny 0.2 0.5 0.8 0.2 0.5 0.8 0.2 0.5 0.8
light key 0.5 0.75 1 255 255 255
vary k 0 9 0 1
"""
BLOCK = """push
move 250 250 0 k
rotate y 30 k
scale 1 1 1
sphere shiny 0 0 0 50
box shiny -20 20 20 40 40 40
torus 0 0 0 10 40 // a comment
line 0 0 0 100 100 100
circle 0 0 0 25
bezier 0 0 10 40 30 40 50 0
save_coord_system here
cone 0 0 0 10 20 here
# a hash comment
pop
"""


def script(lines: int, one_line: bool = False, odd: bool = False) -> str:
    """About ``lines`` lines of mixed commands (or the same commands on one line; or with a
    line every 100 the fast path leaves to Lark: a block comment, ``mesh``, a two-word
    easing)."""
    body = HEADER + BLOCK * max(1, lines // BLOCK.count("\n"))
    if odd:
        rows = body.split("\n")
        unusual = ("/* odd */ scale 1 1 1", "mesh :tri.obj", "vary k 0 9 0 1 sine inout")
        scales = [i for i, row in enumerate(rows) if row == "scale 1 1 1"]
        for n, i in enumerate(scales[::7]):  # one in 7 blocks of 14 lines
            rows[i] = unusual[n % 3]
        body = "\n".join(rows)
    if one_line:  # a line comment would end it: none there
        body = body.replace(" // a comment", "").replace("# a hash comment\n", "")
        return body.replace("\n", " ")
    return body


def _peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # kB on Linux


def measure_compile(lines: int, one_line: bool, odd: bool = False) -> dict[str, float]:
    """In this process: compile the script, its time and the peak memory of the process."""
    from moviola.compiler import compile_source

    compile_source(script(20))  # the parser loaded, as in a real run
    text = script(lines, one_line, odd)
    before = _peak_mib()
    start, cpu = time.perf_counter(), time.process_time()
    with tempfile.TemporaryDirectory() as folder:
        (Path(folder) / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
        program = compile_source(text, cwd=Path(folder))
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    return {"lines": text.count("\n") + 1, "commands": len(program.ops), "chars": len(text),
            "seconds": seconds, "cpu": cpu, "peak_mib": _peak_mib(), "text_mib": before}


def measure_frames(frames: int) -> dict[str, float]:
    """In this process: render ``frames`` frames at 2x2 to a temporary folder (PNG frames
    and the GIF): the whole render's time, and when its last frame was done (the progress
    callback's last call), so what comes after it (the animation file, the report) shows."""
    from moviola import job
    from moviola.compiler import compile_source
    from moviola.settings import RenderSettings

    program = compile_source(f"screen 2 2 frames {frames} basename f vary k 0 {frames - 1} 0 1"
                             " move 1 0 0 k box 0 2 0 1 1 1")
    done: list[float] = []
    with tempfile.TemporaryDirectory() as out:
        settings = RenderSettings(output_dir=Path(out), steps=8, workers=1)
        start, cpu = time.perf_counter(), time.process_time()
        job.render(program, settings, {}, progress=lambda i, n: done.append(time.perf_counter()))
        total, cpu = time.perf_counter() - start, time.process_time() - cpu
    return {"frames": frames, "seconds": total, "cpu": cpu, "last_frame": done[-1] - start,
            "peak_mib": _peak_mib()}


def _child(kind: str, size: int) -> dict[str, float]:
    out = subprocess.run([sys.executable, __file__, "--child", kind, str(size)],
                         capture_output=True, text=True, check=True)
    result: dict[str, float] = json.loads(out.stdout)
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--frames-only", action="store_true", help="only the frames table")
    parser.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        kind, size = args.child[0], int(args.child[1])
        result = measure_frames(size) if kind == "frames" else measure_compile(
            size, kind == "one_line", kind == "odd")
        print(json.dumps(result))
        return
    if args.frames_only:
        _frames_table(args.quick)
        return
    sizes = [10_000, 100_000] if args.quick else [10_000, 100_000, 300_000, 1_000_000]
    print(f"{'lines':>9}{'commands':>10}{'MB':>7}{'s':>8}{'cpu s':>8}{'µs/line':>9}"
          f"{'cpu µs':>8}{'peak MiB':>10}")
    for lines in sizes:
        r = _child("lines", lines)
        print(f"{r['lines']:>9}{r['commands']:>10}{r['chars'] / 1e6:>7.1f}{r['seconds']:>8.2f}"
              f"{r['cpu']:>8.2f}{r['seconds'] / r['lines'] * 1e6:>9.2f}"
              f"{r['cpu'] / r['lines'] * 1e6:>8.2f}{r['peak_mib']:>10.0f}")
    odd = _child("odd", 100_000 if args.quick else 1_000_000)
    print(f"{odd['lines']} lines, one in 100 left to Lark: {odd['seconds']:.2f} s "
          f"({odd['cpu']:.2f} s of CPU), peak {odd['peak_mib']:.0f} MiB")
    one = _child("one_line", 70_000 if args.quick else 700_000)
    print(f"one line of {one['chars'] / 1e6:.1f} MB, {one['commands']} commands: "
          f"{one['seconds']:.2f} s ({one['cpu']:.2f} s of CPU), peak {one['peak_mib']:.0f} MiB")
    print("s: wall-clock seconds of compile_source; cpu s: its process's CPU time (on a shared "
          "machine, what the work costs)")
    _frames_table(args.quick)


def _frames_table(quick: bool) -> None:
    print(f"\n{'frames':>7}{'s':>8}{'cpu s':>8}{'ms/frame':>10}{'last frame s':>14}"
          f"{'after':>8}{'peak MiB':>10}")
    for frames in ([100, 1000] if quick else [100, 1000, 3000, 10_000]):
        r = _child("frames", frames)
        print(f"{r['frames']:>7}{r['seconds']:>8.2f}{r['cpu']:>8.2f}"
              f"{r['seconds'] / r['frames'] * 1e3:>10.2f}{r['last_frame']:>14.2f}"
              f"{r['seconds'] / r['last_frame'] - 1:>8.0%}{r['peak_mib']:>10.0f}")
    print("last frame s: when the last frame was done (its files written); after: how much "
          "longer the render took than that (the animation file)")


if __name__ == "__main__":
    main()
