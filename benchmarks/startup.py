"""A still as a whole process: Moviola against the course's C engine as handed out, in one run.

    python benchmarks/startup.py --c-engine /tmp/mdl-c/mdl                 # 15 rounds
    python benchmarks/startup.py --c-engine /tmp/mdl-c/mdl --c-ppm /tmp/mdl-c-ppm/mdl
    python benchmarks/startup.py --c-engine /tmp/mdl-c/mdl --instructions  # and valgrind's count

Input: the C engine's binaries (built in temporary folders from its public sources, never
committed: benchmarks/README.md, "The anchors"), each run as ``ENGINE scene.mdl`` in a
temporary working folder: ``--c-engine`` as handed out (its ``save`` pipes the picture to
ImageMagick's ``convert``, which writes the PNG), ``--c-ppm`` (optional) with the one-line
patch that makes ``save`` write its own PPM; a still (default benchmarks/scenes/perf_still.mdl).
Knows: how to time whole processes, round after round, each case once a round (the machine may
be shared and its speed drifts): ``moviola render`` through the console script beside this
interpreter, as the README installs it, in a newcomer's environment (``PYTHONDONTWRITEBYTECODE``
dropped: an untimed first run writes the bytecode later runs read); the same from a copy of the
package as ``pip install .`` would lay it out (bytecode compiled); the C engine on the same
scene, its ``save`` pointed at a bare name in its working folder (its lexer takes no ``/``;
``/usr/bin`` first on its ``PATH``, so that ImageMagick itself runs); the floors: the
interpreter alone and ``import numpy``.
Output: a table on stdout: median, lowest and highest wall seconds of each and the lowest CPU
seconds (user + system, children included); the ratio of Moviola to the engine as handed out
in each round, its median and spread (the goal: a median of at most 2); with
``--instructions``, the instruction count of each row but the copied install (callgrind,
children included), which the machine's load does not move: where the time goes.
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
Prepared = tuple[list[str], dict[str, str], Path]


@dataclass
class Case:
    """One timed whole process: ``prepare`` makes its command, environment and folder (untimed)."""

    label: str
    prepare: Callable[[Path], Prepared]
    check: Callable[[Path], bool] = lambda _: True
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


def newcomer_env() -> dict[str, str]:
    """This environment as a newcomer's would be: Python writes and reads bytecode."""
    return {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def c_scene(source: str, name: str) -> str:
    """The scene in the C engine's dialect: the same commands, ``save`` to a bare ``name``."""
    text, n = re.subn(r"(?m)^save\s+\S+", f"save {name}", source)
    return text if n else text + f"\nsave {name}\n"


def wheel_copy(into: Path) -> Path:
    """A copy of the package as ``pip install .`` lays it out (bytecode compiled, the kernels
    built); returns the folder to put on PYTHONPATH."""
    spec = importlib.util.find_spec("moviola")
    assert spec is not None and spec.origin is not None, "moviola is not importable"
    site = into / "site"
    shutil.copytree(Path(spec.origin).parent, site / "moviola",
                    ignore=shutil.ignore_patterns("__pycache__"))
    compileall.compile_dir(site, quiet=1)
    return site


def c_case(label: str, engine: Path, folder: Path, source: str, picture: str,
           magic: bytes) -> Case:
    """The C engine in ``folder`` on the scene saved to ``picture``; checked by its first bytes."""
    folder.mkdir()
    (folder / "scene.mdl").write_text(c_scene(source, picture))
    env = {**os.environ, "PATH": os.pathsep.join(["/usr/bin", os.environ.get("PATH", "")])}

    def prepare(_: Path) -> Prepared:
        (folder / picture).unlink(missing_ok=True)
        return [str(engine), "scene.mdl"], env, folder

    def check(_: Path) -> bool:
        out = folder / picture
        return out.is_file() and out.read_bytes()[:len(magic)] == magic

    return Case(label, prepare, check)


def build_cases(scene: Path, engine: Path, ppm_engine: Path | None, work: Path) -> list[Case]:
    """The rows, in order: Moviola as the README installs it first, the engine as handed out
    second (the two every ratio is of)."""
    script = Path(sys.executable).with_name("moviola")
    if not script.is_file():
        raise SystemExit(f"{script}: no moviola command (pip install -e . first)")
    source = scene.read_text()
    site = wheel_copy(work / "wheel")
    env = newcomer_env()

    def readme(d: Path) -> Prepared:
        return [str(script), "render", str(scene), "-o", str(d), "--quiet"], env, d

    def wheel(d: Path) -> Prepared:
        code = "import sys; from moviola.process import run; sys.argv[0] = 'moviola'; run()"
        return ([sys.executable, "-c", code, "render", str(scene), "-o", str(d), "--quiet"],
                {**env, "PYTHONPATH": str(site)}, d)

    def python(code: str) -> Callable[[Path], Prepared]:
        return lambda d: ([sys.executable, "-c", code], env, d)

    def png(d: Path) -> bool:
        return any(p.read_bytes()[:8] == PNG for p in d.glob("*.png"))

    cases = [Case("moviola render (README install)", readme, png),
             c_case("C engine as handed out", engine, work / "c", source, "still.png", PNG)]
    if ppm_engine is not None:
        cases.append(c_case("C engine, its own PPM", ppm_engine, work / "c-ppm", source,
                            "still.ppm", b"P3"))
    return [*cases, Case("moviola render (pip install .)", wheel, png),
            Case("python -c pass", python("pass")),
            Case("python -c 'import numpy'", python("import numpy"))]


def run_rounds(cases: list[Case], runs: int, work: Path) -> None:
    """Round after round, each case once per round, the order turned each round."""
    for i in range(runs):
        shift = i % len(cases)
        for case in cases[shift:] + cases[:shift]:
            with tempfile.TemporaryDirectory(dir=work) as d:
                cmd, env, cwd = case.prepare(Path(d))
                wall, cpu = time_process(cmd, env, cwd)
                case.times.append(wall)
                case.cpu.append(cpu)
                if not case.check(Path(d)):
                    raise SystemExit(f"{case.label}: no picture written by {cmd}")
        print(f"round {i + 1}/{runs}", file=sys.stderr)


def table(cases: list[Case]) -> str:
    lines = [f"{'whole process, seconds':<34}{'median':>8}{'low':>8}{'high':>8}{'cpu':>8}",
             "-" * 66]
    for case in cases:
        lines.append(f"{case.label:<34}{statistics.median(case.times):8.3f}"
                     f"{min(case.times):8.3f}{max(case.times):8.3f}{min(case.cpu):8.3f}")
    ours, c = cases[0], cases[1]
    ratios = [m / e for m, e in zip(ours.times, c.times, strict=True)]
    lines.append(f"moviola / C engine as handed out, paired by round: median "
                 f"{statistics.median(ratios):.2f}x (low {min(ratios):.2f}, high "
                 f"{max(ratios):.2f}; {len(ratios)} rounds; goal <= 2)")
    return "\n".join(lines)


def instructions(case: Case, work: Path) -> int:
    """Machine instructions the case executes, its child processes included (``convert``),
    counted by valgrind's callgrind: the same number every run."""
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--c-engine", type=Path, required=True,
                        help="the course engine as handed out (save pipes to convert)")
    parser.add_argument("--c-ppm", type=Path, help="the engine with save writing its own PPM")
    parser.add_argument("--scene", type=Path, default=DEFAULT_SCENE)
    parser.add_argument("--runs", type=int, default=15, help="rounds (default 15)")
    parser.add_argument("--instructions", action="store_true",
                        help="also count each engine's instructions with valgrind (callgrind)")
    args = parser.parse_args()
    engines = [p.resolve() for p in (args.c_engine, args.c_ppm) if p is not None]
    for engine in engines:
        if not os.access(engine, os.X_OK) or not engine.is_file():
            parser.error(f"{engine}: not an executable file (see benchmarks/README.md)")
    with tempfile.TemporaryDirectory(prefix="moviola-startup-") as tmp:
        work = Path(tmp)
        cases = build_cases(args.scene.resolve(), engines[0],
                            engines[1] if len(engines) > 1 else None, work)
        for case in cases:  # untimed: bytecode written, everything paged in
            with tempfile.TemporaryDirectory(dir=work) as d:
                time_process(*case.prepare(Path(d)))
        run_rounds(cases, args.runs, work)
        counted = {c.label: instructions(c, work) for c in cases if "install ." not in c.label
                   } if args.instructions else {}
    print(table(cases))
    for label, n in counted.items():
        print(f"{label:<34}{n / 1e6:>10.1f} M instructions")
    print(f"scene {args.scene.name}; {os.cpu_count()} cores; Python {sys.version.split()[0]}")


if __name__ == "__main__":
    main()
