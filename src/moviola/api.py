"""The Python API: compile and render MDL from a program or a notebook.

Input: MDL text or a script path, and keyword settings.
Knows: sensible defaults for library use (frames returned as arrays; files written only when an
output folder is given).
Output: a ``Rendering`` — the frames as ``(H, W, 3) uint8`` arrays, what was written, and the
warnings; it shows itself inline in a notebook (a still as PNG, an animation as an animated image).
"""

from __future__ import annotations

import base64
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from moviola.diagnostics import Diagnostic
from moviola.program.ops import Program
from moviola.settings import DEFAULT_FPS, Limits, RenderSettings


@dataclass
class Rendering:
    """What a render produced. ``frames[i]`` is frame i, row 0 the top row of the image."""

    frames: list[np.ndarray]
    written: list[Path] = field(default_factory=list)
    warnings: tuple[Diagnostic, ...] = ()
    fps: float = DEFAULT_FPS
    dropped: dict[int, int] = field(default_factory=dict)  # frame → primitives not drawn

    @property
    def image(self) -> np.ndarray:
        """The last frame (the only one for a still)."""
        return self.frames[-1]

    def _repr_png_(self) -> bytes | None:
        if len(self.frames) != 1:
            return None
        from moviola.images import encode_still

        return encode_still(self.image, ".png")

    def _repr_html_(self) -> str | None:
        if len(self.frames) == 1:
            return None
        from moviola.images import encode_animation

        data = base64.b64encode(encode_animation(self.frames, "apng", self.fps)).decode()
        return f'<img src="data:image/png;base64,{data}" alt="Moviola animation"/>'


def _settings(output_dir: str | Path | None, **options: object) -> RenderSettings:
    base = RenderSettings()
    workers = options.pop("workers", 1)
    limits = options.pop("limits", Limits())
    return RenderSettings(
        output_dir=Path(output_dir) if output_dir is not None else base.output_dir,
        write_files=output_dir is not None, workers=workers,  # type: ignore[arg-type]
        limits=limits, quiet=True, **options)  # type: ignore[arg-type]


def render_program(program: Program, output_dir: str | Path | None = None,
                   **options: object) -> Rendering:
    """Render a compiled program. Options are ``RenderSettings`` fields (steps, size, fps, …)."""
    from moviola import engine
    from moviola.display import Displayer

    settings = _settings(output_dir, **options)
    show = Displayer(settings.output_dir, allow_viewer=False) if output_dir is not None else None
    if show is None:
        from moviola.display import in_notebook

        if in_notebook():
            show = Displayer(settings.output_dir, allow_viewer=False)
    engine.preflight(program, settings)
    result = engine.render(program, settings, show)
    return Rendering(result.frames, result.written, program.warnings, settings.fps,
                     result.dropped)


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
    assert isinstance(limits, Limits), "limits= takes a moviola.settings.Limits"
    program = compile_source(text, filename, mesh_path=mesh_path, skip_unknown=skip_unknown,
                             allow_anywhere=allow_anywhere, max_frames=limits.max_frames,
                             max_pixels=limits.max_pixels)
    return render_program(program, output_dir, allow_anywhere=allow_anywhere, **options)


def render_file(path: str | Path, output_dir: str | Path | None = None, *,
                mesh_path: Iterable[str | Path] = (), skip_unknown: bool = False,
                allow_anywhere: bool = False, **options: object) -> Rendering:
    """Compile and render an MDL file (mesh paths are looked up beside it, in the current
    folder, their model subfolders, then the ``mesh_path`` folders). ``skip_unknown``: an
    unknown command is a warning and is skipped with its arguments. ``allow_anywhere``: as for
    ``render_source``."""
    from moviola.compiler import compile_file

    limits = options.get("limits", Limits())
    assert isinstance(limits, Limits), "limits= takes a moviola.settings.Limits"
    program = compile_file(path, mesh_path=mesh_path, skip_unknown=skip_unknown,
                           allow_anywhere=allow_anywhere, max_frames=limits.max_frames,
                           max_pixels=limits.max_pixels)
    return render_program(program, output_dir, allow_anywhere=allow_anywhere, **options)
