"""Where each file of a render goes: frame files, ``save`` files, the animation file.

Input: a compiled ``Program`` and the ``RenderSettings`` (output folder, ``-o`` name, format).
Knows: ``anim/NAME000.png`` … (more digits when there are more than 1000 frames), or the
frames of an ``-o`` pattern (``naming``); that in an animation ``save out.png`` writes
``out000.png`` …; that a still's ``-o pic.png`` renames its last ``save``; the animation file
``NAME.gif`` (``.png``, ``.webp``, ``.mp4``) or the ``-o`` file.
The POV-Ray export (``generate_rayfiles``, ``--format pov``): each frame's scene beside its
picture (``anim/NAME000.pov``, or ``pic.pov`` beside a still's ``pic.png``) with, for a still,
``pic.ini`` beside it; an animation's ``NAME.pov`` and ``NAME.ini`` beside its frames' scenes.
Output: relative names (``frame_rel``, ``save_rels``, ``scene_rels``, ``animation_scene_rels``)
and paths (``frame_path``, ``animation_path``).
"""

from __future__ import annotations

from pathlib import Path

from moviola.output import naming
from moviola.program import ops
from moviola.settings import ANIMATION_SUFFIX, RenderSettings


def frame_rel(program: ops.Program, index: int, name: str | None = None) -> str:
    """``anim/NAME000.png`` …; with a pattern ``name`` (``frame_####.png``), its file."""
    before, digits, after = frame_rel_parts(program, name)
    return f"{before}{index:0{digits}d}{after}"


def frame_rel_parts(program: ops.Program, name: str | None = None) -> tuple[str, int, str]:
    """``frame_rel``'s pieces: what comes before the frame number, its digits, what after."""
    if naming.is_pattern(name):
        return naming.pattern_parts(name, program.frames)  # type: ignore[arg-type]
    return (f"anim/{program.basename or 'frame'}", number_digits(program.frames), ".png")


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


def number_digits(frames: int) -> int:
    """The digits of a frame number in ``anim/NAME000.png`` and numbered saves."""
    return max(3, len(str(frames - 1)))


def numbered(path: str, index: int, frames: int) -> str:
    """In an animation ``save out.png`` writes ``out000.png``, ``out001.png``, …"""
    digits = number_digits(frames)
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


def scenes_wanted(program: ops.Program, settings: RenderSettings) -> bool:
    """Whether the render exports POV-Ray scenes (``generate_rayfiles``, ``--format pov``)."""
    return program.rayfiles or settings.format == "pov"


def scene_rels(program: ops.Program, index: int, name: str | None = None) -> list[str]:
    """The POV-Ray scenes of frame ``index`` (when ``scenes_wanted``): ``anim/NAME000.pov``
    in an animation, else one beside each of the still's pictures."""
    if program.animated:
        rels = [frame_rel(program, index, name)]
    else:
        rels = save_rels(program, index, name)
        if not rels and name is not None and still_name(program, name):
            rels = [name]
    return [str(Path(rel).with_suffix(".pov")) for rel in rels]


def animation_scene_rels(program: ops.Program, name: str | None = None) -> tuple[str, str]:
    """An animation's POV-Ray scene of every frame and the ``.ini`` that renders them all:
    ``anim/NAME.pov``, ``anim/NAME.ini``, beside the frames' scenes."""
    folder = Path(frame_rel(program, 0, name)).parent
    stem = program.basename or "frame"
    return str(folder / f"{stem}.pov"), str(folder / f"{stem}.ini")
