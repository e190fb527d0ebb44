"""What each speed device outside the kernels buys: a figure a user sees, with and without it.

    python benchmarks/devices.py              # every device, 7 pairs each (a few minutes)
    python benchmarks/devices.py --pairs 3    # a first look
    python benchmarks/devices.py --only png   # devices whose name starts so

Input: the benchmark scenes (``perf_torus.mdl``, 100 frames, PNG frames and the GIF, and the
same seen through a ``camera``; ``perf_still.mdl``), and a 1M-triangle mesh made as
``million.py`` makes it (binary PLY, and OBJ), drawn as a still.
Knows: each device, the figure it is for, and how to run Moviola without it: the same
``moviola render`` command as a whole process, started as ``python -c`` with the device
undone before the command runs (a module attribute replaced, an environment variable set),
so the two sides differ in that device only; both sides start the same way. A mesh file's
cases run on a warm mesh cache (its second run, as a user's) or with the cache off (its
first load) as the device needs. The two sides alternate in pairs, the order turned each
pair, and the ratio is taken in each pair.
Output: a table on stdout: the median wall seconds with and without, the median of the
paired ratios as the share of the figure the device buys (the rule: at least 5%).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
SCENES = HERE / "scenes"
RUN = "import sys; from moviola.process import run; sys.argv[0] = 'moviola'; run()"
BLAS = "import os; os.environ.setdefault('OPENBLAS_NUM_THREADS', '1'); "
SCRIPTS = {"torus": SCENES / "perf_torus.mdl", "still": SCENES / "perf_still.mdl"}
CAMERA = "camera 250 250 900 250 250 0\n"  # the torus seen in perspective


@dataclass(frozen=True)
class Device:
    """A device, the figure it buys (a script as a whole process), and its undoing."""

    name: str
    figure: str
    script: str  # a key of the scripts made by ``scripts``
    undo: str  # Python run before the command, in the process without the device
    env: tuple[tuple[str, str], ...] = ()  # and its environment
    cache: str = "warm"  # the mesh cache of both sides: "warm" or "off"


DEVICES = (
    Device("PNG compression (ISA-L)", "the torus animation", "torus",
           "import zlib; from moviola.output import images; images.isal_zlib = zlib"),
    Device("canvas reused per thread", "the torus animation", "torus",
           "from moviola import engine\nd = engine.draw\n"
           "engine.draw = lambda p, i, k, s, a=None, c=None: d(p, i, k, s, a, None)"),
    Device("solids tessellated once", "the torus animation", "torus",
           "from moviola import interpreter as m\nm.solid_mesh = m.solid_mesh.__wrapped__"),
    Device("view and lights packed once", "the torus animation", "torus",
           "from moviola import engine as m\n"
           "m._view, m._lighting = m._view.__wrapped__, m._lighting.__wrapped__"),
    Device("view and lights packed once", "the torus animation, perspective", "camera",
           "from moviola import engine as m\n"
           "m._view, m._lighting = m._view.__wrapped__, m._lighting.__wrapped__"),
    Device("one OpenBLAS thread", "the still (perf_still)", "still", "",
           (("OPENBLAS_NUM_THREADS", str(os.cpu_count() or 1)),)),
    Device("records written once (record.py)", "the still (perf_still)", "still",
           "import dataclasses\nfrom moviola import record\n"
           "record.record = lambda c: dataclasses.dataclass(\n"
           "    c, frozen=True, slots=True, eq=False, repr=False)"),
    Device("gc frozen at exit", "the still (perf_still)", "still",
           "import gc; gc.freeze = lambda: None"),
    Device("mesh cache (PLY)", "a 1M-triangle PLY still, second run", "ply", "",
           (("MOVIOLA_MESH_CACHE", "off"),)),
    Device("mesh cache (OBJ)", "a 1M-triangle OBJ still, second run", "obj", "",
           (("MOVIOLA_MESH_CACHE", "off"),)),
    Device("trimesh read without force='mesh'", "a 1M-triangle PLY still, first load", "ply",
           "import trimesh\nt = trimesh.load\n"
           "trimesh.load = lambda *a, **k: t(*a, **{**k, 'force': 'mesh'})", cache="off"),
)


def scripts(work: Path) -> dict[str, Path]:
    """The scripts the figures are of, made in ``work``."""
    from million import SCRIPT, bumpy_torus, write_obj, write_ply

    vertices, faces = bumpy_torus(1_000_000)
    write_ply(work / "big.ply", vertices, faces)
    write_obj(work / "big.obj", vertices, faces)
    found = {**SCRIPTS, "camera": work / "perf_torus_camera.mdl"}
    found["camera"].write_text(CAMERA + SCRIPTS["torus"].read_text())
    for kind in ("ply", "obj"):
        found[kind] = work / f"big-{kind}.mdl"
        found[kind].write_text(SCRIPT.format(name=f"big.{kind}") + "save big.png\n")
    return found


def command(device: Device, script: Path, out: Path, undone: bool) -> list[str]:
    code = (BLAS + device.undo + "\n" if undone else BLAS) + RUN
    return [sys.executable, "-c", code, "render", str(script), "-o", str(out), "--quiet"]


def environment(device: Device, undone: bool, cache: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["MOVIOLA_MESH_CACHE"] = "off" if device.cache == "off" else str(cache)
    if undone:
        env.update(device.env)
    return env


def seconds(cmd: list[str], env: dict[str, str], cwd: Path) -> float:
    with tempfile.TemporaryDirectory(dir=cwd) as out:
        started = time.perf_counter()
        subprocess.run([*cmd[:-2], out, cmd[-1]], env=env, cwd=cwd, check=True,
                       stdout=subprocess.DEVNULL)
        return time.perf_counter() - started


def measure(device: Device, script: Path, pairs: int, work: Path) -> tuple[float, float, float]:
    """Median seconds with and without the device, and the median of the paired ratios."""
    cache = work / "cache"
    runs = {}
    for undone in (False, True):
        runs[undone] = (command(device, script, work / "o", undone),
                        environment(device, undone, cache))
        seconds(*runs[undone], work)  # untimed: bytecode, pages, the mesh cache filled
    with_, without = [], []
    for i in range(pairs):
        for undone in ((False, True) if i % 2 == 0 else (True, False)):
            (without if undone else with_).append(seconds(*runs[undone], work))
    ratios = [a / b for a, b in zip(with_, without, strict=True)]
    return statistics.median(with_), statistics.median(without), statistics.median(ratios)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--pairs", type=int, default=7)
    parser.add_argument("--only", default="", help="devices whose name starts so")
    args = parser.parse_args()
    chosen = [d for d in DEVICES if d.name.startswith(args.only)]
    rows = ["| device | figure | with | without | the device buys | kept (>= 5%) |",
            "|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory(prefix="moviola-devices-") as tmp:
        work = Path(tmp)
        made = scripts(work) if any(d.script not in SCRIPTS for d in chosen) else SCRIPTS
        for device in chosen:
            with_, without, ratio = measure(device, made[device.script], args.pairs, work)
            gain = 1 - ratio
            rows.append(f"| {device.name} | {device.figure} | {with_:.2f} s | {without:.2f} s "
                        f"| {gain:.0%} | {'yes' if gain >= 0.05 else 'no'} |")
            print(rows[-1], file=sys.stderr)
    print("\n".join(rows))
    print(f"\nwhole processes, medians of {args.pairs} pairs; {os.cpu_count()} cores")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
