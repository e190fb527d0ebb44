"""The compiler's figures: a million mixed lines, the front end against Lark alone, and a warm
still as a whole process against another checkout.

    python benchmarks/compiler.py                        # a million lines, this checkout
    python benchmarks/compiler.py --other CHECKOUT [--other CHECKOUT2]   # and comparisons

Input: ``costs.py``'s mixed lines (transforms, solids, curves, comments, knobs); the still
``benchmarks/scenes/perf_still.mdl``; optionally another checkout of Moviola (its kernels built
in place: ``python setup.py build_ext --inplace`` there) whose parser has Lark
(``compiler/larkpath.py``), for the rows that need one.
Knows: each measurement runs in a fresh process with the checkout's ``src`` on ``PYTHONPATH``;
CPU seconds are the process's own (``time.process_time``), after one small compile that loads
the parser. A warm still is ``moviola render`` as its console script runs it, from a copy of
the package as a wheel installs it (bytecode, kernels), after an untimed first run that fills
its caches; this checkout and the other alternate, run after run, each into a new folder.
Output: tables on stdout: CPU seconds and microseconds a line of each checkout; the parse alone
(the front end, and a checkout's Lark alone and its own parser where it has Lark); the still's
median and best of each, and the median of this checkout's time over its in each round.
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
from collections.abc import Callable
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
    runs: dict[str, Callable[[], object]] = {
        "compile": lambda: compile_source(text),
        # another checkout's Lark parser on the whole text
        "lark": lambda: parser._lark_from(text, "b.mdl", [], 0, False),  # type: ignore[attr-defined]
        "parse": lambda: parser.parse_all(text, "b.mdl")}
    run = runs[kind]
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
    args.add_argument("--other", type=Path, action="append", default=[],
                      help="another checkout (may be given more than once)")
    args.add_argument("--runs", type=int, default=11, help="paired still runs (default 11)")
    args.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    opts = args.parse_args()
    if opts.child:
        print(json.dumps(child(opts.child[0], int(opts.child[1]))))
        return
    roots = [HERE.parent, *opts.other]
    names = ["this checkout", *(str(o) for o in opts.other)]
    print(f"compile_source, {opts.lines:,} mixed lines   CPU s   us/line   wall s")
    for name, root in zip(names, roots, strict=True):
        done = measure(root, "compile", opts.lines)
        print(f"{name:<38}{done['cpu']:6.2f}{done['cpu'] / done['lines'] * 1e6:9.2f}"
              f"{done['wall']:9.2f}")
    if not opts.other:
        return
    rows = [(f"{names[0]}: scanner + parser", measure(roots[0], "parse", opts.parse_lines))]
    for name, root in zip(names[1:], roots[1:], strict=True):
        if (root / "src" / "moviola" / "compiler" / "larkpath.py").exists():
            rows += [(f"{name}: Lark alone", measure(root, "lark", opts.parse_lines)),
                     (f"{name}: its parser", measure(root, "parse", opts.parse_lines))]
    base = rows[0][1]["cpu"]
    print(f"\nparse alone, {opts.parse_lines:,} lines          CPU s   us/line   x this")
    for label, row in rows:
        print(f"{label:<38}{row['cpu']:6.2f}{row['cpu'] / row['lines'] * 1e6:9.2f}"
              f"{row['cpu'] / base:9.1f}")
    times = stills(roots, opts.runs)
    print(f"\nwarm still, whole process, {opts.runs} rounds   median s   best s   "
          "median of this/it")
    for name, runs in zip(names, times, strict=True):
        ratios = [a / b for a, b in zip(times[0], runs, strict=True)]
        print(f"{name:<40}{statistics.median(runs):9.3f}{min(runs):9.3f}"
              f"{statistics.median(ratios):12.3f}")


if __name__ == "__main__":
    main()
