"""The engine, animation pass 3: every frame of a program → canvases → files.

Input: a compiled ``Program`` and ``RenderSettings``.
Knows: that a frame is a pure function of (program, frame index) — fresh canvas, stack and
z-buffer each time — so frames can render on all cores and give byte-identical output; where
frames and animations are written; how ``save`` and ``display`` act.
Output: a ``RenderResult``: the frames as ``(H, W, 3) uint8`` arrays and the paths written.
"""

from __future__ import annotations

import contextlib
import os
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from moviola import images
from moviola.diagnostics import CompileError, Diagnostic, Severity
from moviola.interpreter import Interpreter, OutputRequest, mesh_file
from moviola.program import ops
from moviola.render import camera, lighting
from moviola.render.canvas import Canvas
from moviola.render.rasterizer import Rasterizer
from moviola.settings import RenderSettings

if TYPE_CHECKING:
    from concurrent.futures import Future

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


def render_frame(program: ops.Program, index: int, settings: RenderSettings,
                 canvas: Canvas | None = None) -> FrameResult:
    """Run every op once for frame ``index`` on a fresh canvas, stack and z-buffer.

    Given a ``canvas`` of the right size, it is cleared and drawn on instead of a new one
    (the frame loops reuse one: allocating and page-faulting a 2 MB z-buffer per frame costs
    a fifth of the render); the image returned is then that canvas's array, valid until the
    canvas is drawn on again.
    """
    width, height = canvas_size(program, settings)
    if canvas is None or (canvas.width, canvas.height) != (width, height):
        canvas = Canvas(width, height)
    else:
        canvas.clear()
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
    """A finished frame as a worker hands it back: its result (displays only), its files and,
    once the animation's palette is known, its GIF frame block."""

    result: FrameResult
    written: tuple[Path, ...]
    gif: bytes | None = None
    palette: bytes | None = None  # the palette ``gif`` indexes


def _animation_chunk(program: ops.Program, indices: list[int], settings: RenderSettings,
                     canvases: threading.local | None = None) -> list[FrameDone]:
    """Frames ``indices`` on one reused canvas (``canvases.canvas``, one per worker thread
    for the whole run): render (or, with resume, reload) and write the files."""
    canvas = getattr(canvases, "canvas", None) or Canvas(*canvas_size(program, settings))
    if canvases is not None:
        canvases.canvas = canvas
    out = []
    for index in indices:
        done = _render_job(program, index, settings, canvas)
        image = done.result.image.copy()  # the canvas is drawn on again
        out.append(replace(done, result=replace(done.result, image=image)))
    return out


def _gif_chunk(rendered: dict[int, Future[list[FrameDone]]], indices: list[int],
               palette: bytes, fps: float) -> list[bytes]:
    """The GIF blocks of frames ``indices`` (each against the frame before it) once their
    render jobs in ``rendered`` are done.

    Runs on the pool after every render job was submitted: those have all started by the
    time this one does (the queue is first in, first out), so waiting on them cannot
    deadlock.
    """
    def image(i: int) -> np.ndarray:
        return _find(rendered[i], i).result.image

    return [images.gif_frame(image(i), palette, fps, image(i - 1) if i else None)
            for i in indices]


def _find(future: Future[list[FrameDone]], index: int) -> FrameDone:
    return next(d for d in future.result() if d.result.index == index)


def _render_job(program: ops.Program, index: int, settings: RenderSettings,
                canvas: Canvas) -> FrameDone:
    path = frame_path(program, settings, index)
    if settings.resume and path.exists():
        image = _reload(path, canvas_size(program, settings))
        if image is not None:
            return FrameDone(FrameResult(index, image, ()), ())
    result = render_frame(program, index, settings, canvas)
    written = _write_saves(program, settings, result) if settings.write_files else []
    if settings.write_files:
        written.append(images.write_image(result.image, path))
    # Saved images are on disk already; only displays travel back to the parent.
    displays = tuple(r for r in result.outputs if isinstance(r.op, ops.Display))
    return FrameDone(replace(result, outputs=displays), tuple(written))


def _reload(path: Path, size: tuple[int, int]) -> np.ndarray | None:
    """A frame written by an earlier run, or None if it does not decode or has another size
    (then it is rendered again)."""
    from PIL import Image

    try:
        with Image.open(path) as im:
            image = np.asarray(im.convert("RGB"))
    except (OSError, SyntaxError, ValueError):  # Pillow's errors for broken files
        return None
    return image if image.shape[:2] == (size[1], size[0]) else None


def _worker_count(settings: RenderSettings, frames: int) -> int:
    if settings.workers is not None:
        return max(1, min(settings.workers, frames))
    return max(1, min(os.cpu_count() or 1, frames))


def _wants_gif(settings: RenderSettings) -> bool:
    return settings.write_files and settings.format == "gif"


def _chunks(indices: list[int], workers: int) -> list[list[int]]:
    """Runs of a few frames per job: each reuses one canvas, and small runs keep the workers
    evenly busy to the end."""
    size = max(1, min(4, len(indices) // (4 * workers)))
    return [indices[i:i + size] for i in range(0, len(indices), size)]


def _frame_jobs(program: ops.Program, settings: RenderSettings) -> Iterator[FrameDone]:
    """Frames in order, rendered serially or on worker threads (same bytes either way).

    Threads, not processes: the kernels, zlib and Pillow release the GIL for nearly all of
    a frame, and threads share memory, so a finished frame costs nothing to hand back (a
    process pool pickled 750 kB per frame, and forking made every worker page-fault its
    copy-on-write heap). For a GIF the frames its palette is built from render first; while
    the others render, the palette is computed, then the GIF blocks are encoded on the pool
    too, so the parent only joins them.
    """
    frames = program.frames
    workers = _worker_count(settings, frames)
    if workers == 1:
        yield from _animation_chunk(program, list(range(frames)), settings)
        return
    from concurrent.futures import ThreadPoolExecutor  # not imported for stills

    sample = list(images.palette_indices(frames)) if _wants_gif(settings) else []
    order = sample + sorted(set(range(frames)) - set(sample))
    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="moviola-frame")
    try:
        rendered: dict[int, Future[list[FrameDone]]] = {}
        canvases = threading.local()  # a canvas per worker thread, for this run only
        for chunk in _chunks(order, workers):
            future = pool.submit(_animation_chunk, program, chunk, settings, canvases)
            rendered.update({i: future for i in chunk})
        blocks: dict[int, tuple[Future[list[bytes]], int]] = {}
        palette = None
        if sample:
            palette = images.shared_palette([_find(rendered[i], i).result.image
                                             for i in sample])
            for chunk in _chunks(list(range(frames)), workers):
                future_gif = pool.submit(_gif_chunk, rendered, chunk, palette, settings.fps)
                blocks.update({i: (future_gif, k) for k, i in enumerate(chunk)})
        for i in range(frames):
            done = _find(rendered[i], i)
            if palette is not None:
                future_gif, k = blocks[i]
                done = replace(done, gif=future_gif.result()[k], palette=palette)
            yield done
    finally:
        # On Ctrl-C or an error, drop the frames not yet started and let the running ones
        # finish: finished frames are complete files (atomic writes) for --resume.
        pool.shutdown(wait=True, cancel_futures=True)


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
    gif_frames: list[bytes] = []
    palette = b""
    for done in _frame_jobs(program, settings):
        _collect(result, done, show)
        if done.gif is not None and done.palette is not None:
            gif_frames.append(done.gif)
            palette = done.palette
        if progress is not None:
            progress(done.result.index + 1, program.frames)
    if settings.write_files and settings.format != "frames":
        name = (program.basename or "frame") + ANIMATION_SUFFIX[settings.format]
        if len(gif_frames) == program.frames:  # encoded on the pool: only join them
            h, w, _ = result.frames[0].shape
            with images.atomic_open(settings.output_dir / name) as fh:
                fh.write(images.gif_file(gif_frames, palette, w, h))
            result.written.append(settings.output_dir / name)
        else:
            result.written.append(images.write_animation(
                result.frames, settings.output_dir / name, settings.format, settings.fps))
    return result


def preflight(program: ops.Program, settings: RenderSettings) -> None:
    """Check what only the engine can check before anything is drawn: mesh files load, the
    canvas size override and the animation's memory are within limits. Raises
    ``CompileError`` pointing at the script."""
    from moviola.geometry.meshes import MeshError

    diags: list[Diagnostic] = []
    width, height = canvas_size(program, settings)
    if width * height > settings.limits.max_pixels:
        diags.append(Diagnostic(Severity.ERROR, f"canvas {width}x{height} is larger than the "
                                f"limit of {settings.limits.max_pixels} pixels",
                                hint="raise it with --max-pixels"))
    gib = program.frames * width * height * 3 / 2**30
    if program.animated and gib > settings.limits.max_animation_gib:
        diags.append(Diagnostic(
            Severity.ERROR, f"{program.frames} frames of {width}x{height} need {gib:.1f} GiB "
            f"of memory, more than the limit of {settings.limits.max_animation_gib:g} GiB",
            hint="render fewer frames or a smaller canvas, or raise it with "
                 "--max-animation-gib"))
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
