"""The engine, animation pass 3: every frame of a program → canvases → files.

Input: a compiled ``Program`` and ``RenderSettings``.
Knows: that a frame is a pure function of (program, frame index) — fresh canvas, stack and
z-buffer each time — so frames can render on all cores and give byte-identical output; where
frames and animations are written; how ``save`` and ``display`` act.
Output: a ``RenderResult``: the frames as ``(H, W, 3) uint8`` arrays and the paths written.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from moviola import images
from moviola.compiler import ops
from moviola.diagnostics import CompileError, Diagnostic, Severity
from moviola.interpreter import Interpreter, OutputRequest, mesh_file
from moviola.render import camera, lighting
from moviola.render.canvas import Canvas
from moviola.render.rasterizer import Rasterizer
from moviola.settings import RenderSettings

ANIMATION_SUFFIX = {"gif": ".gif", "apng": ".png", "webp": ".webp", "mp4": ".mp4"}


@dataclass(frozen=True)
class FrameResult:
    index: int
    image: np.ndarray
    outputs: tuple[OutputRequest, ...]
    dropped: int = 0  # triangles and segments not drawn: non-finite coordinates


@dataclass
class RenderResult:
    frames: list[np.ndarray] = field(default_factory=list)
    written: list[Path] = field(default_factory=list)
    dropped: dict[int, int] = field(default_factory=dict)  # frame → primitives not drawn


def canvas_size(program: ops.Program, settings: RenderSettings) -> tuple[int, int]:
    return settings.size if settings.size is not None else (program.width, program.height)


def render_frame(program: ops.Program, index: int, settings: RenderSettings) -> FrameResult:
    """Run every op once for frame ``index`` on a fresh canvas, stack and z-buffer."""
    width, height = canvas_size(program, settings)
    canvas = Canvas(width, height)
    if program.camera is None:
        view = camera.orthographic(width, height)
    else:
        view = camera.perspective(program.camera, width, height)
    scene = lighting.scene_from(program.lights, program.ambient)
    renderer = Rasterizer(canvas, view, scene)
    interpreter = Interpreter(renderer, settings.steps, settings.limits.max_mesh_triangles)
    # Overflow to inf/NaN is expected from hostile transforms: such primitives are counted
    # and skipped, so NumPy's warnings would only be noise.
    with np.errstate(all="ignore"):
        outputs = interpreter.run(program, program.knobs.at(index))
    return FrameResult(index, canvas.image(), tuple(outputs), renderer.dropped)


def frame_path(program: ops.Program, settings: RenderSettings, index: int) -> Path:
    """``anim/NAME000.png`` …, with more digits when there are more than 1000 frames."""
    digits = max(3, len(str(program.frames - 1)))
    name = program.basename or "frame"
    return settings.output_dir / "anim" / f"{name}{index:0{digits}d}.png"


def numbered(path: str, index: int, frames: int) -> str:
    """In an animation ``save out.png`` writes ``out000.png``, ``out001.png``, …"""
    digits = max(3, len(str(frames - 1)))
    stem, dot, ext = path.rpartition(".")
    return f"{stem}{index:0{digits}d}{dot}{ext}" if dot else f"{path}{index:0{digits}d}"


def _write_saves(program: ops.Program, settings: RenderSettings, result: FrameResult
                 ) -> list[Path]:
    written = []
    for request in result.outputs:
        if isinstance(request.op, ops.Save):
            rel = request.op.path
            if program.animated:
                rel = numbered(rel, result.index, program.frames)
            written.append(images.write_image(request.image, settings.output_dir / rel))
    return written


@dataclass(frozen=True)
class FrameDone:
    """A finished frame as a worker hands it back: its result (displays only) and its files."""

    result: FrameResult
    written: tuple[Path, ...]


def _animation_job(program: ops.Program, index: int, settings: RenderSettings) -> FrameDone:
    """Render (or, with resume, reload) one frame and write its files. Runs in a worker."""
    path = frame_path(program, settings, index)
    if settings.resume and path.exists():
        from PIL import Image

        with Image.open(path) as im:
            return FrameDone(FrameResult(index, np.asarray(im.convert("RGB")), ()), ())
    result = render_frame(program, index, settings)
    written = _write_saves(program, settings, result)
    if settings.write_files:
        written.append(images.write_image(result.image, path))
    # Saved images are on disk already; only displays travel back to the parent.
    displays = tuple(r for r in result.outputs if isinstance(r.op, ops.Display))
    return FrameDone(replace(result, outputs=displays), tuple(written))


def _worker_count(settings: RenderSettings, frames: int) -> int:
    if settings.workers is not None:
        return max(1, min(settings.workers, frames))
    return max(1, min(os.cpu_count() or 1, frames))


def _frame_jobs(program: ops.Program, settings: RenderSettings) -> Iterator[FrameDone]:
    """Frames in order, rendered serially or on a process pool (same bytes either way)."""
    workers = _worker_count(settings, program.frames)
    if workers == 1:
        for i in range(program.frames):
            yield _animation_job(program, i, settings)
        return
    ctx = multiprocessing.get_context("fork")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_ignore_sigint)
    try:
        futures = [pool.submit(_animation_job, program, i, settings)
                   for i in range(program.frames)]
        for fut in futures:
            yield fut.result()
    finally:
        # On Ctrl-C or an error, drop the frames not yet started; finished ones are complete
        # files (atomic writes), so --resume can pick up from there.
        pool.shutdown(wait=True, cancel_futures=True)


def _ignore_sigint() -> None:
    """Workers leave Ctrl-C to the parent, which stops the pool cleanly."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _collect(result: RenderResult, done: FrameDone,
             show: Callable[[np.ndarray], Path | None] | None) -> None:
    result.frames.append(done.result.image)
    result.written.extend(done.written)
    if done.result.dropped:
        result.dropped[done.result.index] = done.result.dropped
    for request in done.result.outputs:
        if isinstance(request.op, ops.Display) and show is not None:
            path = show(request.image)
            if path is not None:
                result.written.append(path)


def render(program: ops.Program, settings: RenderSettings,
           show: Callable[[np.ndarray], Path | None] | None = None,
           progress: Callable[[int, int], None] | None = None) -> RenderResult:
    """Render every frame; write stills, frames and the animation as the settings say."""
    result = RenderResult()
    if not program.animated:
        frame = render_frame(program, 0, settings)
        written = _write_saves(program, settings, frame) if settings.write_files else []
        _collect(result, FrameDone(frame, tuple(written)), show)
        return result
    for done in _frame_jobs(program, settings):
        _collect(result, done, show)
        if progress is not None:
            progress(done.result.index + 1, program.frames)
    if settings.write_files and settings.format != "frames":
        name = (program.basename or "frame") + ANIMATION_SUFFIX[settings.format]
        result.written.append(images.write_animation(
            result.frames, settings.output_dir / name, settings.format, settings.fps))
    return result


def preflight(program: ops.Program, settings: RenderSettings) -> None:
    """Check what only the engine can check before anything is drawn: mesh files load, the
    canvas size override is within limits. Raises ``CompileError`` pointing at the script."""
    from moviola.geometry.meshes import MeshError

    diags: list[Diagnostic] = []
    width, height = canvas_size(program, settings)
    if width * height > settings.limits.max_pixels:
        diags.append(Diagnostic(Severity.ERROR, f"canvas {width}x{height} is larger than the "
                                f"limit of {settings.limits.max_pixels} pixels",
                                hint="raise it with --max-pixels"))
    for op in program.ops:
        if isinstance(op, ops.Mesh):
            try:
                mesh_file(op.path, settings.limits.max_mesh_triangles)
            except MeshError as exc:
                diags.append(Diagnostic(Severity.ERROR, str(exc), op.span))
    if diags:
        sources = {}
        if program.source_path is not None:
            with contextlib.suppress(OSError):
                sources[program.source_path] = Path(program.source_path).read_text(
                    encoding="utf-8", errors="replace")
        raise CompileError(diags, sources)
