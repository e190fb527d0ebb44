"""A class gallery: ``moviola gallery`` against a shell loop of ``moviola render``, and its rerun.

    python benchmarks/gallery.py                      # the repository's scripts, 2 workers
    python benchmarks/gallery.py --folders ~/class --workers 4

Input: folders of MDL scripts (default: the course corpus and the examples of this
repository), how many at once.
Knows: what a teacher would otherwise run, one ``moviola render --skip-unknown --quiet`` process
per script, as many at once as the gallery's workers (the pictures only: no site); the gallery
made from nothing (its warm worker processes make card after card); the same gallery again
with nothing changed (every card kept: each script compiled and its key compared, nothing
rendered). Wall seconds of one run each, in that order, on this machine as it is.
Output: a table on stdout: seconds and the ratio of each to the shell loop.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = [ROOT / "tests" / "compiler" / "course_corpus", ROOT / "examples"]


def _loop(scripts: list[Path], workers: int, out: Path) -> float:
    def one(k: int) -> None:
        folder = out / str(k)
        folder.mkdir(parents=True)
        subprocess.run([sys.executable, "-m", "moviola", "render", str(scripts[k]), "-o",
                        str(folder), "--skip-unknown", "--quiet"], cwd=scripts[k].parent,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)

    started = time.perf_counter()
    with ThreadPoolExecutor(workers) as pool:
        list(pool.map(one, range(len(scripts))))
    return time.perf_counter() - started


def _gallery(folders: list[Path], workers: int, site: Path) -> float:
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "moviola", "gallery", *map(str, folders), "-o",
                    str(site), "--workers", str(workers), "--quiet"], check=True)
    return time.perf_counter() - started


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--folders", type=Path, nargs="+", default=DEFAULT)
    parser.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    args = parser.parse_args()
    scripts = sorted(p for f in args.folders for p in f.rglob("*.mdl"))
    with tempfile.TemporaryDirectory() as scratch:
        loop = _loop(scripts, args.workers, Path(scratch) / "loop")
        made = _gallery(args.folders, args.workers, Path(scratch) / "site")
        again = _gallery(args.folders, args.workers, Path(scratch) / "site")
    print(f"{len(scripts)} scripts, {args.workers} at once")
    print(f"{'':34}{'seconds':>9}{'/ loop':>9}")
    for label, seconds in [("moviola render, one per script", loop),
                           ("moviola gallery, from nothing", made),
                           ("moviola gallery, nothing changed", again)]:
        print(f"{label:34}{seconds:9.2f}{seconds / loop:9.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
