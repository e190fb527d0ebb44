"""The ray tracer's speed, against POV-Ray 3.7 on the same triangles and against Intel Embree
(``embreex``) for the ray queries, in one run.

    python benchmarks/raytrace.py --goal     # the goal: 1000x1000, 3x3 samples, 7 pairs
    python benchmarks/raytrace.py            # the goal, then the whole table (a few minutes)
    python benchmarks/raytrace.py --repeat 1 # one timing each, for a first look
    python benchmarks/raytrace.py --no-goal  # the table only

The goal: ``perf_still.mdl`` traced at 1000x1000 with 3x3 samples a pixel, ``moviola render``
and ``povray`` on the INI file Moviola's ``--format pov`` writes for the same frame (the same
triangles, lights, camera and samples; written untimed), as whole processes on every core,
alternating in pairs; the ratio is taken in each pair (the goal: a median of at most 0.25);
the two pictures are compared (the share of pixels within 8 of each other on every channel);
where each one's time goes, as it reports it (``--stats``; POV-Ray's parse and trace times).

Input: ``benchmarks/scenes/perf_still.mdl`` (the shared still, traced: ``shading raytrace``
added) and ``examples/10_raytrace.mdl`` (mirror, glass, shadows), both 500x500.
Knows: how to time a traced frame (``engine.render_frame``: the scene built, its BVH, the
trace on every core); how POV-Ray renders the exported frame (``export.pov``) on the same
cores (``+WT<cores>``, no display, PNG written; 1 sample per pixel ``-A``, or about 4 with
``+A0.0 +AM1 +R2 -J``: threshold 0 supersamples every pixel 2x2); the primary rays of a frame
for the BVH-vs-Embree rows (one per pixel, one thread each: Embree's ``rtcIntersect1M``
through embreex, float32; ours, float64).
Columns: *Moviola frame* is ``engine.render_frame`` (scene, BVH, trace, lines) in this process;
*moviola render* and *povray* are whole processes on the same scene (start-up, reading,
parsing, tracing, PNG). Each as wall time and as CPU time (every thread, children included):
the machine may be shared, and CPU time is the work, which others' load inflates far less.
The BVH-vs-Embree rows are CPU time of one thread.
Output: a table on stdout. Best of ``--repeat`` runs each.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from moviola import engine
from moviola.compiler import compile_source
from moviola.output import pov
from moviola.raytrace._kernels.trace import nearest_kernel
from moviola.settings import RenderSettings

ROOT = Path(__file__).resolve().parent.parent
SCENES = {"perf_still": ROOT / "benchmarks" / "scenes" / "perf_still.mdl",
          "10_raytrace": ROOT / "examples" / "10_raytrace.mdl"}
CORES = os.cpu_count() or 1


def best(fn: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def cpu() -> float:
    """CPU seconds of this process and its finished children (every thread): the work done,
    which other load on the machine does not inflate as it does wall time."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(
        resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def best_both(fn: Callable[[], object], repeat: int) -> tuple[float, float]:
    """(wall, CPU) seconds of the best run of ``fn`` (by wall time)."""
    runs = []
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), cpu()
        fn()
        runs.append((time.perf_counter() - start, cpu() - start_cpu))
    return min(runs)


def program_of(path: Path):  # noqa: ANN201 - a Program
    text = path.read_text()
    if "shading raytrace" not in text:
        text = "shading raytrace\n" + text
    return compile_source(text, str(path), cwd=path.parent)


def povray(scene_text: str, width: int, height: int, samples: int, repeat: int
           ) -> tuple[float, float]:
    """(wall, CPU) seconds of the whole povray process rendering the scene."""
    exe = shutil.which("povray")
    if exe is None:
        raise SystemExit("POV-Ray is needed: apt-get install povray")
    aa = ["-A"] if samples == 1 else ["+A0.0", "+AM1", "+R2", "-J"]
    with tempfile.TemporaryDirectory() as tmp:
        Path(tmp, "f.pov").write_text(scene_text)
        cmd = [exe, "+If.pov", "+Of.png", f"+W{width}", f"+H{height}", "-D", "-V", "+FN",
               f"+WT{CORES}", "File_Gamma=1.0", *aa]
        return best_both(lambda: subprocess.run(cmd, cwd=tmp, capture_output=True, check=True),
                         repeat)


def moviola_process(path: Path, aa: int, repeat: int) -> tuple[float, float]:
    """Wall seconds of ``moviola render`` of the traced scene in a new process (start-up,
    compile, trace, PNG)."""
    with tempfile.TemporaryDirectory() as tmp:
        text = path.read_text()
        Path(tmp, "s.mdl").write_text(text if "shading raytrace" in text
                                      else "shading raytrace\n" + text)
        cmd = [sys.executable, "-m", "moviola", "render", "s.mdl", "-o", "out", "--quiet",
               "--aa", str(aa)]
        return best_both(lambda: subprocess.run(cmd, cwd=tmp, check=True), repeat)


def goal(pairs: int) -> str:
    """The goal's pairs of whole processes (see the module's docstring)."""
    from PIL import Image

    moviola = [str(Path(sys.executable).with_name("moviola")), "render", "s.mdl", "--quiet",
               "--size", "1000x1000", "--aa", "3"]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    ours, theirs = [], []
    with tempfile.TemporaryDirectory() as tmp:
        Path(tmp, "s.mdl").write_text("shading raytrace\n" + SCENES["perf_still"].read_text())
        subprocess.run([*moviola, "-o", "pov", "--format", "pov"], cwd=tmp, env=env, check=True)
        (ini,) = Path(tmp, "pov").glob("*.ini")
        pov = [str(shutil.which("povray") or "povray"), ini.name, f"+WT{CORES}", "-D"]
        stages: dict[str, list[float]] = {}
        for i in range(pairs):
            for case in ((0, 1) if i % 2 == 0 else (1, 0)):
                started = time.perf_counter()
                if case == 0:
                    done = subprocess.run([*moviola, "-o", "out", "--stats"], cwd=tmp, env=env,
                                          check=True, capture_output=True, text=True)
                else:
                    done = subprocess.run(pov, cwd=ini.parent, check=True, capture_output=True,
                                          text=True)
                (ours if case == 0 else theirs).append(time.perf_counter() - started)
                for stage, seconds in _stages(done.stdout + done.stderr).items():
                    stages.setdefault(stage, []).append(seconds)
        a = np.asarray(Image.open(next(Path(tmp, "out").glob("*.png"))).convert("RGB"), int)
        b = np.asarray(Image.open(next(ini.parent.glob("*-povray.png"))).convert("RGB"), int)
    close = float((np.abs(a - b) <= 8).all(axis=2).mean())
    ratios = [m / p for m, p in zip(ours, theirs, strict=True)]
    return (f"perf_still traced, 1000x1000, 3x3 samples, whole processes on {CORES} cores, "
            f"{pairs} pairs\n"
            f"moviola render  median {statistics.median(ours):6.2f} s (low {min(ours):.2f}, "
            f"high {max(ours):.2f})\n"
            f"povray          median {statistics.median(theirs):6.2f} s (low {min(theirs):.2f}, "
            f"high {max(theirs):.2f})\n"
            f"moviola / povray, paired: median {statistics.median(ratios):.2f}x (low "
            f"{min(ratios):.2f}, high {max(ratios):.2f}; goal <= 0.25); the pictures: "
            f"{close:.1%} of pixels within 8 on every channel\n"
            "where the time goes, medians (s): " + ", ".join(
                f"{stage} {statistics.median(v):.2f}" for stage, v in stages.items()))


_STAGES = {"moviola compile": r"compile: ([\d.]+) s",
           "moviola ops (scene, BVH build)": r"time: ops \(s\)\s+([\d.]+)",
           "moviola trace": r"time: fill/trace \(s\)\s+([\d.]+)",
           "moviola encode": r"time: encode\+write \(s\)\s+([\d.]+)",
           "povray parse (its mesh's tree)": r"Parse Time:.*?\(([\d.]+) seconds\)",
           "povray trace": r"Trace Time:.*?\(([\d.]+) seconds\)"}


def _stages(report: str) -> dict[str, float]:
    """The stages' seconds each program reports of itself (``--stats``; POV-Ray's own)."""
    import re

    found = {}
    for stage, pattern in _STAGES.items():
        match = re.search(pattern, report)
        if match:
            found[stage] = float(match.group(1))
    return found


def traced_rows(repeat: int) -> list[str]:
    rows = []
    for name, path in SCENES.items():
        program = program_of(path)
        for aa in (1, 2):
            settings = RenderSettings(aa=aa, workers=1)
            ours, ours_cpu = best_both(
                lambda: engine.render_frame(program, 0, settings), repeat)  # noqa: B023
            text = pov.frame_text(program, 0, settings, {})
            triangles = len(_primary_rays(program, program.width, program.height)[0])
            wall, wall_cpu = povray(text, program.width, program.height, aa * aa, repeat)
            process, process_cpu = moviola_process(path, aa, repeat)
            rows.append(f"| {name} | {triangles // 1000}k | {aa * aa} | "
                        f"{ours * 1000:.0f} / {ours_cpu * 1000:.0f} | "
                        f"{process * 1000:.0f} / {process_cpu * 1000:.0f} | "
                        f"{wall * 1000:.0f} / {wall_cpu * 1000:.0f} | "
                        f"{wall / process:.1f}x / {wall_cpu / process_cpu:.1f}x |")
    return rows


def _primary_rays(program, width: int, height: int):  # noqa: ANN001, ANN202
    """The frame's triangles in view space and one orthographic ray per pixel centre."""
    from moviola.raytrace.build import SceneBuilder

    view = engine.view_of(program, width, height)
    collector = pov.Collector(view)
    from moviola.interpreter import Interpreter

    Interpreter(collector, 100).run(program, program.knobs.at(0))
    built: SceneBuilder = collector.builder
    scene = built.build()
    tris = scene.tris.reshape(-1, 3, 3)
    x, y = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    if view.perspective:
        origins = np.zeros((width * height, 3))
        dirs = np.stack([(x.ravel() - width / 2) / view.focal,
                         (y.ravel() - height / 2) / view.focal, -np.ones(width * height)], 1)
    else:
        origins = np.stack([x.ravel(), y.ravel(), np.full(width * height, scene.z_max + 1)], 1)
        dirs = np.tile([0.0, 0.0, -1.0], (width * height, 1))
    return tris, np.ascontiguousarray(origins), np.ascontiguousarray(dirs)


def best_cpu(fn: Callable[[], object], repeat: int) -> float:
    runs = []
    for _ in range(repeat):
        start = time.process_time()
        fn()
        runs.append(time.process_time() - start)
    return min(runs)


def _embree_row(name: str, tris: np.ndarray, origins: np.ndarray, dirs: np.ndarray,
                repeat: int) -> str:
    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh

    from moviola.raytrace._kernels.bvh import build_bvh

    t = np.empty(len(origins))
    tri = np.empty(len(origins), dtype=np.int32)
    b_ours = best_cpu(lambda: build_bvh(tris), repeat)
    bounds, links, order = build_bvh(tris)
    ordered = np.ascontiguousarray(tris[order].reshape(-1, 9))
    q_ours = best_cpu(lambda: nearest_kernel(ordered, bounds, links, origins, dirs, 0.0, t, tri),
                  repeat)
    t32, o32, d32 = (a.astype(np.float32) for a in (tris, origins, dirs))

    def embree_scene() -> object:
        scene = rtcore_scene.EmbreeScene()
        TriangleMesh(scene, t32)
        return scene

    b_emb = best_cpu(embree_scene, repeat)
    scene = embree_scene()
    q_emb = best_cpu(lambda: scene.run(o32, d32, output=1), repeat)  # type: ignore[attr-defined]
    return (f"| {name} | {len(tris) // 1000}k | {len(origins) // 1000}k | "
            f"{b_ours * 1000:.0f} | {q_ours * 1000:.0f} | {b_emb * 1000:.0f} | "
            f"{q_emb * 1000:.0f} | {q_ours / q_emb:.2f} |")


def embree_rows(repeat: int) -> list[str]:
    rows = []
    for name, path in SCENES.items():
        program = program_of(path)
        rows.append(_embree_row(name, *_primary_rays(program, program.width, program.height),
                                repeat))
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per timing (best is kept)")
    parser.add_argument("--goal", action="store_true", help="only the goal's pairs")
    parser.add_argument("--no-goal", action="store_true", help="only the table")
    parser.add_argument("--pairs", type=int, default=7, help="the goal's pairs (default 7)")
    args = parser.parse_args()
    if not args.no_goal:
        print(goal(args.pairs) + "\n")
    if args.goal:
        return 0
    print(f"{CORES} cores; POV-Ray with +WT{CORES}; Moviola's still on every core\n")
    print("ms, wall / CPU (all threads)\n")
    print("| scene | triangles | samples/px | Moviola frame | moviola render | povray | "
          "povray / moviola render |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    print("\n".join(traced_rows(args.repeat)))
    print("\nPrimary rays, one thread, CPU ms: our BVH (float64) against Embree (embreex, "
          "float32)\n")
    print("| scene | triangles | rays | BVH build ms | BVH rays ms | Embree build ms | "
          "Embree rays ms | BVH / Embree (rays) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    print("\n".join(embree_rows(args.repeat)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
