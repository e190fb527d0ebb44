"""Frames as they render: what a render costs after its last frame, and what it holds.

    python benchmarks/streaming.py            # 10,000 frames of 2x2; 40 frames of 2048x2048
    python benchmarks/streaming.py --quick    # 2,000 and 10

Input: two generated scripts. Knows: how to time the engine's frame loop alone against the
whole render (files, GIF), and how to read a child process's peak memory.
Output: a table on stdout: render time, time after the last frame, peak resident memory
against the size of every frame together.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile

CHILD = r"""
import json, resource, sys, time
from pathlib import Path
from moviola import engine, job
from moviola.compiler import compile_source
from moviola.settings import RenderSettings

source, out, fmt = sys.argv[1], Path(sys.argv[2]), sys.argv[3]
program = compile_source(source)
real, last = engine.frames, [0.0]

def timed(*args, **kw):
    for frame in real(*args, **kw):
        yield frame
        last[0] = time.perf_counter()

engine.frames = timed
started = time.perf_counter()
result = job.render(program, RenderSettings(output_dir=out, format=fmt, steps=20, quiet=True), {})
ended = time.perf_counter()
print(json.dumps({"render": last[0] - started, "tail": ended - last[0],
                  "rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "frames": len(result.frames)}))
"""


def run(source: str, fmt: str) -> dict[str, float]:
    with tempfile.TemporaryDirectory() as out:
        done = subprocess.run([sys.executable, "-c", CHILD, source, out, fmt],
                              capture_output=True, text=True, check=True)
    result: dict[str, float] = json.loads(done.stdout)
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    many, big = (2_000, 10) if args.quick else (10_000, 40)
    tiny = (f"screen 2 2 frames {many} basename t vary k 0 {many - 1} 0 1 "
            "move 1 0 0 k sphere 1 1 0 1")
    large = (f"screen 2048 2048 frames {big} basename b vary k 0 {big - 1} 0 1 "
             "rotate y 360 k sphere 1024 1024 0 600")
    print(f"{'case':<32} {'render s':>9} {'after last s':>13} {'peak MiB':>9} "
          f"{'all frames MiB':>15}")
    for name, source, fmt, frames, size in [
            (f"{many} frames 2x2, gif", tiny, "gif", many, 2),
            (f"{big} frames 2048x2048, frames", large, "frames", big, 2048),
            (f"{2 * big} frames 2048x2048, frames", large.replace(
                f"frames {big} ", f"frames {2 * big} "), "frames", 2 * big, 2048),
            (f"{big} frames 2048x2048, gif", large, "gif", big, 2048)]:
        got = run(source, fmt)
        every = frames * size * size * 3 / 2**20
        print(f"{name:<32} {got['render']:>9.2f} {got['tail']:>13.2f} "
              f"{got['rss_mib']:>9.0f} {every:>15.0f}")


if __name__ == "__main__":
    main()
