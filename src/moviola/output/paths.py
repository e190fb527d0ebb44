"""Where each file of a render goes: frame files, ``save`` files, the animation file.

Input: a compiled ``Program`` and the ``RenderSettings`` (output folder, ``-o`` name, format).
Knows: ``anim/NAME000.png`` … (more digits when there are more than 1000 frames), or the
frames of an ``-o`` pattern (``naming``); that in an animation ``save out.png`` writes
``out000.png`` …; that a still's ``-o pic.png`` renames its last ``save``; the animation file
``NAME.gif`` (``.png``, ``.webp``, ``.mp4``) or the ``-o`` file.
Output: relative names (``frame_rel``, ``save_rels``) and paths (``frame_path``,
``animation_path``).
"""

from __future__ import annotations

from pathlib import Path

from moviola.output import naming
from moviola.program import ops
from moviola.settings import ANIMATION_SUFFIX, RenderSettings


def frame_rel(program: ops.Program, index: int, name: str | None = None) -> str:
    """``anim/NAME000.png`` …; with a pattern ``name`` (``frame_####.png``), its file."""
    if naming.is_pattern(name):
        return naming.expand(name, index, program.frames)  # type: ignore[arg-type]
    return "anim/" + numbered(f"{program.basename or 'frame'}.png", index, program.frames)


def frame_path(program: ops.Program, settings: RenderSettings, index: int) -> Path:
    return settings.output_dir / frame_rel(program, index, settings.output_name)


def save_rels(program: ops.Program, index: int, name: str | None = None) -> list[str]:
    """The ``save`` files of frame ``index`` (every save runs in every frame). A still's
    ``name`` (``-o pic.png``) replaces the name of its last ``save``."""
    rels = [numbered(op.path, index, program.frames) if program.animated else op.path
            for op in program.ops if isinstance(op, ops.Save)]
    if rels and still_name(program, name):
        rels[-1] = name  # type: ignore[assignment]
    return rels


def still_name(program: ops.Program, name: str | None) -> bool:
    """Whether ``name`` is where a still's picture goes (resolved: no pattern is left)."""
    return name is not None and not program.animated and not naming.is_pattern(name)


def numbered(path: str, index: int, frames: int) -> str:
    """In an animation ``save out.png`` writes ``out000.png``, ``out001.png``, …"""
    digits = max(3, len(str(frames - 1)))
    stem, dot, ext = path.rpartition(".")
    return f"{stem}{index:0{digits}d}{dot}{ext}" if dot else f"{path}{index:0{digits}d}"


def animation_path(program: ops.Program, settings: RenderSettings) -> Path | None:
    """``NAME.gif`` (or ``.png``, ``.webp``, ``.mp4``); None for a still or ``frames``."""
    if not program.animated or settings.format not in ANIMATION_SUFFIX:
        return None
    if settings.output_name is not None and not naming.is_pattern(settings.output_name):
        return settings.output_dir / settings.output_name
    return settings.output_dir / ((program.basename or "frame")
                                  + ANIMATION_SUFFIX[settings.format])
