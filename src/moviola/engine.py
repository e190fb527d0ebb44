"""The engine, animation pass 3: a program's frames, rendered on worker threads, in order.

Input: a compiled ``Program`` and ``RenderSettings``.
Knows: that a frame is a pure function of (program, frame index) — fresh canvas, stack and
z-buffer each time — so frames can render on all cores and give byte-identical output; where
a frame may be reused instead of rendered (``reused_frame``: ``--resume`` today); how
``display`` acts. Files are the writer's (``moviola.output``): ``render`` feeds it.
Output: ``frames()``, the finished frames (index, image, outputs); ``render()``, a
``RenderResult``: the frames as ``(H, W, 3) uint8`` arrays and the paths written.
"""

from __future__ import annotations

import contextlib
import functools
import importlib.util
import os
import threading
from collections.abc import Callable, Generator, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from moviola import files, output
from moviola.diagnostics import CompileError, Diagnostic, Severity, Span
from moviola.interpreter import Interpreter, OutputRequest, mesh_file
from moviola.output import frame_path
from moviola.program import ops
from moviola.render import camera, lighting
from moviola.render.canvas import Canvas
from moviola.renderers import renderer_for
from moviola.settings import RenderSettings


@dataclass(frozen=True)
class FrameResult:
    index: int
    image: np.ndarray
    outputs: tuple[OutputRequest, ...]
    dropped: int = 0  # triangles and segments not drawn: non-finite coordinates
    reused: bool = False  # from an earlier run (its files exist), not rendered


@dataclass
class RenderResult:
    frames: list[np.ndarray] = field(default_factory=list)
    written: list[Path] = field(default_factory=list)
    dropped: dict[int, int] = field(default_factory=dict)  # frame → primitives not drawn


def canvas_size(program: ops.Program, settings: RenderSettings) -> tuple[int, int]:
    """``--size`` if given, else the script's ``screen`` times ``settings.scale``."""
    if settings.size is not None:
        return settings.size
    return (max(1, round(program.width * settings.scale)),
            max(1, round(program.height * settings.scale)))


def render_frame(program: ops.Program, index: int, settings: RenderSettings,
                 canvas: Canvas | None = None) -> FrameResult:
    """Frame ``index``: ``draw`` with that frame's knob values (see there for ``canvas``)."""
    return draw(program, index, program.knobs.at(index), settings, canvas)


def draw(program: ops.Program, index: int, knobs: dict[str, float], settings: RenderSettings,
         canvas: Canvas | None = None) -> FrameResult:
    """Run every op once with the ``knobs`` values on a fresh canvas, stack and z-buffer
    (a frame is a pure function of them: what a frame cache or a cluster keys on).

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
    view = _view(program.camera, width, height, (program.width, program.height))
    lights = _lighting(program.lights, program.ambient)
    if settings.write_files and (program.rayfiles or settings.format == "pov"):
        from moviola.export import pov  # the frame as a POV-Ray scene, beside its image

        pov.write_frame(program, index, knobs, settings, view, lights)
    renderer = renderer_for(program, canvas, view, lights, settings)
    interpreter = Interpreter(renderer, settings.steps, settings.limits.max_mesh_triangles)
    # Overflow to inf/NaN is expected from hostile transforms: such primitives are counted
    # and skipped, so NumPy's warnings would only be noise.
    with np.errstate(all="ignore"):
        outputs = interpreter.run(program, knobs)
        renderer.finish()
    return FrameResult(index, canvas.image(), tuple(outputs), renderer.dropped)


@functools.lru_cache(maxsize=8)
def _view(cam: ops.Camera | None, width: int, height: int, script: tuple[int, int]
          ) -> camera.View:
    """The view of a program on a ``width`` x ``height`` canvas, framed as its ``screen``
    (``script``) is; made once, not once per frame (a perspective view costs a quarter of a
    millisecond: a sizeable part of a small frame)."""
    return camera.orthographic(width, height, script) if cam is None else camera.perspective(
        cam, width, height, script)


@functools.lru_cache(maxsize=8)
def _lighting(lights: tuple[ops.Light, ...], ambient: ops.Vec3) -> lighting.LightingScene:
    """The lights of a program packed once (shared by every frame, so read-only)."""
    scene = lighting.scene_from(lights, ambient)
    scene.ambient.flags.writeable = scene.lights.flags.writeable = False
    return scene


def reused_frame(program: ops.Program, settings: RenderSettings, index: int
                 ) -> FrameResult | None:
    """Frame ``index`` without rendering it, if it may be had so: with ``--resume``, the frame
    file an earlier run wrote, if it decodes and has this size. The one place frames are
    looked up (a frame cache plugs in here); None: render it."""
    if not settings.resume:
        return None
    image = _reload(frame_path(program, settings, index), canvas_size(program, settings))
    return None if image is None else FrameResult(index, image, (), reused=True)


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


def _frames_on(program: ops.Program, indices: Sequence[int], settings: RenderSettings,
               canvases: threading.local, canvas_reused_after: bool = True
               ) -> Iterator[FrameResult]:
    """Frames ``indices``, reused or rendered on one canvas (``canvases.canvas``, one per
    thread for the whole run). Images drawn on it are copies, as it is drawn on again;
    the last one is not if ``canvas_reused_after`` is false."""
    canvas = getattr(canvases, "canvas", None) or Canvas(*canvas_size(program, settings))
    canvases.canvas = canvas
    for k, index in enumerate(indices):
        frame = reused_frame(program, settings, index)
        if frame is None:
            frame = render_frame(program, index, settings, canvas)
            if canvas_reused_after or k + 1 < len(indices):
                frame = FrameResult(frame.index, frame.image.copy(), frame.outputs,
                                    frame.dropped)
        yield frame


def _chunk_job(program: ops.Program, indices: Sequence[int], settings: RenderSettings,
               canvases: threading.local) -> list[FrameResult]:
    return list(_frames_on(program, indices, settings, canvases))


def _worker_count(settings: RenderSettings, frames: int) -> int:
    if settings.workers is not None:
        return max(1, min(settings.workers, frames))
    return max(1, min(os.cpu_count() or 1, frames))


def _chunks(indices: list[int], workers: int) -> list[list[int]]:
    """Runs of a few frames per job: each reuses one canvas, and small runs keep the workers
    evenly busy to the end."""
    size = max(1, min(4, len(indices) // (4 * workers)))
    return [indices[i:i + size] for i in range(0, len(indices), size)]


def frames(program: ops.Program, settings: RenderSettings,
           order: Sequence[int] | None = None) -> Generator[FrameResult, None, None]:
    """Every frame of ``program`` once, in ``order`` (default: frame order), rendered
    serially or on worker threads (same bytes either way).

    Threads, not processes: the kernels release the GIL for nearly all of a frame, and
    threads share memory, so a finished frame costs nothing to hand back (a process pool
    pickled 750 kB per frame, and forking made every worker page-fault its copy-on-write
    heap). Closing the generator early (Ctrl-C, an error) drops the frames not yet started
    and waits for the running ones.
    """
    order = list(range(program.frames)) if order is None else list(order)
    workers = _worker_count(settings, len(order))
    if workers == 1:
        yield from _frames_on(program, order, settings, threading.local(),
                              canvas_reused_after=False)
        return
    from concurrent.futures import ThreadPoolExecutor  # not imported for stills

    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="moviola-frame")
    try:
        canvases = threading.local()  # a canvas per worker thread, for this run only
        jobs = [pool.submit(_chunk_job, program, chunk, settings, canvases)
                for chunk in _chunks(order, workers)]
        for job in jobs:
            yield from job.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def render(program: ops.Program, settings: RenderSettings,
           show: Callable[[np.ndarray], Path | None] | None = None,
           progress: Callable[[int, int], None] | None = None) -> RenderResult:
    """Render every frame, feeding the writer (if the settings write files) and ``show``
    (each ``display``, in frame order)."""
    result = RenderResult()
    writer = None
    shown: dict[int, list[Path]] = {}
    with contextlib.ExitStack() as stack:
        if settings.write_files:
            workers = _worker_count(settings, program.frames)
            writer = stack.enter_context(output.Writer(program, settings, workers))
        stream = stack.enter_context(contextlib.closing(
            frames(program, settings, writer.order if writer is not None else None)))
        waiting: dict[int, FrameResult] = {}
        for frame in stream:
            if writer is not None:
                writer.add(frame)
            waiting[frame.index] = frame
            while (i := len(result.frames)) in waiting:  # displays go in frame order
                shown[i] = _collect(result, waiting.pop(i), show)
                if progress is not None and program.animated:
                    progress(i + 1, program.frames)
        files, animation = writer.close() if writer is not None else ({}, None)
    for i in range(program.frames):
        result.written.extend([*files.get(i, ()), *shown.get(i, ())])
    if animation is not None:
        result.written.append(animation)
    return result


def _collect(result: RenderResult, frame: FrameResult,
             show: Callable[[np.ndarray], Path | None] | None) -> list[Path]:
    """Keep ``frame`` in ``result``; show its displays; the files they wrote."""
    result.frames.append(frame.image)
    if frame.dropped:
        result.dropped[frame.index] = frame.dropped
    written = []
    for request in frame.outputs:
        if isinstance(request.op, ops.Display) and show is not None:
            path = show(request.image)
            if path is not None:
                written.append(path)
    return written


def _wants_mp4(program: ops.Program, settings: RenderSettings) -> bool:
    return program.animated and settings.write_files and settings.format == "mp4"


def _escapes(program: ops.Program, settings: RenderSettings) -> list[Diagnostic]:
    """The output paths that would leave the output folder through a symbolic link, or
    replace a link (the compiler refused ``..`` and absolute paths already)."""
    paths: list[tuple[Path, Span | None]] = []
    for op in program.ops:
        if isinstance(op, ops.Save):
            rel = output.numbered(op.path, 0, program.frames) if program.animated else op.path
            paths.append((settings.output_dir / rel, op.span))
    if program.animated:
        paths.append((frame_path(program, settings, 0), None))
        animation = output.animation_path(program, settings)
        if animation is not None:
            paths.append((animation, None))
    out = []
    for path, span in paths:
        try:
            files.confined(settings.output_dir, path)
        except files.EscapeError as exc:
            out.append(Diagnostic(Severity.ERROR, str(exc), span,
                                  "--allow-anywhere lifts this"))
        except OSError as exc:  # a name the system refuses (too long, a loop of links)
            out.append(Diagnostic(Severity.ERROR, f"cannot write '{path}': "
                                  f"{exc.strerror or exc}", span))
    return out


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
    if settings.write_files and not settings.allow_anywhere:
        diags.extend(_escapes(program, settings))
    if _wants_mp4(program, settings) and importlib.util.find_spec("imageio_ffmpeg") is None:
        diags.append(Diagnostic(Severity.ERROR, "MP4 output needs the mp4 extra (imageio-ffmpeg)",
                                hint="install it: pip install -e '.[mp4]' in a checkout, or "
                                     "pip install 'moviola[mp4]'; or choose --format gif"))
    if diags:
        sources = {}
        if program.source_path is not None:
            with contextlib.suppress(OSError):
                sources[program.source_path] = Path(program.source_path).read_text(
                    encoding="utf-8", errors="replace")
        raise CompileError(diags, sources)
