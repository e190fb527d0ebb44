"""The engine, animation pass 3: a program's frames, rendered on worker threads, as they come.

Input: a compiled ``Program``, ``RenderSettings`` and the render's ``Assets`` (its mesh and
image files, loaded by their contents).
Knows: that a frame is a pure function of (program, assets, frame index): fresh canvas, stack
and z-buffer each time. So frames can render on all cores (or a Dask cluster:
``moviola.cluster``) and give byte-identical output. It knows nothing of files: what is
written, and which frames are current already, is decided above it (``moviola.job``).
Output: ``frames()``, the rendered frames (index, image, outputs) in the order asked for;
``render_frame``, one frame.
"""

from __future__ import annotations

import functools
import itertools
import threading
import time
from collections import deque
from collections.abc import Generator, Iterator, Sequence
from dataclasses import replace

import numpy as np

from moviola.assets import Assets
from moviola.interpreter import Interpreter, OutputRequest
from moviola.program import ops
from moviola.record import Record, record
from moviola.render import camera, lighting
from moviola.render.canvas import Canvas
from moviola.renderers import renderer_for
from moviola.settings import RenderSettings
from moviola.stats import FrameStats


@record
class FrameResult(Record):
    """One finished frame: its pixels, what to write, what was left out, its statistics."""

    index: int
    image: np.ndarray
    outputs: tuple[OutputRequest, ...]
    dropped: int = 0  # triangles and segments not drawn: non-finite coordinates
    stats: FrameStats | None = None  # what was drawn, how long it took


def render_frame(program: ops.Program, index: int, settings: RenderSettings,
                 assets: Assets | None = None, canvas: Canvas | None = None) -> FrameResult:
    """Frame ``index``: ``draw`` with that frame's knob values (see there for ``canvas``)."""
    return draw(program, index, program.knobs.at(index), settings, assets, canvas)


def draw(program: ops.Program, index: int, knobs: dict[str, float], settings: RenderSettings,
         assets: Assets | None = None, canvas: Canvas | None = None) -> FrameResult:
    """Run every op once with the ``knobs`` values on a fresh canvas, stack and z-buffer
    (a frame is a pure function of them: what a frame cache or a cluster keys on).

    Given a ``canvas`` of the right size, it is cleared and drawn on instead of a new one
    (the frame loops reuse one, rather than allocate and page-fault a z-buffer per frame:
    the "canvas reused per thread" device of ``benchmarks/README.md``); the image returned
    is then that canvas's array, valid until the canvas is drawn on again.
    """
    started = time.perf_counter()
    width, height = settings.canvas(program)
    if canvas is None or (canvas.width, canvas.height, canvas.background) != (
            width, height, settings.background):
        canvas = Canvas(width, height, settings.background)
    else:
        canvas.clear()
    view = view_of(program, width, height)
    lights = lights_of(program)
    if settings.view is None:
        renderer = renderer_for(program, canvas, view, lights, settings)
        interpreter = Interpreter(renderer, settings.steps, assets)
    else:  # a stage of the pipeline instead of the picture
        from moviola.render.views import view_renderer

        renderer = viewer = view_renderer(settings.view, canvas, view, lights, program.source)
        interpreter = Interpreter(renderer, settings.steps, assets, on_op=viewer.at)
    # Overflow to inf/NaN is expected from hostile transforms: such primitives are counted
    # and skipped, so NumPy's warnings would only be noise.
    with np.errstate(all="ignore"):
        outputs = interpreter.run(program, knobs)
        renderer.finish()
    fill = renderer.fill_seconds
    stats = FrameStats.of(renderer.counts, time.perf_counter() - started - fill, fill)
    return FrameResult(index, canvas.image(), tuple(outputs), renderer.dropped, stats)


def view_of(program: ops.Program, width: int, height: int) -> camera.View:
    """The view of ``program`` on a ``width`` x ``height`` canvas."""
    return _view(program.camera, width, height, (program.width, program.height))


def lights_of(program: ops.Program) -> lighting.LightingScene:
    """The lights of ``program``, packed."""
    return _lighting(program.lights, program.ambient)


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


def _frames_on(program: ops.Program, indices: Sequence[int], settings: RenderSettings,
               assets: Assets, canvases: threading.local, canvas_reused_after: bool = True
               ) -> Iterator[FrameResult]:
    """Frames ``indices``, rendered on one canvas (``canvases.canvas``, one per thread for
    the whole run). Images drawn on it are copies, as it is drawn on again; the last one is
    not if ``canvas_reused_after`` is false."""
    canvas = getattr(canvases, "canvas", None) or Canvas(*settings.canvas(program),
                                                          settings.background)
    canvases.canvas = canvas
    for k, index in enumerate(indices):
        frame = render_frame(program, index, settings, assets, canvas)
        if canvas_reused_after or k + 1 < len(indices):
            frame = replace(frame, image=frame.image.copy())
        yield frame


def _chunk_job(program: ops.Program, indices: Sequence[int], settings: RenderSettings,
               assets: Assets, canvases: threading.local) -> list[FrameResult]:
    return list(_frames_on(program, indices, settings, assets, canvases))


def _chunks(indices: list[int], workers: int, frame_bytes: int) -> list[list[int]]:
    """Runs of a few frames per job: each reuses one canvas, and small runs keep the workers
    evenly busy to the end. Large frames go one at a time (a run's frames are held until it
    ends; a canvas of a megabyte or more costs little to clear against its drawing)."""
    size = 1 if frame_bytes >= 1 << 20 else max(1, min(4, len(indices) // (4 * workers)))
    return [indices[i:i + size] for i in range(0, len(indices), size)]


def frames(program: ops.Program, settings: RenderSettings, assets: Assets | None = None,
           order: Sequence[int] | None = None) -> Generator[FrameResult, None, None]:
    """Frames ``order`` (default: every frame, in order), each once, in that order,
    rendered serially or on worker threads (same bytes either way).

    Threads, not processes: the kernels release the GIL for nearly all of a frame, and
    threads share memory, so a finished frame costs nothing to hand back (a process pool
    pickled 750 kB per frame, and forking made every worker page-fault its copy-on-write
    heap). At most two runs of frames per worker are under way or waiting to be taken, so
    memory does not grow with the number of frames. Closing the generator early (Ctrl-C, an
    error) drops the frames not yet started and waits for the running ones.
    """
    order = list(range(program.frames)) if order is None else list(order)
    assets = {} if assets is None else assets
    workers = settings.workers_for(len(order))
    if workers == 1:
        yield from _frames_on(program, order, settings, assets, threading.local(),
                              canvas_reused_after=False)
        return
    from concurrent.futures import Future, ThreadPoolExecutor  # not imported for stills

    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="moviola-frame")
    try:
        canvases = threading.local()  # a canvas per worker thread, for this run only
        width, height = settings.canvas(program)
        chunks = iter(_chunks(order, workers, width * height * 3))
        jobs: deque[Future[list[FrameResult]]] = deque()
        for chunk in itertools.islice(chunks, 2 * workers):
            jobs.append(pool.submit(_chunk_job, program, chunk, settings, assets,
                                    canvases))
        while jobs:
            done = jobs.popleft().result()
            for chunk in itertools.islice(chunks, 1):
                jobs.append(pool.submit(_chunk_job, program, chunk, settings, assets,
                                        canvases))
            yield from done
    finally:
        pool.shutdown(wait=True, cancel_futures=True)



