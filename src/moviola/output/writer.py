"""The writer: every file of one render, fed finished frames one at a time, in any order.

Input: the program, the settings, the assets, the frame keys, the frames already current on
disk, and finished frames: rendered here (``engine.frames``: index, image, outputs) or
encoded elsewhere (``EncodedFrame``, from a cluster worker).
Knows: which files a frame makes (its ``save`` files, its frame file with its key, its
POV-Ray scenes with ``generate_rayfiles`` or ``--format pov``, a still's each with its INI
file) and where they go (``paths``); that an animation's export ends with the scene of every
frame and its INI file (``pov``); that a frame's other files are written before its frame
file, so a frame file with a key means the frame is whole; the animation's encoding as
frames come (``animation``), which holds only the frames it needs next and reads others back
from their files. With more than one worker, encoding and writing run on its
own threads (zlib, Pillow and the LZW kernel release the GIL) while the engine renders, at
most a few jobs ahead; the bytes do not depend on the worker count or the order.
Output: the paths written, by frame, the animation's path, and the export's ``scenes``.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable, Collection, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from moviola.assets import Assets
from moviola.output import files, images, keys
from moviola.output.paths import (
    animation_path,
    animation_scene_rels,
    frame_path,
    frame_rel,
    save_rels,
    scene_rels,
    scenes_wanted,
    still_name,
)
from moviola.program import ops
from moviola.record import Record, record
from moviola.settings import RenderSettings

if TYPE_CHECKING:
    from concurrent.futures import Future, ThreadPoolExecutor

    from moviola.engine import FrameResult


@record
class EncodedFrame(Record):
    """A frame as files: (path relative to the output folder, bytes), the frame file last;
    with ``shared``, the worker wrote them already and ``files`` carries no bytes."""

    index: int
    files: tuple[tuple[str, bytes], ...]
    displays: tuple[bytes, ...] = ()  # PNGs of the frame's display ops, in order
    dropped: int = 0
    shared: bool = False


def encode_frame(program: ops.Program, frame: FrameResult, key: str | None,
                 settings: RenderSettings, assets: Assets) -> EncodedFrame:
    """The bytes of every file of ``frame`` (what a cluster worker sends back), the frame
    file last; ``settings`` give the ``output_name`` and the transparent colour."""
    name = settings.output_name
    clear = settings.background if settings.transparent else None
    encoded = []
    saves = [r for r in frame.outputs if isinstance(r.op, ops.Save)]
    rels = save_rels(program, frame.index, name)
    for request, rel in zip(saves, rels, strict=True):
        encoded.append((rel, images.encode_still(request.image, Path(rel).suffix, clear)))
    if not saves and name is not None and still_name(program, name):
        # No save: the picture as the script ends.
        rels = [name]
        encoded.append((name, images.encode_still(frame.image, Path(name).suffix, clear)))
    if scenes_wanted(program, settings):
        encoded.extend(_scenes(program, frame, settings, assets, key))
    displays = tuple(images.encode_png(request.image) for request in frame.outputs
                     if isinstance(request.op, ops.Display))
    if program.animated:
        png = images.encode_png(frame.image, clear)
        encoded.append((frame_rel(program, frame.index, name),
                        keys.with_key(png, key) if key else png))
    return EncodedFrame(frame.index, tuple(encoded), displays, frame.dropped)


def _scenes(program: ops.Program, frame: FrameResult, settings: RenderSettings,
            assets: Assets, key: str | None) -> list[tuple[str, bytes]]:
    """The frame as a POV-Ray scene (``paths.scene_rels``), with its key; a still's each with
    the INI file beside it that renders it; the images of its textures beside each scene."""
    from moviola.output import pov  # a rasterized still never loads the ray tracer

    scene, textures = pov.frame_scene(program, frame.index, settings, assets, key)
    text = scene.encode("utf-8")
    pictures = [(pov.texture_name(t), images.encode_png(t.level(0))) for t in textures]
    out: dict[str, bytes] = {}
    for rel in scene_rels(program, frame.index, settings.output_name):
        out.update((str(Path(rel).parent / name), data) for name, data in pictures)
        out[rel] = text
        if not program.animated:
            out[str(Path(rel).with_suffix(".ini"))] = pov.still_ini(rel, program,
                                                                    settings).encode("utf-8")
    return list(out.items())


class _Done:
    """A result computed at once, with the methods of a ``Future`` the writer uses."""

    def __init__(self, value: Any) -> None:
        self.value = value

    def result(self) -> Any:
        return self.value

    def done(self) -> bool:
        return True


class Writer:
    """The files of one render. ``add`` each frame (any order), then ``close``; or leave the
    ``with`` block early (Ctrl-C, an error): jobs not started are dropped, running ones finish
    (every write is atomic), and no animation file is written.

    ``frame_keys``: each frame's key (stored in its frame file); ``current``: frames whose
    files are on disk and current; ``coming``: the frames this run renders. The animation is
    written only if every frame is one or the other."""

    def __init__(self, program: ops.Program, settings: RenderSettings, assets: Assets,
                 workers: int = 1, frame_keys: Sequence[str] | None = None,
                 current: Collection[int] = (), coming: Collection[int] | None = None) -> None:
        from moviola.output.animation import Animation

        self.program, self.settings, self.assets = program, settings, assets
        self.keys = frame_keys
        self._current = set(current)
        coming = range(program.frames) if coming is None else coming
        complete = self._current.union(coming) >= set(range(program.frames))
        self.animation = animation_path(program, settings) if complete else None
        self.missing = [] if complete else sorted(
            set(range(program.frames)) - self._current - set(coming))
        self.animation_key = keys.animation_key(frame_keys, settings.format, settings.fps) if (
            self.animation is not None and frame_keys) else None
        # Nothing to render and the file is the one these frames make: it is kept.
        self.animation_kept = bool(self.animation and self.animation_key and not coming
                                   and keys.animation_current(self.animation,
                                                              self.animation_key))
        if self.animation_kept:
            self.animation = None
        self._pool: ThreadPoolExecutor | None = None
        if workers > 1:
            from concurrent.futures import ThreadPoolExecutor  # not imported for stills

            self._pool = ThreadPoolExecutor(workers, thread_name_prefix="moviola-write")
        self._max_jobs = 2 * workers + 2
        self._jobs: deque[Future[Any]] = deque()  # on the pool, oldest first
        self._files: dict[int, Future[Any] | _Done] = {}
        self.seconds: dict[int, float] = {}  # frame → time its files took to encode and write
        self.scenes: list[Path] = []  # an animation's POV-Ray scene of every frame, its INI
        self._anim = None if self.animation is None else Animation(
            program, settings, self.animation, self._pixels_source, self._submit)

    def order(self, indices: Sequence[int]) -> list[int]:
        """The order the writer wants ``indices`` in: for a GIF, its palette's frames first."""
        first = [i for i in self._anim.wanted_first() if i in set(indices)] if self._anim else []
        return first + sorted(set(indices) - set(first))

    def __enter__(self) -> Writer:
        return self

    def __exit__(self, *exc: object) -> None:
        if self._anim is not None:
            self._anim.abandon()
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)

    def add(self, frame: FrameResult) -> None:
        """Encode and write the frame's files; feed the animation."""
        key = self.keys[frame.index] if self.keys else None
        self._files[frame.index] = self._run(self._encode_and_write, frame, key)
        if self._anim is not None:
            self._anim.add(frame.index, frame.image)
        self._drain()

    def add_encoded(self, frame: EncodedFrame) -> None:
        """Write the files of a frame encoded elsewhere (unless a worker wrote them)."""
        if frame.shared:
            self._files[frame.index] = _Done(tuple(self._place(
                self.settings.output_dir / rel) for rel, _ in frame.files))
        else:
            self._files[frame.index] = self._run(self._write, frame.files)
        if self._anim is not None:
            pixels = None
            if self._anim.wants_pixels and not frame.shared:
                # Decoded on the writer's threads (Pillow lets go of the GIL), not here.
                from moviola.output.animation import read_png

                pixels = self._run(read_png, frame.files[-1][1])
            self._anim.add(frame.index, pixels)
        self._drain()

    def _drain(self) -> None:
        while self._jobs and (self._jobs[0].done() or len(self._jobs) > self._max_jobs):
            self._jobs.popleft().result()  # a failed write stops the render now
        if self._anim is not None:
            self._anim.advance()

    def close(self) -> tuple[dict[int, tuple[Path, ...]], Path | None]:
        """Wait for every file; write an animation's POV-Ray scene of every frame and its
        INI file (``scenes``); finish the animation. Returns the paths by frame (in frame
        order) and the animation's path (None if there is none)."""
        written = {i: self._files[i].result() for i in sorted(self._files)}
        if self.program.animated and scenes_wanted(self.program, self.settings) and written:
            self.scenes = self._animation_scenes()
        if self._anim is None:
            return written, None
        path = self._anim.finish()
        if self.animation_key is not None:
            files.write_atomic(self._place(keys.animation_key_path(path)),
                               keys.animation_key_text(path, self.animation_key),
                               root=self._root)
        return written, path

    def _animation_scenes(self) -> list[Path]:
        """``anim/NAME.pov``, the scene of every frame, and ``anim/NAME.ini``, which renders
        them with POV-Ray."""
        from moviola.output import pov

        scene, ini = animation_scene_rels(self.program, self.settings.output_name)
        texts = [(scene, pov.every_frame(self.program, self.settings.output_name)),
                 (ini, pov.animation_ini(scene, self.program, self.settings))]
        return list(self._write([(rel, text.encode("utf-8")) for rel, text in texts]))

    def _pixels_source(self, index: int) -> Path | None:
        """Where frame ``index``'s pixels can be read back: its frame file, once written
        (waiting for the write if it is under way); None if it is not there yet."""
        job = self._files.get(index)
        if job is None:
            return frame_path(self.program, self.settings, index) if (
                index in self._current) else None
        job.result()
        return frame_path(self.program, self.settings, index)

    def _run(self, fn: Callable[..., Any], *args: Any) -> Future[Any] | _Done:
        """A job the writer waits for (``_drain``: the oldest, once more than ``_max_jobs``
        are under way), so that a failed write stops the render."""
        job = self._submit(fn, *args)
        if not isinstance(job, _Done):
            self._jobs.append(job)
        return job

    def _submit(self, fn: Callable[..., Any], *args: Any) -> Future[Any] | _Done:
        """A job on the writer's threads whose caller waits for it: the animation's (its
        palette, its frames' blocks), which the animation bounds itself, so that frames keep
        coming while its palette is made."""
        return _Done(fn(*args)) if self._pool is None else self._pool.submit(fn, *args)

    def _encode_and_write(self, frame: FrameResult, key: str | None) -> tuple[Path, ...]:
        started = time.perf_counter()
        paths = self._write(encode_frame(self.program, frame, key, self.settings,
                                         self.assets).files)
        self.seconds[frame.index] = time.perf_counter() - started  # one key per frame
        return paths

    def _write(self, encoded: Sequence[tuple[str, bytes]]) -> tuple[Path, ...]:
        """Write each file atomically, in order (the frame file, last, marks it whole)."""
        return tuple(files.write_atomic(self._place(self.settings.output_dir / rel), data,
                                        root=self._root) for rel, data in encoded)

    @property
    def _root(self) -> Path | None:
        """The folder every write is confined to as it creates (None: anywhere)."""
        return self.settings.write_root

    def _place(self, path: Path) -> Path:
        """``path``, checked to stay in the output folder (links resolved) unless the settings
        allow anywhere; preflight checked it before rendering, this is the last look."""
        if self.settings.allow_anywhere:
            return path
        return files.confined(self.settings.output_dir, path)
