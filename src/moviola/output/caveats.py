"""What a render will do differently from what its flags asked, said before it starts.

Input: a compiled ``Program``, its ``RenderSettings``, and the names of the settings the user
chose (a CLI flag given, an API keyword passed).
Knows: what each output format can honour: GIF delays are whole hundredths of a second (and
viewers show those under 2/100 s as 10/100 s), APNG and WebP delays whole milliseconds, H.264
frames even sizes; which formats have alpha (--transparent); which settings only animations
use; that a pipeline view is drawn at one sample a pixel (``moviola.render.views``).
Output: warnings (``Diagnostic`` without a place) that say what is done instead; the CLI
prints them with the script's, the API returns them with the script's.
"""

from __future__ import annotations

from collections.abc import Collection
from pathlib import Path

from moviola.diagnostics import Diagnostic, Severity
from moviola.output.images import gif_delay_cs
from moviola.program import ops
from moviola.settings import RenderSettings


def notes(program: ops.Program, settings: RenderSettings, chosen: Collection[str]
          ) -> list[Diagnostic]:
    """Every way this render departs from its settings (empty when it honours them all)."""
    if program.frames <= 1:
        found = _still(settings, chosen)
    else:
        found = _timing(settings) + _sizes(program, settings) + _past_the_end(program, settings)
    found += _opaque(program, settings)
    if settings.view is not None and settings.aa > 1:
        found.append(f"--view {settings.view} is drawn at one sample a pixel: --aa "
                     f"{settings.aa} is not applied to it")
    return [Diagnostic(Severity.WARNING, message) for message in found]


def _still(settings: RenderSettings, chosen: Collection[str]) -> list[str]:
    found = []
    if "format" in chosen and settings.format != "pov":  # pov: a scene beside each save
        found.append(f"--format {settings.format} is for animations; this script is a still, "
                     "so it writes what its save commands name (each file's format follows "
                     "its extension, e.g. save pic.gif)")
    if "fps" in chosen:
        found.append("--fps has no effect on a still")
    return found


def _past_the_end(program: ops.Program, settings: RenderSettings) -> list[str]:
    """A frame range that runs past the animation's last frame (one that starts past it is
    an error: ``preflight``)."""
    if settings.frame_range is None or not settings.frames_of(program):
        return []
    start, stop = settings.frame_range
    if stop <= program.frames:
        return []
    return [f"the animation has {program.frames} frames (0 to {program.frames - 1}): frames "
            f"{start} to {stop - 1} asked for, so {start} to {program.frames - 1} are rendered"]


def _opaque(program: ops.Program, settings: RenderSettings) -> list[str]:
    """--transparent for files whose format has no alpha (only PNG, APNG and WebP have)."""
    if not settings.transparent:
        return []
    from moviola.output.paths import animation_path, save_rels

    names = save_rels(program, 0, settings.output_name)
    animation = animation_path(program, settings)
    if animation is not None:
        names.append(str(animation))
    opaque = sorted({Path(n).suffix.lower() or ".png" for n in names} - {".png", ".webp"})
    hint = ("; the frame files have it, and --format apng or webp keeps it in the animation"
            if program.animated else "")
    return [f"--transparent: {suffix[1:].upper()} files have no alpha here (only PNG, APNG and "
            f"WebP do), so they are written opaque, on the --background colour{hint}"
            for suffix in opaque]


def _timing(settings: RenderSettings) -> list[str]:
    fps, fmt = settings.fps, settings.format
    if fmt == "gif":
        delay = gif_delay_cs(fps)
        found = []
        if abs(100.0 / delay - fps) > 1e-9 * fps:
            found.append(f"GIF delays are whole hundredths of a second: {fps:g} fps plays at "
                         f"{100.0 / delay:.4g} fps ({delay}/100 s a frame)")
        if delay < 2:
            found.append("most browsers and viewers show GIF delays under 2/100 s as 10/100 s "
                         "(10 fps): for more than 50 fps use --format apng, webp or mp4")
        return found
    if fmt in ("apng", "webp"):
        ms = max(1, round(1000.0 / fps))
        if abs(1000.0 / ms - fps) > 1e-9 * fps:
            return [f"{fmt.upper()} delays are whole milliseconds: {fps:g} fps plays at "
                    f"{1000.0 / ms:.5g} fps ({ms} ms a frame)"]
    return []


def _sizes(program: ops.Program, settings: RenderSettings) -> list[str]:
    width, height = settings.size or (program.width, program.height)
    if settings.format != "mp4" or (width % 2 == 0 and height % 2 == 0):
        return []
    return [f"MP4 (H.264) needs even sizes: the {width}x{height} frames are padded to "
            f"{width + width % 2}x{height + height % 2} with a black column or row"]
