"""The compiler's figures: a million mixed lines, the front end against Lark alone, and a warm
still as a whole process against another checkout.

    python benchmarks/compiler.py                        # a million lines, this checkout
    python benchmarks/compiler.py --other CHECKOUT       # and the comparisons with CHECKOUT

Input: ``costs.py``'s mixed lines (transforms, solids, curves, comments, knobs); the still
``benchmarks/scenes/perf_still.mdl``; optionally another checkout of Moviola (its kernels built
in place: ``python setup.py build_ext --inplace`` there) whose parser has Lark
(``compiler/larkpath.py``), for the rows that need one.
Knows: each measurement runs in a fresh process with the checkout's ``src`` on ``PYTHONPATH``;
CPU seconds are the process's own (``time.process_time``), after one small compile that loads
the parser. A warm still is ``moviola render`` as its console script runs it, from a copy of
the package as a wheel installs it (bytecode, kernels), after an untimed first run that fills
its caches; this checkout and the other alternate, run after run, each into a new folder.
Output: tables on stdout: CPU seconds and microseconds a line; the parse alone (the front end,
and the other checkout's Lark alone and its own parser); the still's medians and their ratio.
"""

from __future__ import annotations

import argparse
import compileall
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
sys.path.insert(0, str(HERE))
from costs import script  # noqa: E402  (the benchmarks are scripts, not a package)

STILL = HERE / "scenes" / "perf_still.mdl"


def child(kind: str, lines: int) -> dict[str, float]:
    """In this process (with some checkout's ``src`` first on the path): one measurement."""
    from moviola.compiler import compile_source, parser

    compile_source(script(20))  # the parser loaded, as in a real run
    text = script(lines)
    if kind == "compile":
        run = lambda: compile_source(text)  # noqa: E731
    elif kind == "lark":  # the other checkout's Lark parser on the whole text
        run = lambda: parser._lark_from(text, "b.mdl", [], 0, False)  # type: ignore[attr-defined]  # noqa: E731
    else:
        run = lambda: parser.parse_all(text, "b.mdl")  # noqa: E731
    cpu, wall = time.process_time(), time.perf_counter()
    run()
    return {"lines": text.count("\n") + 1, "cpu": time.process_time() - cpu,
            "wall": time.perf_counter() - wall}


def measure(root: Path, kind: str, lines: int) -> dict[str, float]:
    env = {**os.environ, "PYTHONPATH": str(root / "src")}
    out = subprocess.run([sys.executable, __file__, "--child", kind, str(lines)], env=env,
                         capture_output=True, text=True, check=True)
    result: dict[str, float] = json.loads(out.stdout)
    return result


def installed(root: Path, into: Path) -> Path:
    """A copy of ``root``'s package as a wheel installs it: bytecode and kernels."""
    site = into / "site"
    shutil.copytree(root / "src" / "moviola", site / "moviola",
                    ignore=shutil.ignore_patterns("__pycache__", "*.lark-cache"))
    compileall.compile_dir(site, quiet=1)
    return site


def still(site: Path, cache: Path, work: Path) -> float:
    """Wall seconds of one ``moviola render`` of the still as a whole process."""
    env = {**os.environ, "PYTHONPATH": str(site), "XDG_CACHE_HOME": str(cache)}
    code = ("import sys; sys.argv[0] = 'moviola'\ntry:\n from moviola.process import run\n"
            "except ImportError:\n from moviola.cli import run\nrun()")
    with tempfile.TemporaryDirectory(dir=work) as out:
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", code, "render", str(STILL), "-o", out, "--quiet"],
                       env=env, check=True, stdout=subprocess.DEVNULL)
        seconds = time.perf_counter() - start
        if not any(Path(out).glob("*.png")):
            raise SystemExit(f"no picture from {site}")
    return seconds


def stills(roots: list[Path], runs: int) -> list[list[float]]:
    """Paired runs: each round runs every checkout once, in turn."""
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        sites = [installed(r, work / str(i)) for i, r in enumerate(roots)]
        caches = [work / f"xdg{i}" for i in range(len(roots))]
        for site, cache in zip(sites, caches, strict=True):
            still(site, cache, work)  # untimed: fills the caches
        times: list[list[float]] = [[] for _ in roots]
        for _ in range(runs):
            for i, (site, cache) in enumerate(zip(sites, caches, strict=True)):
                times[i].append(still(site, cache, work))
    return times


def main() -> None:
    args = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    args.add_argument("--lines", type=int, default=1_000_000)
    args.add_argument("--parse-lines", type=int, default=100_000,
                      help="lines for the parse-alone rows (default 100,000)")
    args.add_argument("--other", type=Path, help="another checkout, with Lark")
    args.add_argument("--runs", type=int, default=11, help="paired still runs (default 11)")
    args.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    opts = args.parse_args()
    if opts.child:
        print(json.dumps(child(opts.child[0], int(opts.child[1]))))
        return
    here = HERE.parent
    done = measure(here, "compile", opts.lines)
    print(f"compile_source, {done['lines']:,.0f} mixed lines: {done['cpu']:.2f} s CPU "
          f"({done['cpu'] / done['lines'] * 1e6:.2f} us a line), {done['wall']:.2f} s wall")
    if opts.other is None:
        return
    rows = [("this front end (scanner + parser)", measure(here, "parse", opts.parse_lines)),
            ("other checkout, Lark alone", measure(opts.other, "lark", opts.parse_lines)),
            ("other checkout, its parser", measure(opts.other, "parse", opts.parse_lines))]
    base = rows[0][1]["cpu"]
    print(f"\nparse alone, {opts.parse_lines:,} lines   CPU s   us/line   x this")
    for label, row in rows:
        print(f"{label:<36}{row['cpu']:6.2f}{row['cpu'] / row['lines'] * 1e6:9.2f}"
              f"{row['cpu'] / base:9.1f}")
    ours, theirs = stills([here, opts.other], opts.runs)
    print(f"\nwarm still, whole process, {opts.runs} paired runs   median s   best s")
    for label, times in (("this checkout", ours), ("other checkout", theirs)):
        print(f"{label:<44}{statistics.median(times):9.3f}{min(times):9.3f}")
    ratios = [a / b for a, b in zip(ours, theirs, strict=True)]
    print(f"this / other: median of the paired ratios {statistics.median(ratios):.3f}, "
          f"ratio of the medians {statistics.median(ours) / statistics.median(theirs):.3f}")


if __name__ == "__main__":
    main()
