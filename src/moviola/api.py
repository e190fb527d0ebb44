"""The Python API: compile and render MDL from a program or a notebook.

Input: MDL text or a script path, and keyword settings.
Knows: sensible defaults for library use (frames returned as arrays; files written only when an
output folder is given, and then an animation's frames are read back from them when asked
for, not held); the keywords for a part of an animation (``frames=``, ``frame=``) and a
cluster (``cluster=``, ``shared_dir=``).
Output: a ``Rendering`` — the frames as ``(H, W, 3) uint8`` arrays, what was written, and the
warnings; it shows itself inline in a notebook (a still as PNG, an animation as an animated
image); ``pick`` says what drew a pixel (``moviola.teach.picking``).
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from moviola.diagnostics import Diagnostic
from moviola.output import naming
from moviola.program.ops import Program
from moviola.settings import DEFAULT_FPS, QUALITY, Limits, RenderSettings
from moviola.stats import RenderStats

if TYPE_CHECKING:
    from moviola.teach.picking import Pick


@dataclass(repr=False)
class Rendering:
    """What a render produced. ``frames[k]`` is frame ``indices[k]`` (frame k unless a range
    was asked for), row 0 the top row of the image; with an output folder an animation's
    frames are read from their files each time one is asked for."""

    frames: Sequence[np.ndarray]
    written: list[Path] = field(default_factory=list)
    warnings: tuple[Diagnostic, ...] = ()
    fps: float = DEFAULT_FPS
    dropped: dict[int, int] = field(default_factory=dict)  # frame → primitives not drawn
    seconds: float = 0.0  # how long the render took
    indices: list[int] = field(default_factory=list)  # the frame number of each of frames
    reused: list[int] = field(default_factory=list)  # frames current on disk, not rendered
    notes: list[str] = field(default_factory=list)  # e.g. why no animation file was written
    stats: RenderStats = field(default_factory=RenderStats)  # what was drawn, the times
    # What a pick draws again: (program, settings, assets, source text); nothing else is kept.
    pick_from: tuple[Program, RenderSettings, Any, str | None] | None = field(
        default=None, repr=False)
    _picker: Any = field(default=None, repr=False, init=False)

    def pick(self, x: int, y: int, frame: int | None = None) -> Pick | None:
        """What drew pixel (``x``, ``y``) — ``x`` the column, ``y`` the row from the top, as
        ``image[y, x]`` — of frame ``frame`` (default: the last, a still's only one): the
        command, its source line, the depth, the normal it was shaded with, the colour and
        the coordinate system in force (``moviola.teach.picking.Pick``); None where nothing
        was drawn. The frame is drawn once more, at the first pick in it."""
        from moviola.teach.picking import Picker

        if self.pick_from is None:
            raise ValueError("this rendering holds no program to pick in")
        if frame is not None and frame not in self.indices:
            raise ValueError(f"frame {frame} is not one of this rendering's frames")
        k = len(self.frames) - 1 if frame is None else self.indices.index(frame)
        if self._picker is None:
            self._picker = Picker(*self.pick_from)
        picked: Pick | None = self._picker.pick(self.indices[k], self.frames[k], x, y)
        return picked

    @property
    def image(self) -> np.ndarray:
        """The last frame (the only one for a still)."""
        return self.frames[-1]

    def __repr__(self) -> str:
        """One line: frames, size, time, warnings, files (never the pixels)."""
        h, w = self.frames[0].shape[:2] if self.frames else (0, 0)
        n, k = len(self.frames), len(self.warnings)
        return (f"<Rendering: {n} frame{'s' * (n != 1)} of {w}x{h}, {self.seconds:.2f} s, "
                f"{k} warning{'s' * (k != 1)}, {len(self.written)} files written>")

    def save(self, path: str | Path) -> Path:
        """Write the still (format by extension, ``.png`` if none) or the animation
        (``.gif``, ``.png`` for APNG, ``.webp``, ``.mp4``) to ``path``, atomically."""
        from moviola.output.images import write_animation, write_image

        path = Path(path)
        if len(self.frames) == 1:
            return write_image(self.image, path)
        fmt = ANIMATION_BY_SUFFIX.get(path.suffix.lower())
        if fmt is None:
            raise ValueError(f"an animation is saved as .gif, .png (APNG), .webp or .mp4, "
                             f"not {path.name!r}")
        return write_animation(self.frames, path, fmt, self.fps)

    def show(self) -> Path | None:
        """Show it: inline in a notebook, else in the system's viewer (from a temporary
        file, whose path is returned; a line on stderr says if no viewer could open it)."""
        from moviola.display import in_notebook, open_file

        if in_notebook():
            from IPython.display import display

            display(self)
            return None
        suffix = ".png" if len(self.frames) == 1 else ".gif"
        handle, name = tempfile.mkstemp(prefix="moviola-", suffix=suffix)
        os.close(handle)
        path = self.save(name)
        said = open_file(path)
        if not said.startswith("opened"):
            print(said, file=sys.stderr)
        return path

    def _repr_png_(self) -> bytes | None:
        if len(self.frames) != 1:
            return None
        from moviola.output.images import encode_still

        return encode_still(self.image, ".png")

    def _repr_html_(self) -> str | None:
        if len(self.frames) <= 1:
            return None
        from moviola.notebook import player

        return player(self.frames, self.fps)


ANIMATION_BY_SUFFIX = {".gif": "gif", ".png": "apng", ".apng": "apng", ".webp": "webp",
                       ".mp4": "mp4"}


def _frame_range(options: dict[str, object]) -> tuple[int, int] | None:
    """``frames=range(10, 21)`` (or any run of consecutive ints) or ``frame=15``."""
    frame, frames = options.pop("frame", None), options.pop("frames", None)
    if frame is not None:
        if isinstance(frame, bool) or not isinstance(frame, int) or frame < 0:
            raise ValueError(f"frame= takes a frame number (0 or more), got {frame!r}")
        return frame, frame + 1
    if frames is None:
        return None
    wanted = list(frames)  # type: ignore[call-overload]
    if not wanted or wanted != list(range(wanted[0], wanted[-1] + 1)) or wanted[0] < 0:
        raise ValueError("frames= takes consecutive frame numbers, such as range(10, 21)")
    return wanted[0], wanted[-1] + 1


def _settings(output_dir: str | Path | None, **options: object) -> RenderSettings:
    base = RenderSettings()
    workers = options.pop("workers", 1)
    limits = options.pop("limits", Limits())
    quality = options.pop("quality", None)
    if quality is not None:  # a preset, as -q/--quality; explicit steps= still win
        preset = QUALITY[str(quality)]
        options.setdefault("steps", preset.steps)
        options.setdefault("scale", preset.scale)
    options["frame_range"] = _frame_range(options)
    if options.get("background") is not None:
        options["background"] = tuple(options["background"])  # type: ignore[arg-type]
    folder, name = naming.split(output_dir) if output_dir is not None else (
        base.output_dir, None)
    return RenderSettings(
        output_dir=folder, output_name=name,
        write_files=output_dir is not None, workers=workers,  # type: ignore[arg-type]
        limits=limits, quiet=True, **options)  # type: ignore[arg-type]


def render_program(program: Program, output_dir: str | Path | None = None, *,
                   cluster: object | None = None, shared_dir: str | Path | None = None,
                   source: str | None = None, **options: object) -> Rendering:
    """Render a compiled program. Options are ``RenderSettings`` fields (steps, size, fps,
    force, …), ``quality="low"|"medium"|"high"`` (a preset of size, steps and samples),
    ``frames=range(a, b)`` or ``frame=n``. ``cluster``: a Dask scheduler's address,
    ``"local:N"`` or a ``distributed.Client`` (needs an output folder); ``shared_dir``: the
    output folder as the cluster's workers see it; ``source``: the script's text, which picks
    quote (read from ``program.source_path`` when not given)."""
    from moviola import job, preflight
    from moviola.display import Displayer
    from moviola.mesh_cache import MeshCache
    from moviola.output import caveats

    if cluster is not None and output_dir is None:
        raise ValueError("a cluster render writes its frames: give it an output folder")
    settings = naming.resolve(program, _settings(output_dir, **options),
                              options.get("format"))  # type: ignore[arg-type]
    show = Displayer(settings.output_dir, allow_viewer=False) if output_dir is not None else None
    if show is None:
        from moviola.display import in_notebook

        if in_notebook():
            show = Displayer(settings.output_dir, allow_viewer=False)
    assets = preflight.check(program, settings, MeshCache.from_environment())
    notes = [*preflight.asset_notes(program, assets),
             *caveats.notes(program, settings, options.keys())]
    started = time.perf_counter()
    result = job.render(program, settings, assets, show, cluster=cluster,
                           shared_dir=Path(shared_dir) if shared_dir is not None else None)
    seconds = time.perf_counter() - started
    return Rendering(result.frames, result.written, (*program.warnings, *notes), settings.fps,
                     result.dropped, seconds, result.indices, result.reused, result.notes,
                     RenderStats(tuple(result.stats.values()), 0.0, seconds),
                     (program, settings, assets, source))


def _compiled_in(rendering: Rendering, seconds: float) -> Rendering:
    """``rendering`` with the compile time in its stats (and in their wall time)."""
    stats = rendering.stats
    return replace(rendering, stats=replace(stats, compile_seconds=seconds,
                                            wall_seconds=stats.wall_seconds + seconds))


def render_source(text: str, output_dir: str | Path | None = None, *,
                  filename: str = "<string>", mesh_path: Iterable[str | Path] = (),
                  skip_unknown: bool = False, allow_anywhere: bool = False,
                  **options: object) -> Rendering:
    """Compile and render MDL text. Raises ``CompileError`` with every diagnostic.
    ``mesh_path``: more folders where mesh files are looked up. ``skip_unknown``: an unknown
    command is a warning and is skipped with its arguments. ``allow_anywhere``: the script may
    write outside ``output_dir`` and read meshes from any folder."""
    from moviola.compiler import compile_source

    limits = options.get("limits", Limits())
    if not isinstance(limits, Limits):
        raise TypeError(f"limits= takes a moviola.settings.Limits, got {type(limits).__name__}")
    started = time.perf_counter()
    program = compile_source(text, filename, mesh_path=mesh_path, skip_unknown=skip_unknown,
                             allow_anywhere=allow_anywhere, max_frames=limits.max_frames,
                             max_pixels=limits.max_pixels)
    compiled = time.perf_counter() - started
    return _compiled_in(render_program(program, output_dir, allow_anywhere=allow_anywhere,
                                       source=text, **options), compiled)  # type: ignore[arg-type]


def render_file(path: str | Path, output_dir: str | Path | None = None, *,
                mesh_path: Iterable[str | Path] = (), skip_unknown: bool = False,
                allow_anywhere: bool = False, **options: object) -> Rendering:
    """Compile and render an MDL file (mesh paths are looked up beside it, in the current
    folder, their model subfolders, then the ``mesh_path`` folders). ``skip_unknown``: an
    unknown command is a warning and is skipped with its arguments. ``allow_anywhere``: as for
    ``render_source``."""
    from moviola.compiler import compile_file

    limits = options.get("limits", Limits())
    if not isinstance(limits, Limits):
        raise TypeError(f"limits= takes a moviola.settings.Limits, got {type(limits).__name__}")
    started = time.perf_counter()
    program = compile_file(path, mesh_path=mesh_path, skip_unknown=skip_unknown,
                           allow_anywhere=allow_anywhere, max_frames=limits.max_frames,
                           max_pixels=limits.max_pixels)
    compiled = time.perf_counter() - started
    return _compiled_in(render_program(program, output_dir, allow_anywhere=allow_anywhere,
                                       **options), compiled)  # type: ignore[arg-type]
