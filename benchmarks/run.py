"""Moviola's speed, measured against Mesa's llvmpipe (OpenGL on the CPU) in the same run.

    python benchmarks/run.py            # the full table (a few minutes)
    python benchmarks/run.py --quick    # fewer frames, for a first look

Input: the benchmark scenes in benchmarks/scenes/ (the course-style torus animation and a lit
still of ~100k triangles), plus scaled variants (1000x1000, steps 50/100/200, workers 1 vs 2).
Knows: how to time Moviola's stages (render only; render + PNG encode; the whole pipeline with
files and GIF) and the same triangles, transforms, resolution, depth test, per-vertex lighting
and read-back on llvmpipe through moderngl.
Output: a table on stdout: ms per frame for each, and the ratio Moviola / llvmpipe.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from moviola import engine, job
from moviola.compiler import compile_source
from moviola.geometry.solids import TriMesh
from moviola.interpreter import FrameState, Interpreter
from moviola.output import images
from moviola.program import ops
from moviola.render import lighting
from moviola.render.canvas import Canvas
from moviola.settings import RenderSettings

HERE = Path(__file__).resolve().parent
SCENES = HERE / "scenes"


@dataclass(frozen=True)
class Case:
    name: str
    source: str
    steps: int = 100
    frames: int | None = None  # render only the first N frames (None: all)


class Recorder(Interpreter):
    """Runs a frame's ops but only records each solid: (object mesh, model matrix, material)."""

    def __init__(self, steps: int) -> None:
        super().__init__(renderer=None, steps=steps)  # type: ignore[arg-type]
        self.calls: list[tuple[TriMesh, np.ndarray, ops.Material]] = []

    def _solid(self, op: object, state: FrameState) -> None:
        matrix = self._matrix(op.coords, state).copy()  # type: ignore[attr-defined]
        self.calls.append((self._object_mesh(op), matrix, op.material))  # type: ignore[attr-defined]

    def _output(self, op: ops.Save | ops.Display, state: FrameState) -> None:
        pass


def scaled(source: str, factor: int) -> str:
    """The same scene on a canvas ``factor`` times larger, everything scaled with it."""
    return f"screen {500 * factor} {500 * factor}\npush scale {factor} {factor} {factor}\n" \
        f"{source}\npop\n"


def triangles(program: ops.Program, steps: int) -> int:
    rec = Recorder(steps)
    rec.run(program, program.knobs.at(0))
    return sum(len(mesh.faces) for mesh, _, _ in rec.calls)


def time_per_frame(fn: object, frames: Sequence[int]) -> float:
    start = time.perf_counter()
    for i in frames:
        fn(i)  # type: ignore[operator]
    return (time.perf_counter() - start) * 1000 / len(frames)


def moviola_times(program: ops.Program, settings: RenderSettings, frames: Sequence[int]
                  ) -> tuple[float, float]:
    """(render only, render + PNG encode) ms per frame, one thread, drawing on one canvas
    cleared per frame as the engine's frame loop does."""
    canvas = Canvas(*settings.canvas(program))
    engine.render_frame(program, 0, settings, None, canvas)  # warm-up: tessellation cache, pages
    render = time_per_frame(
        lambda i: engine.render_frame(program, i, settings, None, canvas), frames)
    encode = time_per_frame(
        lambda i: images.encode_still(
            engine.render_frame(program, i, settings, None, canvas).image, ".png"),
        frames)
    return render, encode


def pipeline_times(program: ops.Program, settings: RenderSettings, repeats: int = 7
                   ) -> tuple[float, float]:
    """The whole pipeline on 1 and on 2 worker threads, ms per frame: PNG files, GIF.

    Runs alternate (1, 2, 1, 2, …) and each count keeps its best: on a shared 2-core VM the
    speed of the machine drifts by tens of percent over a minute, so timing the counts one
    after the other measured the drift as much as the scaling."""
    best = {1: float("inf"), 2: float("inf")}
    counts = (1, 2) if program.frames > 1 else (1,)
    for _ in range(repeats):
        for workers in counts:
            with tempfile.TemporaryDirectory() as out:
                s = replace(settings, output_dir=Path(out), workers=workers, write_files=True)
                start = time.perf_counter()
                job.render(program, s, {})
                ms = (time.perf_counter() - start) * 1000 / program.frames
                best[workers] = min(best[workers], ms)
    return best[1], best[2] if program.frames > 1 else best[1]


def gl_time(program: ops.Program, steps: int, frames: Sequence[int]) -> tuple[float, str]:
    """llvmpipe ms per frame for the same solids, matrices, lights and canvas."""
    from gl_reference import GLReference

    scene = lighting.scene_from(program.lights, program.ambient)
    gl = GLReference(program.width, program.height, scene.light_dirs[0], scene.light_colors[0],
                     scene.ambient)
    handles: dict[int, int] = {}

    def draws(i: int) -> list[tuple[int, np.ndarray, np.ndarray]]:
        rec = Recorder(steps)
        rec.run(program, program.knobs.at(i))
        out = []
        for mesh, matrix, material in rec.calls:
            key = hash(mesh.vertices.tobytes())
            if key not in handles:
                normals = lighting.vertex_normals(mesh.vertices, mesh.faces)
                handles[key] = gl.add_mesh(mesh.vertices, mesh.faces, normals)
            out.append((handles[key], matrix, lighting.material_array(material)))
        return out

    per_frame = [draws(i) for i in frames]  # the scene description, like a GL app's own state
    gl.render(per_frame[0])
    start = time.perf_counter()
    for calls in per_frame:
        gl.render(calls)
    return (time.perf_counter() - start) * 1000 / len(frames), gl.renderer_name()


def cold_still_seconds(script: Path, repeats: int = 3) -> float:
    """A whole ``moviola render`` of a still in a new process (after one untimed run: parser
    cache, pages), the best of ``repeats``."""
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "moviola", "render", str(script), "-o", out, "--quiet"]
        subprocess.run(cmd, check=True)  # warm the parser cache and the page cache
        best = float("inf")
        for _ in range(repeats):
            start = time.perf_counter()
            subprocess.run(cmd, check=True)
            best = min(best, time.perf_counter() - start)
        return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="20 frames instead of 100")
    parser.add_argument("--no-gl", action="store_true", help="skip the llvmpipe reference")
    args = parser.parse_args()
    torus = (SCENES / "perf_torus.mdl").read_text()
    still = (SCENES / "perf_still.mdl").read_text()
    n = 20 if args.quick else None
    cases = [Case("torus anim", torus, frames=n), Case("still 100k", still),
             Case("torus 1000px", scaled(torus, 2), frames=n),
             Case("torus steps 50", torus, steps=50, frames=n),
             Case("torus steps 200", torus, steps=200, frames=n)]
    header = (f"{'scene':<16}{'tris':>8}{'pixels':>9}{'render':>9}{'+encode':>9}"
              f"{'pipe 1w':>9}{'pipe 2w':>9}{'2w/1w':>7}{'llvmpipe':>10}{'ratio':>7}")
    print(header)
    print("-" * len(header))
    renderer = "—"
    for case in cases:
        program = compile_source(case.source, case.name)
        settings = RenderSettings(steps=case.steps, quiet=True, write_files=False)
        frames = range(min(case.frames or program.frames, program.frames))
        if case.frames is not None and case.frames < program.frames:
            program = replace(program, frames=len(frames))
        # A still is timed over 20 renders of its frame (one is too noisy to compare).
        timed = list(frames) * max(1, 20 // len(frames))
        render, encode = moviola_times(program, settings, timed)
        pipe1, pipe2 = pipeline_times(program, settings)
        gain = f"{pipe1 / pipe2:>7.2f}" if program.frames > 1 else f"{'—':>7}"
        gl, ratio = float("nan"), float("nan")
        if not args.no_gl:
            gl, renderer = gl_time(program, case.steps, timed)
            ratio = render / gl
        print(f"{case.name:<16}{triangles(program, case.steps):>8}"
              f"{program.width * program.height:>9}{render:>9.2f}{encode:>9.2f}"
              f"{pipe1:>9.2f}{pipe2:>9.2f}{gain}{gl:>10.2f}{ratio:>7.2f}")
    print("\nms per frame; render = Moviola render only (1 thread); +encode = with PNG encoding;")
    print("pipe = whole `moviola render` pipeline incl. PNG files and GIF on 1 / 2 workers "
          "(best of 7 alternating runs);")
    print("2w/1w = pipe 1w / pipe 2w, the speed-up from a second core;")
    print(f"llvmpipe = {renderer}: same triangles, depth test, per-vertex lighting, read-back;")
    print("ratio = render / llvmpipe (below 1: Moviola is faster).")
    cold = cold_still_seconds(SCENES / "perf_still.mdl")
    print(f"cold `moviola render` of the still (best of 3): {cold:.2f} s")


if __name__ == "__main__":
    main()
