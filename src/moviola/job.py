"""A render job: a compiled program's frames, from the engine or a cluster, fed to the writer.

Input: a compiled ``Program``, ``RenderSettings``, the ``Assets`` it draws from (loaded by
``preflight.check``), and where ``display`` shows (``show``) and progress goes.
Knows: which frames of the range need rendering (those whose frame file does not hold their
key: ``output.keys``; all with ``force``); that the writer (``output.writer``) takes each
frame as it finishes, so nothing grows with the number of frames; that an animation's frames
may render on a Dask cluster (``moviola.cluster``), which sends them back as files; that
``display`` shows frames in frame order.
Output: ``render()``, a ``RenderResult``: the frames (read back from their files when there
are files), the paths written, the frames kept from an earlier run.
"""

from __future__ import annotations

import contextlib
import functools
from collections.abc import Callable, Generator, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from moviola import engine
from moviola.assets import Assets
from moviola.engine import FrameResult
from moviola.output import keys, paths
from moviola.output.animation import FrameImages, read_png
from moviola.output.writer import EncodedFrame, Writer
from moviola.program import ops
from moviola.settings import RenderSettings
from moviola.stats import FrameStats

Show = Callable[[np.ndarray], Path | None]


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


def render(program: ops.Program, settings: RenderSettings, assets: Assets,
           show: Show | None = None, progress: Callable[[int, int], None] | None = None,
           cluster: object | None = None, shared_dir: Path | None = None) -> RenderResult:
    """Render the frames of the range whose files are not current (all with ``force``),
    feeding the writer (if the settings write files) and ``show`` (each ``display``, in
    frame order). ``cluster``: a Dask scheduler's address, ``local:N`` or a
    ``distributed.Client``: an animation's frames then render there (``moviola.cluster``);
    ``shared_dir``: the output folder as the workers see it, to write frame files there."""
    indices = settings.frames_of(program)
    on_disk = settings.write_files and program.animated
    frame_keys = keys.frame_keys(program, settings, assets) if on_disk else None
    current = _current(program, settings, frame_keys, indices)
    todo = [i for i in indices if i not in current]
    result = RenderResult(indices=indices, reused=[i for i in indices if i in current])
    kept: dict[int, np.ndarray] = {}
    with contextlib.ExitStack() as stack:
        writer = _writer(program, settings, assets, frame_keys, current, todo, cluster,
                         result, stack)
        order = writer.order(todo) if writer is not None else todo
        stream = stack.enter_context(contextlib.closing(_stream(
            program, settings, assets, order, frame_keys, cluster, shared_dir)))
        shown = _feed(program, stream, writer, kept if not on_disk else None,
                      _Displays(todo, show), result, progress)
        by_frame, animation = writer.close() if writer is not None else ({}, None)
        if writer is not None:
            result.stats = {i: replace(s, write_seconds=writer.seconds.get(i, 0.0))
                            for i, s in sorted(result.stats.items())}
    for i in todo:
        result.written.extend([*by_frame.get(i, ()), *shown.get(i, ())])
    if writer is not None:
        result.written.extend(writer.scenes)
    if animation is not None:
        result.written.append(animation)
    result.frames = FrameImages(indices, kept, functools.partial(
        paths.frame_path, program, settings) if on_disk else None)
    return result


def _current(program: ops.Program, settings: RenderSettings,
             frame_keys: Sequence[str] | None, indices: list[int]) -> set[int]:
    """The frames whose files on disk hold their keys (none with ``force`` but those outside
    the range that the animation file needs)."""
    if frame_keys is None:
        return set()
    whole = paths.animation_path(program, settings) is not None
    wanted = set(range(program.frames) if whole else indices)
    return keys.current_frames(program, settings, frame_keys,
                               wanted - set(indices if settings.force else ()))


def _writer(program: ops.Program, settings: RenderSettings, assets: Assets,
            frame_keys: Sequence[str] | None, current: set[int], todo: list[int],
            cluster: object | None, result: RenderResult, stack: contextlib.ExitStack
            ) -> Writer | None:
    """The writer of this render (None when it writes no files), its notes in ``result``."""
    if not settings.write_files:
        return None
    # On a cluster this machine only writes: its threads encode and write files.
    threads = (settings if cluster is None else replace(settings, workers=None)).workers_for(
        len(todo))
    writer = stack.enter_context(Writer(program, settings, assets, threads, frame_keys,
                                        current, todo))
    if writer.missing:
        result.notes.append(_no_animation(program, settings, writer.missing))
    if writer.animation_kept:
        result.notes.append(f"{paths.animation_path(program, settings)} is current: kept")
    return writer


def _feed(program: ops.Program, stream: Generator[FrameResult | EncodedFrame, None, None],
          writer: Writer | None, kept: dict[int, np.ndarray] | None, displays: _Displays,
          result: RenderResult, progress: Callable[[int, int], None] | None
          ) -> dict[int, list[Path]]:
    """Each frame of ``stream`` to the writer, the displays and ``kept`` (when the frames
    are held in memory); the files the displays wrote, by frame."""
    shown: dict[int, list[Path]] = {}
    done = len(result.reused)
    for frame in stream:
        if isinstance(frame, EncodedFrame):
            if writer is not None:
                writer.add_encoded(frame)
            displays.add(frame.index, [read_png(d) for d in frame.displays])
        else:
            if writer is not None:
                writer.add(frame)
            if kept is not None:
                kept[frame.index] = frame.image
            displays.add(frame.index, [r.image for r in frame.outputs
                                       if isinstance(r.op, ops.Display)])
            if frame.stats is not None:
                result.stats[frame.index] = frame.stats
        if frame.dropped:
            result.dropped[frame.index] = frame.dropped
        shown.update(displays.flush())
        done += 1
        if progress is not None and program.animated:
            progress(done, len(result.indices))
    return shown


def _stream(program: ops.Program, settings: RenderSettings, assets: Assets, order: list[int],
            frame_keys: Sequence[str] | None, cluster: object | None,
            shared_dir: Path | None) -> Generator[FrameResult | EncodedFrame, None, None]:
    """The frames of ``order`` as they finish: here, or on the cluster (an animation's)."""
    if cluster is None or not program.animated or not settings.write_files or not order:
        yield from engine.frames(program, settings, assets, order)
        return
    from moviola import cluster as dask_cluster

    yield from dask_cluster.frames(program, settings, assets, order, frame_keys, cluster,
                                   shared_dir)


class _Displays:
    """The ``display`` images of the frames, shown in frame order as the frames come."""

    def __init__(self, indices: Sequence[int], show: Show | None) -> None:
        self._order, self._next, self._show = sorted(indices), 0, show
        self._waiting: dict[int, list[np.ndarray]] = {}

    def add(self, index: int, images: list[np.ndarray]) -> None:
        self._waiting[index] = images if self._show is not None else []

    def flush(self) -> dict[int, list[Path]]:
        """Show the frames now in order; the files the displays wrote, by frame."""
        shown: dict[int, list[Path]] = {}
        while self._next < len(self._order) and self._order[self._next] in self._waiting:
            index = self._order[self._next]
            written = [self._show(image) for image in self._waiting.pop(index)
                       ] if self._show is not None else []
            shown[index] = [p for p in written if p is not None]
            self._next += 1
        return shown


def _no_animation(program: ops.Program, settings: RenderSettings, missing: list[int]) -> str:
    path = paths.animation_path(program, settings)
    return (f"{path} not written: {len(missing)} of its {program.frames} frames (first: "
            f"{missing[0]}) are not rendered yet; render them (frames already current are "
            "kept) and it is")
