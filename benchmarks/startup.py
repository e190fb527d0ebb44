"""A still as a whole process: Moviola against the course's C engine, in one run.

    python benchmarks/startup.py --c-engine /tmp/mdl-c/mdl --c-convert /tmp/mdl-c-convert/mdl
    python benchmarks/startup.py --c-engine /tmp/mdl-c/mdl --runs 15 --cold-runs 5
    python benchmarks/startup.py --c-engine /tmp/mdl-c/mdl --runs 3 --instructions  # valgrind

Input: the C engine's binaries (built in temporary folders from its public sources, never
committed: see benchmarks/README.md), each invoked as ``ENGINE script.mdl`` in a temporary
working folder: ``--c-engine`` with the one-line ``save_ppm`` patch, ``--c-convert`` (optional)
as handed out, its ``save`` piping the picture to ImageMagick's ``convert`` for a PNG; a still
scene (default benchmarks/scenes/perf_still.mdl).
Knows: how to time whole processes, alternating the cases round after round (the machine is
shared and its speed drifts): (a) ``moviola render`` with warm caches: a copy of the package as
pip installs a wheel (bytecode, compiled kernels, the parser built at install), after an
untimed first run; (b) the C engine on the same scene, its ``save`` pointed at a bare
``.ppm`` name in its working folder (its lexer takes no ``/``); (b') the engine as handed out,
``save`` to a bare ``.png`` through ``convert`` (``/usr/bin`` first on its ``PATH``, so that
ImageMagick itself runs, not a wrapper); (c) the first ``moviola render`` after a fresh
install: a new byte-compiled copy with the parser ``setup.py`` builds into a wheel, and no
other cache (none in the user's cache folder); (c') the same without the built parser, as
before the parser was built at install (the first render builds it); (a) again from the
package where this interpreter finds it, with the environment as it is (an editable
checkout). Moviola runs as its console script does
(``moviola.process.run``). Also the floors: the interpreter alone and the imports of numpy and
lark, each as a whole process.
Output: a table on stdout: best and median wall seconds of each, their ratios to the C
engine's, and the best CPU seconds (user + system, all threads) with its ratio; then the two
ratios the project's issue sets targets for, against each C row. Nothing is downloaded; every
file it writes is in a temporary folder.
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
PNG = b"\x89PNG\r\n\x1a\n"
DEFAULT_SCENE = HERE / "scenes" / "perf_still.mdl"


@dataclass
class Case:
    """One timed whole process: ``prepare`` makes its command, environment and folder (untimed)."""

    label: str
    prepare: Callable[[Path], tuple[list[str], dict[str, str], Path]]
    check: Callable[[Path], bool] = lambda _: True
    cold: bool = False  # a first run after install: only in the first ``--cold-runs`` rounds
    times: list[float] = field(default_factory=list)
    cpu: list[float] = field(default_factory=list)


def time_process(cmd: list[str], env: dict[str, str], cwd: Path) -> tuple[float, float]:
    """(wall seconds, CPU seconds: user + system of the process and its children)."""
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, cwd=cwd, stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{cmd} failed with status {status}")
    return wall, usage.ru_utime + usage.ru_stime


def moviola_cmd(script: Path, out: Path) -> list[str]:
    """``moviola render`` as the console script an install makes runs it (``process.run``)."""
    head = [sys.executable, "-c", "import sys; from moviola.process import run; "
            "sys.argv[0] = 'moviola'; run()"]
    return [*head, "render", str(script), "-o", str(out), "--quiet"]


def c_scene(source: str, name: str) -> str:
    """The scene in the C engine's dialect: the same commands, ``save`` to a bare ``name``."""
    text, n = re.subn(r"(?m)^save\s+\S+", f"save {name}", source)
    return text if n else text + f"\nsave {name}\n"


def package_root() -> Path:
    """The folder holding the ``moviola`` package that this interpreter imports."""
    spec = importlib.util.find_spec("moviola")
    assert spec is not None and spec.origin is not None, "moviola is not importable"
    return Path(spec.origin).resolve().parent.parent


def fresh_install(into: Path, parser: bool = True) -> Path:
    """A copy of the package as pip installs a wheel: bytecode, the compiled kernels, and (if
    ``parser``) the MDL parser that ``setup.py`` builds into it; no other cache. Returns the
    folder to put on PYTHONPATH."""
    site = into / "site"
    shutil.copytree(package_root() / "moviola", site / "moviola",
                    ignore=shutil.ignore_patterns("__pycache__", "*.lark-cache"))
    if parser:  # as setup.py's build_py does
        folder = site / "moviola" / "compiler" / "__pycache__"
        code = ("import sys; from pathlib import Path; from moviola.compiler import grammar; "
                "grammar.cached_parser(grammar.grammar_text(), [Path(sys.argv[1])])")
        subprocess.run([sys.executable, "-c", code, str(folder)], check=True,
                       env={**os.environ, "PYTHONPATH": str(site)})
    compileall.compile_dir(site, quiet=1)
    return site


def c_case(label: str, engine: Path, folder: Path, source: str, picture: str,
           base: dict[str, str], magic: bytes) -> Case:
    """The C engine in ``folder`` on the scene saved to ``picture``; checked by its first bytes."""
    folder.mkdir()
    (folder / "scene.mdl").write_text(c_scene(source, picture))
    env = {**base, "PATH": os.pathsep.join(["/usr/bin", base.get("PATH", "")])}

    def prepare(_: Path) -> tuple[list[str], dict[str, str], Path]:
        (folder / picture).unlink(missing_ok=True)
        return [str(engine), "scene.mdl"], env, folder

    def check(_: Path) -> bool:
        out = folder / picture
        return out.is_file() and out.read_bytes()[:len(magic)] == magic

    return Case(label, prepare, check)


def build_cases(scene: Path, engine: Path, convert_engine: Path | None, work: Path,
                base: dict[str, str]) -> list[Case]:
    """The rows, in order; the first C row is the reference of every ratio."""
    installed = fresh_install(work / "warm")  # one install for every warm run
    source = scene.read_text()

    def warm(d: Path) -> tuple[list[str], dict[str, str], Path]:
        env = {**base, "XDG_CACHE_HOME": str(work / "xdg-warm"), "PYTHONPATH": str(installed)}
        return moviola_cmd(scene, d), env, d

    def tree(d: Path) -> tuple[list[str], dict[str, str], Path]:
        # The package where this interpreter finds it, with the environment as it is (here
        # PYTHONDONTWRITEBYTECODE=1 leaves an editable checkout without bytecode).
        return moviola_cmd(scene, d), base, d

    def cold(parser: bool) -> Callable[[Path], tuple[list[str], dict[str, str], Path]]:
        def prepare(d: Path) -> tuple[list[str], dict[str, str], Path]:
            site = fresh_install(d, parser)
            env = {**base, "XDG_CACHE_HOME": str(d / "xdg"), "PYTHONPATH": str(site)}
            return moviola_cmd(scene, d), env, d
        return prepare

    def python(code: str) -> Callable[[Path], tuple[list[str], dict[str, str], Path]]:
        return lambda d: ([sys.executable, "-c", code], base, d)

    def png(d: Path) -> bool:
        return any(p.read_bytes()[:8] == PNG for p in d.glob("*.png"))

    cases = [Case("moviola, warm caches", warm, png),
             c_case("C engine, save_ppm (-O2)", engine, work / "c", source, "still.ppm", base,
                    b"P3")]
    if convert_engine is not None:
        cases.append(c_case("C engine + convert to PNG", convert_engine, work / "c-convert",
                            source, "still.png", base, PNG))
    return [*cases,
            Case("moviola, first after install", cold(True), png, cold=True),
            Case("moviola, first, parser not built", cold(False), png, cold=True),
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
                wall, cpu = time_process(cmd, env, cwd)
                case.times.append(wall)
                case.cpu.append(cpu)
                if not case.check(Path(d)):
                    raise SystemExit(f"{case.label}: no picture written by {cmd}")
        print(f"round {i + 1}/{runs}", file=sys.stderr)


def table(cases: list[Case]) -> str:
    c = cases[1]
    c_best, c_median, c_cpu = min(c.times), statistics.median(c.times), min(c.cpu)
    lines = [f"{'whole process':<32}{'runs':>5}{'best s':>9}{'median s':>10}"
             f"{'best/C':>8}{'median/C':>10}{'cpu s':>8}{'cpu/C':>7}", "-" * 89]
    for case in cases:
        best, median, cpu = min(case.times), statistics.median(case.times), min(case.cpu)
        lines.append(f"{case.label:<32}{len(case.times):>5}{best:>9.3f}{median:>10.3f}"
                     f"{best / c_best:>8.1f}{median / c_median:>10.1f}{cpu:>8.3f}"
                     f"{cpu / c_cpu:>7.1f}")
    return "\n".join(lines)


def targets(cases: list[Case]) -> str:
    """The issue's two ratios (targets 2x and 10x), best against best and median against
    median, against each C row."""
    by = {case.label: case for case in cases}
    out = []
    for c in (case for case in cases if case.label.startswith("C engine")):
        for label, goal in (("moviola, warm caches", 2), ("moviola, first after install", 10)):
            m = by[label]
            best = min(m.times) / min(c.times)
            median = statistics.median(m.times) / statistics.median(c.times)
            out.append(f"{label + ' / ' + c.label:<60} best {best:5.1f}x  median "
                       f"{median:5.1f}x  (target {goal}x)")
    return "\n".join(out)


def instructions(case: Case, work: Path) -> int:
    """Machine instructions the case executes, its child processes included (``convert``),
    counted by valgrind's callgrind: the same number every run, where the wall time of this
    shared machine moves by a third from one minute to the next."""
    with tempfile.TemporaryDirectory(dir=work) as d:
        cmd, env, cwd = case.prepare(Path(d))
        counts = Path(d) / "counts"
        counts.mkdir()
        subprocess.run(["valgrind", "--tool=callgrind", "--trace-children=yes",
                        f"--callgrind-out-file={counts}/cg.%p", *cmd], env=env, cwd=cwd,
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        total = 0
        for out in counts.iterdir():
            for line in out.read_text(errors="replace").splitlines():
                if line.startswith(("summary:", "totals:")):
                    total += int(line.split()[1])
                    break
        return total


def instruction_table(cases: list[Case], work: Path) -> str:
    """Instructions of Moviola's warm still against each C row, and their ratio."""
    rows = [c for c in cases if c.label == "moviola, warm caches" or c.label.startswith("C ")]
    counts = {c.label: instructions(c, work) for c in rows}
    mine = counts["moviola, warm caches"]
    return "\n".join(f"{label:<32}{n / 1e6:>10.1f} M instructions   moviola / this "
                     f"{mine / n:4.2f}x" for label, n in counts.items())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--c-engine", type=Path, required=True,
                        help="the course engine's binary with save_ppm, run as ENGINE script.mdl")
    parser.add_argument("--c-convert", type=Path,
                        help="the engine as handed out: save pipes to ImageMagick's convert")
    parser.add_argument("--scene", type=Path, default=DEFAULT_SCENE)
    parser.add_argument("--runs", type=int, default=7, help="rounds (default 7)")
    parser.add_argument("--cold-runs", type=int, default=3,
                        help="rounds that include the first-after-install case (default 3)")
    parser.add_argument("--instructions", action="store_true",
                        help="also count each engine's instructions with valgrind (callgrind)")
    args = parser.parse_args()
    engines = [args.c_engine.resolve()]
    if args.c_convert is not None:
        engines.append(args.c_convert.resolve())
    for engine in engines:
        if not os.access(engine, os.X_OK) or not engine.is_file():
            parser.error(f"{engine}: not an executable file (see benchmarks/README.md)")
    base = dict(os.environ)
    with tempfile.TemporaryDirectory(prefix="moviola-startup-") as tmp:
        work = Path(tmp)
        convert = engines[1] if len(engines) > 1 else None
        cases = build_cases(args.scene.resolve(), engines[0], convert, work, base)
        for case in cases:  # untimed: fill the caches, page everything in
            if not case.cold:
                with tempfile.TemporaryDirectory(dir=work) as d:
                    cmd, env, cwd = case.prepare(Path(d))
                    time_process(cmd, env, cwd)
        run_rounds(cases, args.runs, min(args.cold_runs, args.runs), work)
        counted = instruction_table(cases, work) if args.instructions else None
    print(table(cases))
    print(targets(cases))
    if counted is not None:
        print(counted)
    print(f"scene {args.scene.name}; C engine {', '.join(map(str, engines))}; Python "
          f"{sys.version.split()[0]}; best/C, median/C, cpu/C: against the first C row")


if __name__ == "__main__":
    main()
