"""A still as a whole process: Moviola against the course's C engine, in one run.

    python benchmarks/startup.py --c-engine /tmp/mdl-c/mdl            # 7 rounds
    python benchmarks/startup.py --c-engine /tmp/mdl-c/mdl --runs 15 --cold-runs 3

Input: the C engine's binary (built in a temporary folder from its public sources, never
committed: see benchmarks/README.md), invoked as ``ENGINE script.mdl`` in a temporary working
folder; a still scene (default benchmarks/scenes/perf_still.mdl).
Knows: how to time whole processes, alternating the cases round after round (the machine is
shared and its speed drifts): (a) ``moviola render`` with warm caches: a byte-compiled copy of
the package (as pip installs it, its compiled kernels with it) and the parser cache an
untimed first run built; (b) the C engine on the same scene, its ``save`` pointed at a bare
``.ppm`` name in its working folder (its lexer takes no ``/``); (c) the first ``moviola
render`` after a fresh install: a new byte-compiled copy and no parser cache (neither
beside the package nor in the user's cache folder); (a) again from the package where this
interpreter finds it, with the environment as it is (an editable checkout). Also the floors:
the interpreter alone and the imports of numpy and lark, each as a whole process.
Output: a table on stdout: best and median seconds of each, and the ratios Moviola / C.
Nothing is downloaded; every file it writes is in a temporary folder.
"""

from __future__ import annotations

import argparse
import compileall
import importlib.util
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEFAULT_SCENE = HERE / "scenes" / "perf_still.mdl"


@dataclass
class Case:
    """One timed whole process: ``prepare`` makes its command, environment and folder (untimed)."""

    label: str
    prepare: Callable[[Path], tuple[list[str], dict[str, str], Path]]
    check: Callable[[Path], bool] = lambda _: True
    cold: bool = False  # a first run after install: only in the first ``--cold-runs`` rounds
    times: list[float] = field(default_factory=list)


def time_process(cmd: list[str], env: dict[str, str], cwd: Path) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, env=env, cwd=cwd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def moviola_cmd(script: Path, out: Path) -> list[str]:
    """``moviola render`` through the console script the install made, as a user runs it."""
    script_bin = Path(sys.executable).parent / "moviola"
    head = [str(script_bin)] if script_bin.exists() else [sys.executable, "-m", "moviola"]
    return [*head, "render", str(script), "-o", str(out), "--quiet"]


def c_scene(source: str) -> str:
    """The scene in the C engine's dialect: the same commands, ``save`` to a bare .ppm name."""
    text, n = re.subn(r"(?m)^save\s+\S+", "save still.ppm", source)
    return text if n else text + "\nsave still.ppm\n"


def package_root() -> Path:
    """The folder holding the ``moviola`` package that this interpreter imports."""
    spec = importlib.util.find_spec("moviola")
    assert spec is not None and spec.origin is not None, "moviola is not importable"
    return Path(spec.origin).resolve().parent.parent


def fresh_install(into: Path) -> Path:
    """A copy of the package with bytecode and nothing else (pip's wheel install): no parser
    cache beside it. Returns the folder to put on PYTHONPATH."""
    site = into / "site"
    shutil.copytree(package_root() / "moviola", site / "moviola",
                    ignore=shutil.ignore_patterns("__pycache__", "*.lark-cache"))
    compileall.compile_dir(site, quiet=1)
    return site


def build_cases(scene: Path, engine: Path, work: Path, base: dict[str, str]) -> list[Case]:
    installed = fresh_install(work / "warm")  # one install for every warm run
    c_dir = work / "c"
    c_dir.mkdir()
    (c_dir / "scene.mdl").write_text(c_scene(scene.read_text()))

    def warm(d: Path) -> tuple[list[str], dict[str, str], Path]:
        env = {**base, "XDG_CACHE_HOME": str(work / "xdg-warm"), "PYTHONPATH": str(installed)}
        return moviola_cmd(scene, d), env, d

    def tree(d: Path) -> tuple[list[str], dict[str, str], Path]:
        # The package where this interpreter finds it, with the environment as it is (here
        # PYTHONDONTWRITEBYTECODE=1 leaves an editable checkout without bytecode).
        return moviola_cmd(scene, d), base, d

    def course_c(_: Path) -> tuple[list[str], dict[str, str], Path]:
        (c_dir / "still.ppm").unlink(missing_ok=True)
        return [str(engine), "scene.mdl"], base, c_dir

    def cold(d: Path) -> tuple[list[str], dict[str, str], Path]:
        site = fresh_install(d)
        env = {**base, "XDG_CACHE_HOME": str(d / "xdg"), "PYTHONPATH": str(site)}
        return moviola_cmd(scene, d), env, d

    def python(code: str) -> Callable[[Path], tuple[list[str], dict[str, str], Path]]:
        return lambda d: ([sys.executable, "-c", code], base, d)

    def png(d: Path) -> bool:
        return any(d.glob("*.png"))

    return [Case("moviola, warm caches", warm, png),
            Case("course C engine (-O2)", course_c,
                 lambda _: (c_dir / "still.ppm").is_file()
                 and (c_dir / "still.ppm").stat().st_size > 0),
            Case("moviola, first after install", cold, png, cold=True),
            Case("moviola, warm, source tree", tree, png),
            Case("python -c pass", python("pass")),
            Case("python -c 'import numpy'", python("import numpy")),
            Case("python -c 'import lark'", python("import lark"))]


def run_rounds(cases: list[Case], runs: int, cold_runs: int, work: Path) -> None:
    """Round after round, each case once per round (the cold one in the first ``cold_runs``)."""
    for i in range(runs):
        for case in cases:
            if case.cold and i >= cold_runs:
                continue
            with tempfile.TemporaryDirectory(dir=work) as d:
                cmd, env, cwd = case.prepare(Path(d))
                case.times.append(time_process(cmd, env, cwd))
                if not case.check(Path(d)):
                    raise SystemExit(f"{case.label}: no picture written by {cmd}")
        print(f"round {i + 1}/{runs}", file=sys.stderr)


def table(cases: list[Case]) -> str:
    c_best = min(cases[1].times)
    c_median = statistics.median(cases[1].times)
    lines = [f"{'whole process':<32}{'runs':>5}{'best s':>9}{'median s':>10}"
             f"{'best/C':>8}{'median/C':>10}", "-" * 74]
    for case in cases:
        best, median = min(case.times), statistics.median(case.times)
        lines.append(f"{case.label:<32}{len(case.times):>5}{best:>9.3f}{median:>10.3f}"
                     f"{best / c_best:>8.1f}{median / c_median:>10.1f}")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--c-engine", type=Path, required=True,
                        help="the course engine's binary, run as ENGINE script.mdl")
    parser.add_argument("--scene", type=Path, default=DEFAULT_SCENE)
    parser.add_argument("--runs", type=int, default=7, help="rounds (default 7)")
    parser.add_argument("--cold-runs", type=int, default=3,
                        help="rounds that include the first-after-install case (default 3)")
    args = parser.parse_args()
    engine = args.c_engine.resolve()
    if not os.access(engine, os.X_OK) or not engine.is_file():
        parser.error(f"{args.c_engine}: not an executable file (see benchmarks/README.md)")
    base = dict(os.environ)
    with tempfile.TemporaryDirectory(prefix="moviola-startup-") as tmp:
        work = Path(tmp)
        cases = build_cases(args.scene.resolve(), engine, work, base)
        for case in cases[:2] + cases[3:4]:  # untimed: fill the caches, page in the C
            with tempfile.TemporaryDirectory(dir=work) as d:
                cmd, env, cwd = case.prepare(Path(d))
                time_process(cmd, env, cwd)
        run_rounds(cases, args.runs, min(args.cold_runs, args.runs), work)
    print(table(cases))
    print(f"scene {args.scene.name}; C engine {engine}; Python {sys.version.split()[0]}; "
          f"best/C, median/C: against the C engine's best, median")


if __name__ == "__main__":
    main()
