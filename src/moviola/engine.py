"""The engine, animation pass 3: a program's frames, rendered on worker threads, as they come.

Input: a compiled ``Program`` and ``RenderSettings`` (and, for a cluster, its address).
Knows: that a frame is a pure function of (program, frame index) — fresh canvas, stack and
z-buffer each time — so frames can render on all cores (or a Dask cluster:
``moviola.cluster``) and give byte-identical output; which frames of the range need
rendering (those whose frame file does not hold their key: ``moviola.keys``; all with
``force``); how ``display`` acts. Files are the writer's (``moviola.output``): ``render``
feeds it each frame as it finishes, so nothing grows with the number of frames.
Output: ``frames()``, the rendered frames (index, image, outputs); ``render()``, a
``RenderResult``: the frames (read back from their files when there are files), the paths
written, the frames kept from an earlier run.
"""

from __future__ import annotations

import contextlib
import functools
import itertools
import os
import threading
import time
from collections import deque
from collections.abc import Callable, Generator, Iterator, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from moviola import keys, output
from moviola.animation import FrameImages, read_png
from moviola.interpreter import Interpreter, OutputRequest
from moviola.output import frame_path
from moviola.program import ops
from moviola.render import camera, lighting
from moviola.render.canvas import Canvas
from moviola.renderers import renderer_for
from moviola.settings import RenderSettings
from moviola.stats import FrameStats


class RenderError(Exception):
    """The render stopped for a reason outside the script: the cluster went away, or a
    frame failed on it as often as it may (the message says which and why)."""


@dataclass(frozen=True)
class FrameResult:
    """One finished frame: its pixels, what to write, what was left out, its statistics."""

    index: int
    image: np.ndarray
    outputs: tuple[OutputRequest, ...]
    dropped: int = 0  # triangles and segments not drawn: non-finite coordinates
    stats: FrameStats | None = None  # what was drawn, how long it took


@dataclass
class RenderResult:
    """``frames[k]`` is frame ``indices[k]``: from memory, or read back from its frame file
    when the render wrote one (so a long animation is not held in memory)."""

    frames: Sequence[np.ndarray] = field(default_factory=list)
    written: list[Path] = field(default_factory=list)
    dropped: dict[int, int] = field(default_factory=dict)  # frame → primitives not drawn
    indices: list[int] = field(default_factory=list)  # the frames of the range
    reused: list[int] = field(default_factory=list)  # current on disk: not rendered again
    notes: list[str] = field(default_factory=list)  # what the user should know (no GIF …)
    stats: dict[int, FrameStats] = field(default_factory=dict)  # the frames rendered here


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
    started = time.perf_counter()
    width, height = canvas_size(program, settings)
    if canvas is None or (canvas.width, canvas.height, canvas.background) != (
            width, height, settings.background):
        canvas = Canvas(width, height, settings.background)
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
    fill = renderer.fill_seconds
    stats = FrameStats.of(renderer.counts, time.perf_counter() - started - fill, fill)
    return FrameResult(index, canvas.image(), tuple(outputs), renderer.dropped, stats)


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
               canvases: threading.local, canvas_reused_after: bool = True
               ) -> Iterator[FrameResult]:
    """Frames ``indices``, rendered on one canvas (``canvases.canvas``, one per thread for
    the whole run). Images drawn on it are copies, as it is drawn on again; the last one is
    not if ``canvas_reused_after`` is false."""
    canvas = getattr(canvases, "canvas", None) or Canvas(*canvas_size(program, settings),
                                                          settings.background)
    canvases.canvas = canvas
    for k, index in enumerate(indices):
        frame = render_frame(program, index, settings, canvas)
        if canvas_reused_after or k + 1 < len(indices):
            frame = replace(frame, image=frame.image.copy())
        yield frame


def _chunk_job(program: ops.Program, indices: Sequence[int], settings: RenderSettings,
               canvases: threading.local) -> list[FrameResult]:
    return list(_frames_on(program, indices, settings, canvases))


def worker_count(settings: RenderSettings, frames: int) -> int:
    if settings.workers is not None:
        return max(1, min(settings.workers, frames))
    return max(1, min(os.cpu_count() or 1, frames))


def _chunks(indices: list[int], workers: int, frame_bytes: int) -> list[list[int]]:
    """Runs of a few frames per job: each reuses one canvas, and small runs keep the workers
    evenly busy to the end. Large frames go one at a time (a run's frames are held until it
    ends; a canvas of a megabyte or more costs little to clear against its drawing)."""
    size = 1 if frame_bytes >= 1 << 20 else max(1, min(4, len(indices) // (4 * workers)))
    return [indices[i:i + size] for i in range(0, len(indices), size)]


def frames(program: ops.Program, settings: RenderSettings,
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
    workers = worker_count(settings, len(order))
    if workers == 1:
        yield from _frames_on(program, order, settings, threading.local(),
                              canvas_reused_after=False)
        return
    from concurrent.futures import Future, ThreadPoolExecutor  # not imported for stills

    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="moviola-frame")
    try:
        canvases = threading.local()  # a canvas per worker thread, for this run only
        width, height = canvas_size(program, settings)
        chunks = iter(_chunks(order, workers, width * height * 3))
        jobs: deque[Future[list[FrameResult]]] = deque()
        for chunk in itertools.islice(chunks, 2 * workers):
            jobs.append(pool.submit(_chunk_job, program, chunk, settings, canvases))
        while jobs:
            done = jobs.popleft().result()
            for chunk in itertools.islice(chunks, 1):
                jobs.append(pool.submit(_chunk_job, program, chunk, settings, canvases))
            yield from done
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def frame_indices(program: ops.Program, settings: RenderSettings) -> list[int]:
    """The frames this render is for: ``settings.frame_range`` within the animation."""
    if settings.frame_range is None:
        return list(range(program.frames))
    start, stop = settings.frame_range
    return list(range(max(0, start), min(stop, program.frames)))


def render(program: ops.Program, settings: RenderSettings,
           show: Callable[[np.ndarray], Path | None] | None = None,
           progress: Callable[[int, int], None] | None = None,
           cluster: object | None = None, shared_dir: Path | None = None) -> RenderResult:
    """Render the frames of the range whose files are not current (all with ``force``),
    feeding the writer (if the settings write files) and ``show`` (each ``display``, in
    frame order). ``cluster``: a Dask scheduler's address, ``local:N`` or a
    ``distributed.Client``: an animation's frames then render there (``moviola.cluster``);
    ``shared_dir``: the output folder as the workers see it, to write frame files there."""
    indices = frame_indices(program, settings)
    on_disk = settings.write_files and program.animated
    frame_keys = keys.frame_keys(program, settings) if on_disk else None
    current: set[int] = set()
    if frame_keys is not None:
        whole = output.animation_path(program, settings) is not None
        current = keys.current_frames(program, settings, frame_keys, set(
            range(program.frames) if whole else indices) - set(
            indices if settings.force else ()))
    todo = [i for i in indices if i not in current]
    result = RenderResult(indices=indices, reused=[i for i in indices if i in current])
    kept: dict[int, np.ndarray] = {}
    by_frame: dict[int, tuple[Path, ...]] = {}
    shown: dict[int, list[Path]] = {}
    animation = None
    with contextlib.ExitStack() as stack:
        writer = None
        if settings.write_files:
            # On a cluster this machine only writes: its threads encode and write files.
            threads = worker_count(settings if cluster is None else replace(
                settings, workers=None), len(todo))
            writer = stack.enter_context(output.Writer(
                program, settings, threads, frame_keys, current, todo))
            if writer.missing:
                result.notes.append(_no_animation(program, settings, writer.missing))
            if writer.animation_kept:
                result.notes.append(f"{output.animation_path(program, settings)} is current: "
                                    "kept")
        order = writer.order(todo) if writer is not None else todo
        stream = stack.enter_context(contextlib.closing(
            _stream(program, settings, order, frame_keys, cluster, shared_dir)))
        displays = _Displays(todo, show)
        done = len(result.reused)
        for frame in stream:
            if isinstance(frame, output.EncodedFrame):
                if writer is not None:
                    writer.add_encoded(frame)
                displays.add(frame.index, [read_png(d) for d in frame.displays])
            else:
                if writer is not None:
                    writer.add(frame)
                if not on_disk:
                    kept[frame.index] = frame.image
                displays.add(frame.index, [r.image for r in frame.outputs
                                           if isinstance(r.op, ops.Display)])
            if frame.dropped:
                result.dropped[frame.index] = frame.dropped
            if isinstance(frame, FrameResult) and frame.stats is not None:
                result.stats[frame.index] = frame.stats
            shown.update(displays.flush())
            done += 1
            if progress is not None and program.animated:
                progress(done, len(indices))
        if writer is not None:
            by_frame, animation = writer.close()
            result.stats = {i: replace(s, write_seconds=writer.seconds.get(i, 0.0))
                            for i, s in sorted(result.stats.items())}
    for i in todo:
        result.written.extend([*by_frame.get(i, ()), *shown.get(i, ())])
    if animation is not None:
        result.written.append(animation)
    result.frames = FrameImages(indices, kept, functools.partial(frame_path, program, settings)
                                if on_disk else None)
    return result


def _stream(program: ops.Program, settings: RenderSettings, order: list[int],
            frame_keys: Sequence[str] | None, cluster: object | None,
            shared_dir: Path | None
            ) -> Generator[FrameResult | output.EncodedFrame, None, None]:
    """The frames of ``order`` as they finish: here, or on the cluster (an animation's)."""
    if cluster is None or not program.animated or not settings.write_files or not order:
        yield from frames(program, settings, order)
        return
    from moviola import cluster as dask_cluster

    yield from dask_cluster.frames(program, settings, order, frame_keys, cluster, shared_dir)


class _Displays:
    """The ``display`` images of the frames, shown in frame order as the frames come."""

    def __init__(self, indices: Sequence[int], show: Callable[[np.ndarray], Path | None] | None
                 ) -> None:
        self._order, self._next, self._show = sorted(indices), 0, show
        self._waiting: dict[int, list[np.ndarray]] = {}

    def add(self, index: int, images: list[np.ndarray]) -> None:
        self._waiting[index] = images if self._show is not None else []

    def flush(self) -> dict[int, list[Path]]:
        """Show the frames now in order; the files the displays wrote, by frame."""
        shown: dict[int, list[Path]] = {}
        while self._next < len(self._order) and self._order[self._next] in self._waiting:
            index = self._order[self._next]
            paths = [self._show(image) for image in self._waiting.pop(index)
                     ] if self._show is not None else []
            shown[index] = [p for p in paths if p is not None]
            self._next += 1
        return shown


def _no_animation(program: ops.Program, settings: RenderSettings, missing: list[int]) -> str:
    path = output.animation_path(program, settings)
    return (f"{path} not written: {len(missing)} of its {program.frames} frames (first: "
            f"{missing[0]}) are not rendered yet; render them (frames already current are "
            "kept) and it is")
