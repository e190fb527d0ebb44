"""A million triangles: loading, rasterizing and ray tracing a large mesh, against trimesh,
llvmpipe and POV-Ray in one run.

    python benchmarks/million.py                 # 10k to 1M triangles, the plot, the traced still
    python benchmarks/million.py --quick         # 10k, 100k and 1M, 3 pairs each
    python benchmarks/million.py --plot costs.png
    python benchmarks/million.py --traced        # only the traced still (3)

Input: none: the model is generated here, a bumpy torus of N triangles (a grid of 2n x n
quads on the torus, its radius rippled, so that every size is the same shape, closed, and
lit unevenly), written as OBJ (text) and as binary little-endian PLY in a temporary folder,
drawn by ``mesh :FILE`` on the 500x500 canvas with the default light.
Knows: (1) the load of each file: trimesh's own (``trimesh.load``, as a trimesh user reads a
file), Moviola's first (its reader, and the entry written into an empty mesh cache) and its
second (the entry read back), in this process, alternating, median of ``--pairs``;
(2) the render excluding the load: ``engine.render_frame`` on one canvas (flat shading, one
thread), against llvmpipe drawing the same triangles (uploaded once; the draw with depth test
and per-vertex lighting, the read-back: ``gl_reference.py``), round after round (3 x
``--pairs``), each size once a round, the two in turn, the order turned each round; the median
of each and of the paired ratios, and the cost of each triangle added from one size to the
next; (3) a ray-traced still of the 1M-triangle mesh: Moviola's scene
and BVH build and its trace (every core, 1 sample a pixel), against POV-Ray 3.7 on the scene
Moviola's ``--format pov`` writes for the same frame (its parse, which builds the mesh's
bounding tree, and its trace, as POV-Ray reports them), and the two pictures compared.
Output: tables on stdout; a plot of nanoseconds per triangle against triangles (``--plot``,
default ``benchmarks/million.png``).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from moviola.mesh_cache import MIN_BYTES

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
CORES = os.cpu_count() or 1
SIZES = (10_000, 30_000, 100_000, 300_000, 1_000_000)
SCRIPT = """constants bronze 0.2 0.7 0.5 0.15 0.55 0.45 0.1 0.35 0.3
push
move 250 250 0
rotate x 55
rotate y 20
mesh bronze :{name}
pop
"""


def bumpy_torus(triangles: int) -> tuple[np.ndarray, np.ndarray]:
    """``vertices (V, 3) float64``, ``faces (F, 3) int32``, F = 4 n^2 close to ``triangles``."""
    n = max(4, round((triangles / 4) ** 0.5))
    u = np.linspace(0, 2 * np.pi, 2 * n, endpoint=False)[:, None]
    v = np.linspace(0, 2 * np.pi, n, endpoint=False)[None, :]
    r = 55 + 8 * np.sin(5 * u) * np.cos(3 * v)
    ring = 130 + r * np.cos(v)
    vertices = np.stack([ring * np.cos(u), ring * np.sin(u), r * np.sin(v)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(2 * n), np.arange(n), indexing="ij")
    a, b = i * n + j, ((i + 1) % (2 * n)) * n + j
    c, d = ((i + 1) % (2 * n)) * n + (j + 1) % n, i * n + (j + 1) % n
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                            np.stack([a, c, d], -1).reshape(-1, 3)])
    return vertices, faces.astype(np.int32)


def write_obj(path: Path, vertices: np.ndarray, faces: np.ndarray) -> None:
    with path.open("w") as fh:
        np.savetxt(fh, vertices, fmt="v %.6f %.6f %.6f")
        np.savetxt(fh, faces + 1, fmt="f %d %d %d")


def write_ply(path: Path, vertices: np.ndarray, faces: np.ndarray) -> None:
    head = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(vertices)}\n"
            "property float x\nproperty float y\nproperty float z\n"
            f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n")
    rows = np.zeros(len(faces), dtype=[("n", "u1"), ("i", "<i4", 3)])
    rows["n"], rows["i"] = 3, faces
    with path.open("wb") as fh:
        fh.write(head.encode())
        fh.write(np.ascontiguousarray(vertices, "<f4").tobytes())
        fh.write(rows.tobytes())


def median_pairs(a: Callable[[], float], b: Callable[[], float], pairs: int
                 ) -> tuple[list[float], list[float]]:
    """Seconds of ``a`` and ``b`` run alternately, the order turned each pair."""
    xs: list[float] = []
    ys: list[float] = []
    for i in range(pairs):
        if i % 2:
            ys.append(b())
            xs.append(a())
        else:
            xs.append(a())
            ys.append(b())
    return xs, ys


def timed(fn: Callable[[], object]) -> float:
    started = time.perf_counter()
    fn()
    return time.perf_counter() - started


def loads(path: Path, pairs: int, work: Path) -> tuple[float, float, float]:
    """Median seconds of trimesh's load, Moviola's first load (empty cache) and its second."""
    import trimesh

    from moviola.assets import Loader
    from moviola.mesh_cache import MeshCache

    trimesh.load(path)  # untimed: trimesh's lazy imports, the file in the page cache
    firsts, seconds, theirs = [], [], []
    for i in range(pairs):
        cache = MeshCache(work / f"cache-{path.suffix[1:]}-{i}")
        order = [0, 1] if i % 2 == 0 else [1, 0]
        for case in order:
            if case == 0:
                theirs.append(timed(lambda: trimesh.load(path)))
            else:
                def read(cache: MeshCache = cache) -> object:
                    return Loader(None, 1, None, cache).mesh(str(path))

                firsts.append(timed(read))
                seconds.append(timed(read))
        shutil.rmtree(cache.folder, ignore_errors=True)  # none: a file too small to keep
    return (statistics.median(theirs), statistics.median(firsts), statistics.median(seconds))


def render_case(script: Path) -> tuple[Callable[[], float], Callable[[], float], int]:
    """Timers of Moviola's frame and of llvmpipe's drawing the script's still (seconds),
    everything before the draw done; the triangles drawn."""
    from gl_reference import GLReference
    from run import Recorder

    from moviola import assets, engine
    from moviola.compiler import compile_source
    from moviola.render import lighting
    from moviola.render.canvas import Canvas
    from moviola.settings import RenderSettings

    program = compile_source(script.read_text(), str(script), cwd=script.parent)
    loaded = assets.load(program, None)
    settings = RenderSettings(quiet=True, write_files=False)
    canvas = Canvas(*settings.canvas(program))
    recorder = Recorder(100)
    recorder.assets = loaded
    recorder.run(program, program.knobs.at(0))
    scene = lighting.scene_from(program.lights, program.ambient)
    gl = GLReference(program.width, program.height, scene.light_dirs[0],
                     scene.light_colors[0], scene.ambient)
    calls = []
    for mesh, matrix, material in recorder.calls:
        handle = gl.add_mesh(mesh.vertices, mesh.faces,
                             lighting.vertex_normals(mesh.vertices, mesh.faces))
        calls.append((handle, matrix, lighting.material_array(material)))
    engine.render_frame(program, 0, settings, loaded, canvas)  # untimed: pages
    gl.render(calls)
    return (lambda: timed(lambda: engine.render_frame(program, 0, settings, loaded, canvas)),
            lambda: timed(lambda: gl.render(calls)),
            sum(len(mesh.faces) for mesh, _, _ in recorder.calls))


def load_rows(sizes: tuple[int, ...], pairs: int, work: Path) -> tuple[list[str], list[Path]]:
    """The loads table, and the PLY still of each size (for the renders)."""
    rows = ["| triangles | file | trimesh load | Moviola 1st load | 2nd load (cache) | "
            "2nd / trimesh |", "|---|---|---|---|---|---|"]
    stills = []
    for size in sizes:
        vertices, faces = bumpy_torus(size)
        for suffix, writer in ((".ply", write_ply), (".obj", write_obj)):
            mesh = work / f"torus{len(faces)}{suffix}"
            writer(mesh, vertices, faces)
            script = work / f"torus{len(faces)}{suffix}.mdl"
            script.write_text(SCRIPT.format(name=mesh.name))
            if suffix == ".ply":
                stills.append(script)
            trimesh_s, first, second = loads(mesh, pairs, work)
            kept = "" if mesh.stat().st_size >= MIN_BYTES else " (not kept: under 1 MiB)"
            rows.append(f"| {len(faces):,} | {suffix[1:].upper()} "
                        f"{mesh.stat().st_size / 2**20:.1f} MiB{kept} | {trimesh_s * 1e3:.0f} ms "
                        f"| {first * 1e3:.0f} ms | {second * 1e3:.0f} ms | "
                        f"{second / trimesh_s:.2f}× |")
            print(rows[-1], file=sys.stderr)
    return rows, stills


def render_rows(stills: list[Path], rounds: int
                ) -> tuple[list[str], list[tuple[int, float, float]]]:
    """The renders table: round after round, each size once a round (Moviola and llvmpipe
    in turn, the order turned each round), so a burst of load on the machine falls on one
    round of every size, not on every round of one size."""
    cases = [render_case(script) for script in stills]
    ours: list[list[float]] = [[] for _ in cases]
    theirs: list[list[float]] = [[] for _ in cases]
    for r in range(rounds):
        for k, (moviola, llvmpipe, _) in enumerate(cases):
            x, y = median_pairs(moviola, llvmpipe, 1) if r % 2 == 0 else median_pairs(
                llvmpipe, moviola, 1)[::-1]
            ours[k] += x
            theirs[k] += y
    rows = ["| triangles | Moviola render | llvmpipe render | paired ratio | ns/triangle Moviola "
            "| ns/triangle llvmpipe | ns per triangle added, Moviola |", f"|{'---|' * 7}"]
    points = []
    before = (0, 0.0)
    for (_, _, drawn), a, b in zip(cases, ours, theirs, strict=True):
        m, g = statistics.median(a), statistics.median(b)
        ratio = statistics.median([x / y for x, y in zip(a, b, strict=True)])
        added = f"{(m - before[1]) * 1e9 / (drawn - before[0]):.1f}" if before[0] else "—"
        before = (drawn, m)
        points.append((drawn, m * 1e9 / drawn, g * 1e9 / drawn))
        rows.append(f"| {drawn:,} | {m * 1e3:.1f} ms | {g * 1e3:.1f} ms | {ratio:.2f}× | "
                    f"{m * 1e9 / drawn:.1f} | {g * 1e9 / drawn:.1f} | {added} |")
    return rows, points


def plot(points: list[tuple[int, float, float]], out: Path) -> None:
    """Nanoseconds per triangle (Moviola, llvmpipe) against triangles, x on a log scale."""
    from PIL import Image, ImageDraw

    w, h, left, bottom, top, right = 720, 420, 70, 50, 30, 20
    img = Image.new("RGB", (w, h), "white")
    pen = ImageDraw.Draw(img)
    xs = [np.log10(p[0]) for p in points]
    y_max = max(max(p[1], p[2]) for p in points) * 1.15
    x0, x1 = 4.0, 6.0

    def at(x: float, y: float) -> tuple[float, float]:
        return (left + (x - x0) / (x1 - x0) * (w - left - right),
                h - bottom - y / y_max * (h - bottom - top))

    pen.rectangle([left, top, w - right, h - bottom], outline="black")
    for e, label in ((4, "10k"), (4.5, "30k"), (5, "100k"), (5.5, "300k"), (6, "1M")):
        x, _ = at(e, 0)
        pen.line([x, h - bottom, x, h - bottom + 5], fill="black")
        pen.text((x - 12, h - bottom + 8), label, fill="black")
    step = 10 ** np.floor(np.log10(y_max / 4))
    for k in np.arange(0, y_max, step * (2 if y_max / step > 8 else 1)):
        _, y = at(x0, k)
        pen.line([left - 5, y, left, y], fill="black")
        pen.line([left, y, w - right, y], fill=(225, 225, 225))
        pen.text((8, y - 6), f"{k:g}", fill="black")
    pen.text((w // 2 - 60, h - 20), "triangles (log scale)", fill="black")
    pen.text((left, 8), "ns per triangle, a 500x500 still, render only (median)", fill="black")
    for series, colour, name in ((1, (200, 60, 20), "Moviola (1 thread)"),
                                 (2, (30, 90, 200), "llvmpipe (every core)")):
        line = [at(x, p[series]) for x, p in zip(xs, points, strict=True)]
        pen.line(line, fill=colour, width=3)
        for x, y in line:
            pen.ellipse([x - 4, y - 4, x + 4, y + 4], fill=colour)
        lx = w - right - 170
        ly = top + 12 + 16 * (series - 1)
        pen.line([lx, ly + 6, lx + 20, ly + 6], fill=colour, width=3)
        pen.text((lx + 26, ly), name, fill="black")
    img.save(out)


def traced(work: Path, triangles: int) -> list[str]:
    """The ray-traced still of the mesh: Moviola's build and trace against POV-Ray's."""
    from PIL import Image

    from moviola import assets, engine
    from moviola.compiler import compile_source
    from moviola.interpreter import Interpreter
    from moviola.raytrace import tracer
    from moviola.render.canvas import Canvas

    vertices, faces = bumpy_torus(triangles)
    write_ply(work / "big.ply", vertices, faces)
    script = work / "big.mdl"
    script.write_text("shading raytrace\n" + SCRIPT.format(name="big.ply"))
    program = compile_source(script.read_text(), str(script), cwd=work)
    loaded = assets.load(program, None)
    canvas = Canvas(program.width, program.height)
    view = engine.view_of(program, canvas.width, canvas.height)
    lights = engine.lights_of(program)
    builds, traces = [], []
    for _ in range(3):
        canvas.clear()
        rt = tracer.RayTracer(canvas, view, lights, 1, 5, CORES)
        Interpreter(rt, 100, loaded).run(program, {})
        started = time.perf_counter()
        scene = rt.builder.build()
        built = time.perf_counter()
        tracer.trace(canvas, view, lights, scene, 1, 5, CORES)
        builds.append(built - started)
        traces.append(time.perf_counter() - built)
    ours = canvas.image().copy()
    moviola = str(Path(sys.executable).with_name("moviola"))
    export = work / "export.mdl"  # the same frame, saved: what --format pov writes out
    export.write_text(script.read_text() + "save big.png\n")
    subprocess.run([moviola, "render", export.name, "-o", "pov", "--format", "pov", "--quiet"],
                   cwd=work, check=True)
    (ini,) = (work / "pov").glob("*.ini")
    parse, trace = [], []
    for _ in range(3):
        done = subprocess.run(["povray", ini.name, f"+WT{CORES}", "-D", "+Opov-out.png"],
                              cwd=ini.parent, capture_output=True, text=True, check=True)
        parse.append(_seconds(done.stderr, "Parse Time"))
        trace.append(_seconds(done.stderr, "Trace Time"))
    theirs = np.asarray(Image.open(ini.parent / "pov-out.png").convert("RGB"), int)
    close = float((np.abs(ours.astype(int) - theirs) <= 8).all(axis=2).mean())
    b, t = statistics.median(builds), statistics.median(traces)
    p, q = statistics.median(parse), statistics.median(trace)
    return [f"| {len(faces):,} triangles, 500x500, 1 sample, {CORES} threads | Moviola | "
            f"POV-Ray 3.7 | Moviola / POV-Ray |", "|---|---|---|---|",
            f"| BVH build (Moviola: scene + BVH; POV-Ray: its parse of the mesh2, which "
            f"builds its tree) | {b:.2f} s | {p:.2f} s | {b / p:.2f}× |",
            f"| trace | {t:.2f} s | {q:.2f} s | {t / q:.2f}× |",
            f"| both | {b + t:.2f} s | {p + q:.2f} s | {(b + t) / (p + q):.2f}× |",
            f"\nThe pictures: {close:.1%} of pixels within 8 on every channel."]


def _seconds(report: str, label: str) -> float:
    found = re.search(label + r":.*?\(([\d.]+) seconds\)", report)
    if found is None:
        raise SystemExit(f"povray printed no {label}:\n{report}")
    return float(found.group(1))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="10k, 100k, 1M; 3 pairs")
    parser.add_argument("--pairs", type=int, default=5)
    parser.add_argument("--plot", type=Path, default=HERE / "million.png")
    parser.add_argument("--traced", action="store_true", help="only the traced still")
    args = parser.parse_args()
    sizes = (10_000, 100_000, 1_000_000) if args.quick else SIZES
    pairs = 3 if args.quick else args.pairs
    with tempfile.TemporaryDirectory(prefix="moviola-million-") as tmp:
        if args.traced:
            print("\n".join(traced(Path(tmp), sizes[-1])))
            return 0
        rows, stills = load_rows(sizes, pairs, Path(tmp))
        print("\n".join(rows))
        print(f"\nloads: medians of {pairs} pairs, in this process\n")
        rows, points = render_rows(stills, 3 * pairs)
        plot(points, args.plot)
        print("\n".join(rows))
        print(f"\nrenders: medians of {3 * pairs} rounds; Moviola: engine.render_frame, flat "
              f"shading, 1 thread; llvmpipe: {CORES} cores; the plot: {args.plot}\n")
        print("\n".join(traced(Path(tmp), sizes[-1])))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
