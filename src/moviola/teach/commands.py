"""The teaching subcommands of ``moviola``: ``steps``, ``diff`` and ``gallery``.

Input: their parsed arguments (``moviola.arguments`` declares the flags) and the console.
Knows: what each command does and says: ``steps`` writes the build-up animation; ``diff``
compares each picture (or script, rendered first) with the reference, one line each, and
writes the difference pictures; ``gallery`` makes the site and says what it made. Which
exit code each ending has is ``moviola.cli``'s: these return an ``Ending``.
Output: files, messages on the console, an ``Ending``.
"""

from __future__ import annotations

import argparse
import enum
from pathlib import Path
from typing import TYPE_CHECKING

from moviola.console import Console
from moviola.diagnostics import CompileError, summary
from moviola.settings import ANIMATION_SUFFIX, DEFAULT_STEPS, RenderSettings

if TYPE_CHECKING:
    import numpy as np


class Ending(enum.Enum):
    OK = "ok"
    DIFFERENT = "a picture differs from the reference"
    UNUSABLE = "a picture could not be had, or sizes differ"  # diff's 2
    USAGE = "bad command line"
    SCRIPT = "errors in the script"
    NO_INPUT = "input not readable"
    CANNOT_WRITE = "output not writable"
    UNAVAILABLE = "the cluster is unavailable"


# --- steps -----------------------------------------------------------------------------------

FORMAT_OF = {suffix: fmt for fmt, suffix in ANIMATION_SUFFIX.items()}


def steps_path(script: Path, output: Path) -> Path | str:
    """Where ``moviola steps`` writes: ``output`` if it names an animation file, else
    ``output/NAME_steps.gif``; a message when ``output`` names some other file."""
    if output.suffix.lower() in FORMAT_OF:
        return output
    if output.suffix and not output.is_dir():
        return (f"-o {output}: a build-up is an animation: give a folder or a "
                + ", ".join(ANIMATION_SUFFIX.values()) + " file")
    return output / f"{script.stem}_steps.gif"


def run_steps(args: argparse.Namespace, console: Console) -> Ending:
    from moviola import preflight
    from moviola.compiler import compile_file
    from moviola.errors import MissingExtra
    from moviola.mesh_cache import MeshCache
    from moviola.output.images import write_animation
    from moviola.teach.reels import Reel
    from moviola.teach.steps import build_up, drawing_steps

    if not args.script.is_file():
        console.error(f"cannot read {args.script}: no such file")
        return Ending.NO_INPUT
    target = steps_path(args.script, args.output)
    if isinstance(target, str):
        console.error(target)
        return Ending.USAGE
    settings = RenderSettings(write_files=False, quiet=True, size=args.size,
                              steps=args.steps or DEFAULT_STEPS, view=args.view)
    text = args.script.read_bytes().decode("utf-8", errors="replace")
    try:
        program = compile_file(args.script, mesh_path=args.mesh_path,
                               skip_unknown=args.skip_unknown,
                               allow_anywhere=args.allow_anywhere)
        assets = preflight.check(program, settings, MeshCache.from_environment())
    except CompileError as err:
        console.diagnostics(err.diagnostics, {str(args.script): text, **err.sources})
        console.info(f"{args.script}: {summary(err.diagnostics)}; nothing was drawn")
        return Ending.SCRIPT
    console.diagnostics(program.warnings, {str(args.script): text})
    frame = args.frame_range[0] if args.frame_range else 0
    if frame >= program.frames:
        console.error(f"--frame {frame}: {args.script} has {program.frames} frame"
                      f"{'s' * (program.frames != 1)} (0 to {program.frames - 1})")
        return Ending.USAGE
    if not drawing_steps(program):
        console.error(f"{args.script} draws nothing: there is nothing to build up")
        return Ending.SCRIPT
    reel = Reel()
    for image in build_up(program, settings, assets, frame, text):
        reel.add(image)
    try:
        write_animation(reel, target, FORMAT_OF[target.suffix.lower()], args.fps)
    except MissingExtra as exc:  # .mp4 without imageio-ffmpeg
        console.error(str(exc))
        return Ending.USAGE
    except OSError as exc:
        console.error(f"cannot write {target}: {exc.strerror or exc}")
        return Ending.CANNOT_WRITE
    console.info(f"wrote {target}: {len(reel)} steps, one per drawing command"
                 + (f" (frame {frame})" if program.animated else ""))
    return Ending.OK


# --- diff ------------------------------------------------------------------------------------


def _picture(path: Path, args: argparse.Namespace, console: Console, loud: bool
             ) -> np.ndarray | None:
    """The picture of ``path`` (a script is rendered; one in a class folder from its
    repository's folder, as the gallery does), or None once the reason is said."""
    from moviola import engine, preflight
    from moviola.compiler import compile_file
    from moviola.errors import MoviolaError
    from moviola.mesh_cache import MeshCache
    from moviola.teach import diff
    from moviola.teach.gallery import repository

    if not diff.is_script(path):
        try:
            return diff.read_picture(path)
        except diff.PictureError as exc:
            console.error(str(exc))
            return None
    if not path.is_file():
        console.error(f"cannot read {path}: no such file")
        return None
    tops = [top for top in args.pictures if top.is_dir() and path.is_relative_to(top)]
    try:
        program = compile_file(path, mesh_path=args.mesh_path, skip_unknown=args.skip_unknown,
                               allow_anywhere=args.allow_anywhere,
                               cwd=repository(tops[0], path) if tops else Path.cwd())
        frame = args.frame_range[0] if args.frame_range else 0
        settings = RenderSettings(write_files=False, quiet=True, frame_range=(frame, frame + 1))
        assets = preflight.check(program, settings, MeshCache.from_environment())
        image: np.ndarray = engine.render_frame(program, frame, settings, assets).image
        return image
    except CompileError as err:
        if loud:
            console.diagnostics(err.diagnostics, err.sources)
        console.error(f"cannot render {path}: {summary(err.diagnostics)}")
    except MoviolaError as exc:  # a mesh that does not load
        console.error(f"cannot render {path}: {exc}")
    return None


def _difference_path(args: argparse.Namespace, path: Path, several: bool) -> Path | None:
    if args.output is None:
        return None
    if not several:
        return args.output if args.output.suffix else args.output / f"{path.name}.diff.png"
    for given in args.pictures:  # mirror the class folder's layout
        if given.is_dir() and path.is_relative_to(given):
            return args.output / path.relative_to(given).parent / f"{path.name}.diff.png"
    return args.output / f"{path.name}.diff.png"


def run_diff(args: argparse.Namespace, console: Console) -> Ending:
    from moviola.output.images import write_image
    from moviola.teach import diff

    reference = _picture(args.reference, args, console, loud=True)
    if reference is None:
        return Ending.UNUSABLE
    skip = [args.output] if args.output is not None and not args.output.suffix else []
    inputs = diff.found(args.pictures, skip=skip)
    several = len(inputs) > 1 or any(p.is_dir() for p in args.pictures)
    worst = Ending.OK
    for path in inputs:
        picture = _picture(path, args, console, loud=not several)
        if picture is None:
            worst = Ending.UNUSABLE
            continue
        try:
            found = diff.compare(picture, reference, args.tolerance / 100)
        except diff.SizeError as exc:
            console.error(f"{path}: {exc} (the reference {args.reference})")
            worst = Ending.UNUSABLE
            continue
        verdict = "matches" if found.passed else "DIFFERS"
        print(f"{path}: {verdict}: {found.line()}")
        if not found.passed and worst is Ending.OK:
            worst = Ending.DIFFERENT
        out = _difference_path(args, path, several)
        if out is not None:
            try:
                write_image(diff.difference_picture(picture, reference), out)
            except OSError as exc:
                console.error(f"cannot write {out}: {exc.strerror or exc}")
                return Ending.CANNOT_WRITE
    if not inputs:
        console.error("no pictures or scripts found in " + ", ".join(map(str, args.pictures)))
        return Ending.UNUSABLE
    return worst


# --- gallery ---------------------------------------------------------------------------------


def run_gallery(args: argparse.Namespace, console: Console) -> Ending:
    import os

    from moviola.errors import MissingExtra, RenderError
    from moviola.teach import gallery
    from moviola.teach.cards import Budget

    missing = [f for f in args.folders if not f.is_dir()]
    if missing:
        console.error(f"{missing[0]} is not a folder")
        return Ending.NO_INPUT
    budget = Budget(args.time_limit, args.memory_mib, args.max_frames, args.steps)
    workers = args.workers or os.cpu_count() or 1

    def progress(done: int, total: int) -> None:
        if done % 50 == 0 or done == total:
            console.info(f"{done} of {total} scripts")

    try:
        made = gallery.make(args.folders, args.output, budget, workers, args.cluster,
                            args.playground, progress)
    except (gallery.SiteError, MissingExtra) as exc:  # MissingExtra: --cluster without Dask
        console.error(str(exc))
        return Ending.USAGE
    except RenderError as exc:
        console.error(str(exc))
        return Ending.UNAVAILABLE
    except OSError as exc:
        console.error(f"cannot write the site: {exc.strerror or exc}"
                      + (f": {exc.filename}" if exc.filename else ""))
        return Ending.CANNOT_WRITE
    console.info(made.line())
    console.info(f"open {args.output / 'index.html'}")
    return Ending.OK
