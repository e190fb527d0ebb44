"""Output naming: what ``-o`` (``output=`` in the API) names — a folder, a file or a pattern.

Input: the path the user gave; later the compiled program (a still or an animation) and the
``--format`` the user chose, if any.
Knows: that a path with a run of ``#`` in its file name is a frame pattern (as Blender's
``-o //render_####``: the run is the zero-padded frame number, widened when the frames need
more digits); that a name with a still or animation suffix is a file (as POV-Ray's ``+O``);
that anything else (or an existing folder, or a trailing ``/``) is a folder, as before. The
folder of a file or pattern is the output folder: every write stays confined to it.
Output: ``split`` → (output folder, name or None); ``resolve`` → the settings with the format
the name implies; ``NamingError`` (the CLI's exit 2) for a name that cannot be honoured.
"""

from __future__ import annotations

import argparse
import re
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from moviola.errors import MoviolaError
from moviola.settings import ANIMATION_SUFFIX, STILL_FORMATS, RenderSettings

if TYPE_CHECKING:  # the command imports this before NumPy's thread settings are made
    from moviola.program import ops

_RUN = re.compile(r"#+")
FORMAT_OF_SUFFIX = {suffix: fmt for fmt, suffix in ANIMATION_SUFFIX.items()}
# Files a user may mean by -o that Moviola does not write: refused, not taken for a folder.
FOREIGN_SUFFIXES = (".mp3", ".wav", ".ogg", ".flac", ".avi", ".mov", ".mkv", ".webm", ".m4v",
                    ".tif", ".tiff", ".svg", ".pdf", ".heic", ".exr")


class NamingError(MoviolaError, ValueError):
    """An output name that cannot be honoured (bad pattern, suffix or format)."""


def is_pattern(name: str | None) -> bool:
    return name is not None and "#" in name


def split(path: str | Path) -> tuple[Path, str | None]:
    """(the output folder, the file name or pattern in it; None when ``path`` is a folder)."""
    text = str(path)
    path = Path(path)
    if text.endswith(("/", "\\")) or path.is_dir():
        return path, None
    if "#" in str(path.parent):
        raise NamingError(f"-o {text}: '#' may only be in the file name, not in its folders")
    name = path.name
    if "#" in name:
        if len(_RUN.findall(name)) != 1:
            raise NamingError(f"-o {text}: a pattern has one run of '#' (frame_####.png)")
        if path.suffix.lower() != ".png":
            raise NamingError(f"-o {text}: frame files are PNG; end the pattern with .png")
        return path.parent, name
    suffix = path.suffix.lower()
    if suffix in STILL_FORMATS or suffix in FORMAT_OF_SUFFIX:
        return path.parent, name
    if suffix in FOREIGN_SUFFIXES:
        raise NamingError(f"-o {text}: Moviola writes no {suffix} file; give a folder, a still "
                          "(" + ", ".join(STILL_FORMATS) + ") or an animation ("
                          + ", ".join(FORMAT_OF_SUFFIX) + ")")
    return path, None


def expand(pattern: str, index: int, frames: int) -> str:
    """``frame_####.png`` → ``frame_0007.png``; more digits when ``frames`` needs them."""
    before, digits, after = pattern_parts(pattern, frames)
    return f"{before}{index:0{digits}d}{after}"


def pattern_parts(pattern: str, frames: int) -> tuple[str, int, str]:
    """``frame_####.png`` → ``("frame_", 4, ".png")``: before the frame number, its digits
    (more when ``frames`` needs them), after it."""
    run = _RUN.search(pattern)
    assert run is not None, pattern
    digits = max(len(run.group()), len(str(max(frames - 1, 0))))
    return pattern[:run.start()], digits, pattern[run.end():]


def resolve(program: ops.Program, settings: RenderSettings, chosen_format: str | None
            ) -> RenderSettings:
    """The settings for this program's ``output_name``: a still's name checked (a pattern
    becomes frame 0's name), an animation's format taken from its suffix."""
    name = settings.output_name
    if name is None:
        return settings
    suffix = Path(name).suffix.lower()
    if not program.animated:
        if is_pattern(name):
            return replace(settings, output_name=expand(name, 0, 1))
        if suffix not in STILL_FORMATS:
            raise NamingError(f"-o {name}: a still cannot be written as {suffix}; use one "
                              f"of {', '.join(STILL_FORMATS)}")
        return settings
    if is_pattern(name):
        return settings
    implied = FORMAT_OF_SUFFIX.get(suffix)
    if implied is None:
        raise NamingError(f"-o {name}: an animation cannot be written as {suffix}; use "
                          f"{', '.join(FORMAT_OF_SUFFIX)}, or a pattern (frame_####.png) "
                          "for frame files only")
    if chosen_format is not None and chosen_format != implied:
        raise NamingError(f"--format {chosen_format} conflicts with -o {name} ({suffix} is "
                          f"{implied}); drop one, or use a pattern such as frame_####.png "
                          "for --format frames")
    return replace(settings, format=implied)


def is_frame_file(path: Path, pattern: str | None) -> bool:
    """Whether ``path`` is a frame file (``anim/NAME000.png``, or the -o pattern's), or a
    frame's file of another kind beside it (its POV-Ray scene, ``anim/NAME000.pov``)."""
    if pattern is not None and is_pattern(pattern):
        before, _, after = pattern_parts(pattern, 1)  # after: ….png (patterns are PNG)
        name = re.escape(before) + r"\d+" + re.escape(after[:-len(".png")]) + r"\.(png|pov)"
        return re.fullmatch(name, path.name) is not None
    return path.parent.name == "anim" and path.stem[-1:].isdigit() and path.suffix in (
        ".png", ".pov")


def background(text: str) -> tuple[int, int, int]:
    """``--background R,G,B``: three whole numbers 0 to 255 (an argparse type)."""
    try:
        rgb = tuple(int(v) for v in text.split(","))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected R,G,B such as 255,255,255, got {text!r}"
                                         ) from exc
    if len(rgb) != 3 or not all(0 <= c <= 255 for c in rgb):
        raise argparse.ArgumentTypeError(f"expected three numbers 0 to 255, got {text!r}")
    return rgb
