"""The command line's words: every subcommand and flag, their types and help, and the
``RenderSettings`` a render's flags make.

Input: ``argv`` (through argparse). Knows: each flag's meaning, default and bounds (from
``moviola.settings``), the quality presets, "did you mean" for a misspelt choice.
Output: the parser, and ``settings_from(args)``; running the commands is ``cli.py``'s.
"""

from __future__ import annotations

import argparse
import os
import re
import typing
from dataclasses import replace
from pathlib import Path

from moviola import __version__
from moviola import settings as defaults
from moviola.diagnostics import closest
from moviola.output import naming
from moviola.serve import command as serve_command  # its flags only: no web imports
from moviola.settings import Limits, RenderSettings


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT such as {defaults.DEFAULT_WIDTH}x"
                                         f"{defaults.DEFAULT_HEIGHT}, got {text!r}") from exc
    if w <= 0 or h <= 0:
        raise argparse.ArgumentTypeError("width and height must be positive")
    return w, h


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from exc
    if value <= 0:
        raise argparse.ArgumentTypeError("must be at least 1")
    return value


def _steps(text: str) -> int:
    value = _positive_int(text)
    if not defaults.MIN_STEPS <= value <= Limits.max_steps:
        raise argparse.ArgumentTypeError(
            f"must be between {defaults.MIN_STEPS} and {Limits.max_steps}")
    return value


def _aa(text: str) -> int:
    value = _positive_int(text)
    if value > defaults.MAX_AA:
        raise argparse.ArgumentTypeError(f"must be between 1 and {defaults.MAX_AA}")
    return value


def _depth(text: str) -> int:
    try:
        value = int(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from exc
    if not 0 <= value <= defaults.MAX_DEPTH:
        raise argparse.ArgumentTypeError(f"must be between 0 and {defaults.MAX_DEPTH}")
    return value


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from exc
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError("must be a positive number")
    return value


def _frame_number(text: str) -> tuple[int, int]:
    try:
        value = int(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected a frame number, got {text!r}") from exc
    if value < 0:
        raise argparse.ArgumentTypeError("frames are numbered from 0")
    return value, value + 1


def _frame_range(text: str) -> tuple[int, int]:
    """``FIRST:LAST``, both included (as POV-Ray's +SF/+EF and Blender's -s/-e)."""
    first, colon, last = text.partition(":")
    if not colon:
        raise argparse.ArgumentTypeError(f"expected FIRST:LAST such as 10:20, got {text!r}")
    start = _frame_number(first)[0] if first.strip() else 0
    stop = _frame_number(last)[1] if last.strip() else Limits.max_frames * 1000
    if stop <= start:
        raise argparse.ArgumentTypeError(f"the last frame ({stop - 1}) is before the first "
                                         f"({start})")
    return start, stop


def _add_skip_unknown(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--skip-unknown", action="store_true",
                        help="an unknown command is a warning and is skipped with its "
                        "arguments (for running a class's scripts in bulk)")
    parser.add_argument("--allow-anywhere", action="store_true",
                        help="let the script write outside the output folder and read meshes "
                        "from any folder (by default it may not, as POV-Ray restricts I/O)")


def _add_render_flags(render: argparse.ArgumentParser) -> None:
    render.add_argument("script", type=Path, help="the .mdl script")
    render.add_argument("-o", "--output", type=Path, default=Path("."), metavar="PATH",
                        help="output folder (default: the current folder), or a file: "
                        "pic.png for a still, movie.gif|.png|.webp|.mp4 for an animation, or "
                        "a frame pattern such as out/frame_####.png")
    render.add_argument("--background", type=naming.background, metavar="R,G,B",
                        help="the canvas colour before anything is drawn (default 0,0,0)")
    render.add_argument("--transparent", action="store_true",
                        help="the background is transparent (PNG, APNG, WebP; other formats, "
                        "GIF among them, are written opaque, with a warning)")
    render.add_argument("--size", type=_size, metavar="WxH", help="override the canvas size")
    render.add_argument("--workers", type=_positive_int, metavar="N",
                        help="worker threads for animation frames (default: all cores)")
    render.add_argument("--fps", type=_positive_float,
                        help=f"animation frame rate (default {defaults.DEFAULT_FPS:g}: "
                             f"{100 / defaults.DEFAULT_FPS:g}/100 s a frame)")
    render.add_argument("--format", choices=defaults.ANIMATION_FORMATS,
                        help=f"animation format (default {defaults.DEFAULT_ANIMATION_FORMAT})")
    render.add_argument("--steps", type=_steps,
                        help="tessellation steps for spheres, tori, curves "
                             f"(default {defaults.DEFAULT_STEPS})")
    render.add_argument("--aa", type=_aa, default=None, metavar="N",
                        help="anti-aliasing: NxN samples per pixel (default 1, or the "
                        "--quality preset's)")
    render.add_argument("--max-depth", type=_depth, default=defaults.DEFAULT_MAX_DEPTH,
                        metavar="N", help="ray tracing: reflection and refraction depth "
                        f"(default {defaults.DEFAULT_MAX_DEPTH})")
    render.add_argument("--force", action="store_true",
                        help="render every frame, even those whose files are current")
    render.add_argument("--frames", type=_frame_range, metavar="FIRST:LAST",
                        dest="frame_range",
                        help="render only frames FIRST to LAST, both included (either may be "
                             "left out: 10: or :20)")
    render.add_argument("--frame", type=_frame_number, metavar="N", dest="frame_range",
                        help="render only frame N")
    render.add_argument("--cluster", metavar="ADDRESS",
                        help="render frames on a Dask cluster: a scheduler's address "
                             "(tcp://host:8786) or local:N for N worker processes here")
    render.add_argument("--shared-dir", type=Path, metavar="DIR",
                        help="with --cluster: the output folder as the workers see it; they "
                             "write the frame files there instead of sending them back")
    render.add_argument("--max-frames", type=_positive_int, default=Limits.max_frames,
                        metavar="N", help=f"refuse more frames (default {Limits.max_frames})")
    render.add_argument("--max-pixels", type=_positive_int, default=Limits.max_pixels,
                        metavar="N",
                        help="refuse larger canvases: pixels times the --aa samples of each "
                        f"(default {Limits.max_pixels})")
    render.add_argument("--max-mesh-triangles", type=_positive_int,
                        default=Limits.max_mesh_triangles, metavar="N",
                        help=f"refuse bigger mesh files (default {Limits.max_mesh_triangles})")
    render.add_argument("--max-animation-gib", type=_positive_float,
                        default=Limits.max_animation_gib, metavar="GIB",
                        help="refuse renders that would hold more in memory at once: frames, "
                        "and canvases with their --aa samples (default "
                        f"{Limits.max_animation_gib:g})")
    _add_mesh_path(render)
    _add_skip_unknown(render)
    render.add_argument("--open", action="store_true",
                        help="open the result in the system's viewer when it is written")
    render.add_argument("-q", "--quality", choices=tuple(defaults.QUALITY),
                        help="a preset of size, steps and samples, as manim's: low (half the "
                        "size, 20 steps), medium (the script as written), high (twice the "
                        "size, 200 steps, 2x2 samples); --size and --steps override it")
    render.add_argument("--quiet", action="store_true", help="print only errors")
    _add_view(render)
    render.add_argument("--stats", action="store_true",
                        help="print render statistics at the end: triangles, pixels, time "
                             "per stage (printed even with --quiet)")
    render.add_argument("--no-color", action="store_true", help=argparse.SUPPRESS)


def _add_view(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--view", choices=defaults.VIEWS,
                        help="draw a stage of the pipeline instead of the picture: depth "
                        "(the z-buffer, near bright), normals (as RGB), culling (back faces "
                        "in magenta), edges (the triangles' edges over the picture), lines "
                        "(a colour per source line, with a legend)")


def _percent(text: str) -> float:
    try:
        value = float(text.rstrip("%"))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected a percentage such as 0.5, got {text!r}"
                                         ) from exc
    if not 0 <= value <= 100:
        raise argparse.ArgumentTypeError("must be between 0 and 100")
    return value


def _add_steps_flags(steps: argparse.ArgumentParser) -> None:
    steps.add_argument("script", type=Path, help="the .mdl script")
    steps.add_argument("-o", "--output", type=Path, default=Path("."), metavar="PATH",
                       help="a folder (the animation is NAME_steps.gif in it; default: the "
                       "current folder) or the animation's file: .gif, .png (APNG), .webp, "
                       ".mp4")
    steps.add_argument("--frame", type=_frame_number, metavar="N", dest="frame_range",
                       help="for an animation: build frame N (default 0)")
    steps.add_argument("--fps", type=_positive_float, default=defaults.STEPS_FPS,
                       help=f"steps a second (default {defaults.STEPS_FPS:g})")
    steps.add_argument("--size", type=_size, metavar="WxH", help="override the canvas size")
    steps.add_argument("--steps", type=_steps,
                       help=f"tessellation steps (default {defaults.DEFAULT_STEPS})")
    _add_view(steps)
    _add_mesh_path(steps)
    _add_skip_unknown(steps)
    steps.add_argument("--quiet", action="store_true", help="print only errors")
    steps.add_argument("--no-color", action="store_true", help=argparse.SUPPRESS)


def _add_diff_flags(diff: argparse.ArgumentParser) -> None:
    diff.add_argument("pictures", type=Path, nargs="+", metavar="A",
                      help="a picture (PNG, PPM, any image), an MDL script (rendered first) "
                      "or a folder of them (a class: one line each)")
    diff.add_argument("reference", type=Path, metavar="B",
                      help="the reference: a picture or a script")
    diff.add_argument("-o", "--output", type=Path, metavar="PATH",
                      help="write the differences (red over a faded A) to this picture, or, "
                      "for several, into this folder")
    diff.add_argument("--tolerance", type=_percent, default=defaults.DIFF_TOLERANCE,
                      metavar="PERCENT", help="the share of pixels each measure may miss "
                      f"(default {defaults.DIFF_TOLERANCE:g}%%: the course's 99.5%%)")
    diff.add_argument("--frame", type=_frame_number, metavar="N", dest="frame_range",
                      help="for an animation script: compare frame N (default 0)")
    _add_mesh_path(diff)
    _add_skip_unknown(diff)
    diff.add_argument("--no-color", action="store_true", help=argparse.SUPPRESS)


def _add_gallery_flags(gallery: argparse.ArgumentParser) -> None:
    gallery.add_argument("folders", type=Path, nargs="+", metavar="FOLDER",
                         help="folders of MDL scripts (a class's repositories)")
    gallery.add_argument("-o", "--output", type=Path, default=Path("gallery"), metavar="SITE",
                         help="the site's folder (default: gallery); open SITE/index.html")
    gallery.add_argument("--workers", type=_positive_int, metavar="N",
                         help="scripts rendered at once (default: all cores)")
    gallery.add_argument("--cluster", metavar="ADDRESS",
                         help="render the scripts on a Dask cluster (tcp://host:8786 or "
                         "local:N); its workers must see the folders at the same paths")
    gallery.add_argument("--time-limit", type=_positive_float,
                         default=defaults.GALLERY_SECONDS, metavar="SECONDS",
                         help="a script still rendering after this long is stopped (default "
                         f"{defaults.GALLERY_SECONDS:g})")
    gallery.add_argument("--memory-mib", type=_positive_int,
                         default=defaults.GALLERY_MEMORY_MIB, metavar="MIB",
                         help="memory a script may use (default "
                         f"{defaults.GALLERY_MEMORY_MIB})")
    gallery.add_argument("--max-frames", type=_positive_int,
                         default=defaults.GALLERY_MAX_FRAMES, metavar="N",
                         help=f"refuse longer animations (default {defaults.GALLERY_MAX_FRAMES})")
    gallery.add_argument("--steps", type=_steps, default=defaults.DEFAULT_STEPS,
                         help=f"tessellation steps (default {defaults.DEFAULT_STEPS})")
    gallery.add_argument("--playground", default=defaults.PLAYGROUND, metavar="URL",
                         help="the playground the cards' links open (default "
                         f"{defaults.PLAYGROUND})")
    gallery.add_argument("--quiet", action="store_true", help="print only errors")
    gallery.add_argument("--no-color", action="store_true", help=argparse.SUPPRESS)


def _folders(text: str) -> list[Path]:
    """One --mesh-path's folders, split on os.pathsep."""
    return [Path(d) for d in text.split(os.pathsep) if d]


def _add_mesh_path(parser: argparse.ArgumentParser) -> None:
    # ``args.mesh_path``: every flag's folders in order, as one list of paths
    parser.add_argument("--mesh-path", action="extend", type=_folders, default=[],
                        metavar="DIRS", help="more folders to look for mesh files in "
                        f"(repeatable, or several joined by '{os.pathsep}')")


class _Parser(argparse.ArgumentParser):
    """argparse, with "did you mean" for a misspelt choice (``moviola rendr x.mdl``)."""

    def error(self, message: str) -> typing.NoReturn:
        m = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        near = m and closest(m.group(1), re.findall(r"'([^']*)'", m.group(2)))
        if message.startswith("argument -q/--quality") and not near:
            message += " (-q is --quality, as in manim; to print only errors use --quiet)"
        super().error(f"{message}; did you mean '{near}'?" if near else message)


def build_parser(epilog: str) -> argparse.ArgumentParser:
    """The ``moviola`` command's parser; ``epilog`` (the exit codes) ends each help."""
    parser = _Parser(
        prog="moviola", description="Compile and render MDL scene and animation scripts.",
        epilog=epilog, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"moviola {__version__}")
    parser.add_argument("--no-color", action="store_true", help="plain diagnostics, no colour")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    render = sub.add_parser("render", help="render a script to images or an animation",
                            epilog=epilog)
    _add_render_flags(render)
    watch = sub.add_parser("watch", help="re-render a script every time it is saved",
                           epilog=epilog)
    _add_render_flags(watch)

    check = sub.add_parser("check", help="compile only and report every diagnostic")
    check.add_argument("scripts", type=Path, nargs="+", metavar="script")
    _add_mesh_path(check)
    check.add_argument("--no-color", action="store_true", help=argparse.SUPPRESS)
    _add_skip_unknown(check)

    tokens = sub.add_parser("tokens", help="print the token stream of a script")
    tokens.add_argument("script", type=Path)
    serve = sub.add_parser("serve", help="the playground: a web page that renders MDL as "
                           "you type (needs the serve extra)")
    serve_command.add_flags(serve)
    steps = sub.add_parser("steps", help="the scene built up: an animation with one frame per "
                           "drawing command", epilog=epilog)
    _add_steps_flags(steps)
    diff = sub.add_parser("diff", help="compare a picture (or a script's) with a reference, "
                          "by the course's measures", epilog=epilog)
    _add_diff_flags(diff)
    gallery = sub.add_parser("gallery", help="a class's scripts as a static web page of "
                             "pictures, warnings and errors", epilog=epilog)
    _add_gallery_flags(gallery)
    return parser


def chosen(args: argparse.Namespace) -> set[str]:
    """The settings the command line chose rather than left to their defaults."""
    return {name for name in ("format", "fps") if getattr(args, name, None) is not None}


def settings_from(args: argparse.Namespace) -> RenderSettings:
    limits = replace(Limits(), max_frames=args.max_frames, max_pixels=args.max_pixels,
                     max_mesh_triangles=args.max_mesh_triangles,
                     max_animation_gib=args.max_animation_gib)
    quality = defaults.QUALITY[args.quality or "medium"]
    output_dir, output_name = naming.split(args.output)
    return RenderSettings(
        output_dir=output_dir, output_name=output_name,
        background=args.background or (0, 0, 0), transparent=args.transparent,
        steps=args.steps or quality.steps, workers=args.workers,
        scale=quality.scale,
        fps=args.fps or defaults.DEFAULT_FPS,
        format=args.format or defaults.DEFAULT_ANIMATION_FORMAT, size=args.size,
        force=args.force, frame_range=args.frame_range, quiet=args.quiet,
        limits=limits, allow_anywhere=getattr(args, "allow_anywhere", False),
        aa=args.aa or quality.samples, max_depth=args.max_depth, view=args.view)
