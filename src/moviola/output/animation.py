"""The animation file, encoded as frames come, holding only what it needs next.

Input: frames by index as they finish (in any order; their pixels, or only the news that
their frame file is written), and where to read a frame back from (its frame file).
Knows: the GIF's shared palette (from the frames ``images.palette_indices`` picks, each cut
down as it arrives: ``images.palette_step``; its median cut a job on the writer's threads, as
the frames' files are), each GIF frame encoded as its difference from
the one before and appended to the file as soon as both are there; that frames arriving
ahead of the encoder are held up to ``HELD_BYTES`` and past it read back from their files
when their turn comes (PNG is lossless: same bytes). APNG and WebP go through Pillow at the
end, which keeps every frame it is given; MP4 is streamed.
Output: the animation file, written atomically; ``FrameImages``, frames read back lazily.
"""

from __future__ import annotations

import contextlib
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, overload

import numpy as np

from moviola.output import files, images
from moviola.program import ops
from moviola.settings import RenderSettings

# Frames that arrive ahead of the GIF encoder are held up to this many bytes (85 frames of
# 500x500, 5 of 2048x2048); past it they are read back from their files in their turn.
HELD_BYTES = 64 << 20


def read_frame(path: Path) -> np.ndarray:
    """The pixels of a frame file (or any still Pillow reads), ``(H, W, 3) uint8``."""
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def read_png(data: bytes) -> np.ndarray:
    """The pixels of PNG bytes (a ``display`` a cluster worker sent back)."""
    import io

    return read_frame(io.BytesIO(data))  # type: ignore[arg-type]


class FrameImages(Sequence[np.ndarray]):
    """Frames ``indices`` as a sequence: those in ``kept`` from memory, the others read back
    from their files (``path_of``) each time they are asked for."""

    def __init__(self, indices: Sequence[int], kept: dict[int, np.ndarray],
                 path_of: Callable[[int], Path] | None) -> None:
        self.indices, self._kept, self._path_of = list(indices), kept, path_of

    def __len__(self) -> int:
        return len(self.indices)

    @overload
    def __getitem__(self, i: int) -> np.ndarray: ...
    @overload
    def __getitem__(self, i: slice) -> list[np.ndarray]: ...

    def __getitem__(self, i: int | slice) -> np.ndarray | list[np.ndarray]:
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        index = self.indices[i]
        if index in self._kept or self._path_of is None:
            return self._kept[index]
        return read_frame(self._path_of(index))

    def __iter__(self) -> Iterator[np.ndarray]:
        return (self[k] for k in range(len(self)))


class Animation:
    """One animation file. ``add`` frames as they finish, ``advance`` after each, ``finish``
    at the end (or ``abandon``: no file). ``source(i)``: frame i's file once written (None
    before); ``run(fn, *args)``: a job on the writer's threads, returning a future."""

    def __init__(self, program: ops.Program, settings: RenderSettings, path: Path,
                 source: Callable[[int], Path | None],
                 run: Callable[..., Any]) -> None:
        width, height = settings.canvas(program)
        self.frames, self.path, self.settings = program.frames, path, settings
        self._source, self._run = source, run
        self._gif = settings.format == "gif"
        self._sample_indices = list(images.palette_indices(self.frames)) if self._gif else []
        self._step = images.palette_step(len(self._sample_indices), width, height)
        self._samples: dict[int, np.ndarray] = {}
        self._palette = b""
        self._palette_job: Any = None  # its median cut, on the writer's threads
        self._held: dict[int, Any] = {}  # pixels, or futures of them
        budget = min(HELD_BYTES, settings.limits.max_animation_gib * 2**30)
        self._max_held = max(2, int(budget // (width * height * 3)))
        self._size = (width, height)
        self._next = 0
        self._previous: np.ndarray | None = None
        self._blocks: deque[Any] = deque()  # GIF frame blocks being encoded, in order
        self._max_blocks = 2 * (settings.workers or 2) + 2
        self._file: Any = None
        self._closing = contextlib.ExitStack()

    def wanted_first(self) -> list[int]:
        """The frames the encoder needs before any other (the GIF palette's)."""
        return self._sample_indices

    @property
    def wants_pixels(self) -> bool:
        """Whether ``add`` should be given pixels (the GIF encodes as frames come)."""
        return self._gif

    def add(self, index: int, image: np.ndarray | Any | None) -> None:
        """Frame ``index`` is finished (``image``: its pixels if at hand, or a future of
        them: a frame from a cluster being decoded on the writer's threads)."""
        if not self._gif or image is None:
            return
        if (index in self._sample_indices and not self._palette
                and isinstance(image, np.ndarray)):
            self._samples[index] = image[::self._step, ::self._step].copy()
        if index >= self._next:
            self._held[index] = image
            if len(self._held) > self._max_held:  # the furthest is read back in its turn
                del self._held[max(self._held)]

    def _pixels(self, index: int) -> np.ndarray | None:
        held = self._held.get(index)
        if held is not None:
            return held if isinstance(held, np.ndarray) else held.result()
        path = self._source(index)
        return None if path is None else read_frame(path)

    def advance(self) -> None:
        """Encode what can be encoded now; append finished GIF blocks to the file."""
        if not self._gif:
            return
        if not self._palette and not self._make_palette():
            return
        while self._next < self.frames:
            image = self._pixels(self._next)
            if image is None:
                break
            if len(self._blocks) >= self._max_blocks:
                self._file.write(self._blocks.popleft().result())
            self._blocks.append(self._run(images.gif_frame, image, self._palette,
                                          self.settings.fps, self._previous))
            self._held.pop(self._next, None)
            self._previous, self._next = image, self._next + 1
        while self._blocks and self._blocks[0].done():
            self._file.write(self._blocks.popleft().result())

    def _make_palette(self, wait: bool = False) -> bool:
        """Whether the palette is made (and the file begun). Once every sample frame is in,
        its median cut runs on the writer's threads, so that frames keep coming meanwhile;
        ``wait``: for it to end."""
        if self._palette_job is None:
            for index in self._sample_indices:
                if index not in self._samples:
                    image = self._pixels(index)
                    if image is None:
                        return False
                    self._samples[index] = image[::self._step, ::self._step].copy()
            self._palette_job = self._run(images.palette_of,
                                          [self._samples[i] for i in self._sample_indices])
            self._samples.clear()
        if not (wait or self._palette_job.done()):
            return False
        self._palette = self._palette_job.result()
        self._file = self._closing.enter_context(
            files.atomic_open(self.path, root=self.settings.write_root))
        self._file.write(images.gif_header(self._palette, *self._size))
        return True

    def finish(self) -> Path:
        """Every frame is in: write the rest and put the file in place."""
        if not self._gif:
            frames = FrameImages(range(self.frames), {}, self._must_have)
            clear = self.settings.background if self.settings.transparent else None
            images.write_animation(frames, self.path, self.settings.format, self.settings.fps,
                                   self.settings.write_root, clear)
            return self.path
        if not self._palette:
            self._make_palette(wait=True)
        self.advance()
        if self._next < self.frames:
            raise RuntimeError(f"frame {self._next} of the animation is missing")
        while self._blocks:
            self._file.write(self._blocks.popleft().result())
        self._file.write(images.GIF_TRAILER)
        self._closing.close()
        return self.path

    def _must_have(self, index: int) -> Path:
        path = self._source(index)
        if path is None:
            raise RuntimeError(f"frame {index} of the animation is missing")
        return path

    def abandon(self) -> None:
        """No animation file: the temporary one, if any, is removed (after ``finish``,
        nothing happens)."""
        self._closing.__exit__(_Abandoned, _Abandoned(), None)


class _Abandoned(Exception):
    """Thrown into the open animation file so that it is removed, not put in place."""
