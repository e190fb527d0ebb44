"""The writer: every file of one render, fed finished frames one at a time.

Input: the program, the settings, and finished frames (index, image, outputs) from
``engine.frames``, in the order ``Writer.order`` asked for.
Knows: where files go (``save`` paths, numbered in an animation; ``anim/NAME000.png``; the
animation ``NAME.gif`` …); the GIF's shared palette, built from the frames
``images.palette_indices`` picks (so it asks for those first) and each GIF frame encoded as its
difference from the frame before; the animation containers; that a frame reused from an earlier
run (``--resume``) has its files on disk already. With more than one worker, encoding and
writing run on its own threads (zlib, Pillow and the LZW kernel release the GIL) while the
engine renders; the bytes do not depend on the worker count.
Output: the paths written, by frame, and the animation's path.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from moviola import files, images
from moviola.program import ops
from moviola.settings import ANIMATION_SUFFIX, RenderSettings

if TYPE_CHECKING:
    from concurrent.futures import Future, ThreadPoolExecutor

    from moviola.engine import FrameResult


def frame_path(program: ops.Program, settings: RenderSettings, index: int) -> Path:
    """``anim/NAME000.png`` …, with more digits when there are more than 1000 frames."""
    name = program.basename or "frame"
    return settings.output_dir / "anim" / numbered(f"{name}.png", index, program.frames)


def numbered(path: str, index: int, frames: int) -> str:
    """In an animation ``save out.png`` writes ``out000.png``, ``out001.png``, …"""
    digits = max(3, len(str(frames - 1)))
    stem, dot, ext = path.rpartition(".")
    return f"{stem}{index:0{digits}d}{dot}{ext}" if dot else f"{path}{index:0{digits}d}"


def animation_path(program: ops.Program, settings: RenderSettings) -> Path | None:
    """``NAME.gif`` (or ``.png``, ``.webp``, ``.mp4``); None for a still or ``frames``."""
    if not program.animated or settings.format not in ANIMATION_SUFFIX:
        return None
    return settings.output_dir / ((program.basename or "frame")
                                  + ANIMATION_SUFFIX[settings.format])


class _Done:
    """A result computed at once, with the one method of a ``Future`` the writer uses."""

    def __init__(self, value: Any) -> None:
        self.value = value

    def result(self) -> Any:
        return self.value


class Writer:
    """The files of one render. ``add`` each frame (any order), then ``close``; or leave the
    ``with`` block early (Ctrl-C, an error): jobs not started are dropped, running ones finish
    (every write is atomic), and no animation file is written."""

    def __init__(self, program: ops.Program, settings: RenderSettings, workers: int = 1
                 ) -> None:
        self.program, self.settings = program, settings
        self.animation = animation_path(program, settings)
        self._pool: ThreadPoolExecutor | None = None
        if workers > 1:
            from concurrent.futures import ThreadPoolExecutor  # not imported for stills

            self._pool = ThreadPoolExecutor(workers, thread_name_prefix="moviola-write")
        self._jobs: deque[Future[Any]] = deque()  # on the pool, oldest first
        self._files: dict[int, Future[Any] | _Done] = {}
        self._images: dict[int, np.ndarray] = {}
        self._gif = _Gif(program.frames, settings.fps) if settings.format == "gif" else None

    @property
    def order(self) -> list[int]:
        """The order the writer wants frames in: for a GIF, its palette's frames first."""
        everything = range(self.program.frames)
        if self.animation is None or self._gif is None:
            return list(everything)
        first = list(self._gif.sample)
        return first + sorted(set(everything) - set(first))

    def __enter__(self) -> Writer:
        return self

    def __exit__(self, *exc: object) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)

    def add(self, frame: FrameResult) -> None:
        """Write the frame's files (none if it was reused) and keep it for the animation."""
        if not frame.reused:
            self._files[frame.index] = self._run(self._frame_files, frame)
        if self.animation is not None:
            self._images[frame.index] = frame.image
            if self._gif is not None and self._pool is not None:
                # On threads, while the engine renders; on one thread, all at the end (the
                # render's and the encoder's loops each stay warm in the caches).
                self._gif.start(self._images, self._run)
        while self._jobs and self._jobs[0].done():
            self._jobs.popleft().result()  # a failed write stops the render now

    def close(self) -> tuple[dict[int, tuple[Path, ...]], Path | None]:
        """Wait for every file; write the animation. Returns the paths by frame (in frame
        order) and the animation's path (None if there is none)."""
        written = {i: self._files[i].result() for i in sorted(self._files)}
        if self.animation is None:
            return written, None
        frames = [self._images[i] for i in range(self.program.frames)]
        self._place(self.animation)
        if self._gif is not None:
            self._gif.start(self._images, self._run)
            h, w, _ = frames[0].shape
            images.write_gif(self._gif.blocks(), self._gif.palette, w, h, self.animation,
                             self._root)
        else:
            images.write_animation(frames, self.animation, self.settings.format,
                                   self.settings.fps, self._root)
        return written, self.animation

    def _run(self, fn: Callable[..., Any], *args: Any) -> Future[Any] | _Done:
        if self._pool is None:
            return _Done(fn(*args))
        job = self._pool.submit(fn, *args)
        self._jobs.append(job)
        return job

    def _frame_files(self, frame: FrameResult) -> tuple[Path, ...]:
        """The frame's ``save`` files and, in an animation, its ``anim/`` frame file."""
        written = []
        for request in frame.outputs:
            if isinstance(request.op, ops.Save):
                rel = request.op.path
                if self.program.animated:
                    rel = numbered(rel, frame.index, self.program.frames)
                path = self._place(self.settings.output_dir / rel)
                written.append(images.write_image(request.image, path, self._root))
        if self.program.animated:
            path = self._place(frame_path(self.program, self.settings, frame.index))
            written.append(images.write_image(frame.image, path, self._root))
        return tuple(written)

    @property
    def _root(self) -> Path | None:
        """The folder every write is confined to as it creates (None: anywhere)."""
        return None if self.settings.allow_anywhere else self.settings.output_dir

    def _place(self, path: Path) -> Path:
        """``path``, checked to stay in the output folder (links resolved) unless the settings
        allow anywhere; preflight checked it before rendering, this is the last look."""
        if self.settings.allow_anywhere:
            return path
        return files.confined(self.settings.output_dir, path)


class _Gif:
    """A GIF as it is fed: the shared palette once its frames are in, then each frame's block
    (against the frame before it) as soon as both are there."""

    def __init__(self, frames: int, fps: float) -> None:
        self.sample = images.palette_indices(frames)
        self.fps = fps
        self.palette = b""
        self._blocks: list[Future[bytes] | _Done] = []

    def start(self, frames: dict[int, np.ndarray], run: Callable[..., Any]) -> None:
        """Start the blocks that can be encoded now (``frames`` holds every frame so far)."""
        if not self.palette:
            if any(i not in frames for i in self.sample):
                return
            self.palette = images.shared_palette([frames[i] for i in self.sample])
        while (i := len(self._blocks)) in frames:
            self._blocks.append(run(images.gif_frame, frames[i], self.palette, self.fps,
                                    frames.get(i - 1)))

    def blocks(self) -> list[bytes]:
        return [block.result() for block in self._blocks]
