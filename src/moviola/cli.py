"""The ``moviola`` command: render, check, tokens, watch, serve.

Input: the command line.
Knows: the subcommands and their flags, how diagnostics are shown, and every exit code (here, and
only here).
Output: files rendered, messages on stderr, an exit code.
"""

from __future__ import annotations

import argparse
import gc
import importlib.util
import os
import re
import sys
import time
import typing
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from moviola import __version__, naming
from moviola import settings as defaults
from moviola.diagnostics import CompileError, Diagnostic, bounded, closest, render_all, summary
from moviola.settings import Limits, RenderSettings
from moviola.signals import Sigterm, Terminated, sigterm_stops_cleanly

if typing.TYPE_CHECKING:
    from moviola import engine
    from moviola.display import Displayer

# Exit codes (sysexits.h where one fits).
EXIT_OK = 0
EXIT_USAGE = 2
EXIT_DATAERR = 65  # the script (or a file it names) has errors
EXIT_NOINPUT = 66  # the script file cannot be read
EXIT_UNAVAILABLE = 69  # the cluster cannot be reached or went away, or a frame failed on it
EXIT_SOFTWARE = 70  # a bug in Moviola
EXIT_CANTCREAT = 73  # an output file cannot be written
EXIT_INTERRUPTED = 130  # Ctrl-C (SIGINT): 128 + 2, as shells report it
EXIT_TERMINATED = 143  # SIGTERM (kill, a job scheduler's time limit): 128 + 15

EPILOG = """exit codes: 0 ok, 2 bad command line (or the extra it needs, e.g. mp4, is missing),
65 errors in the script, 66 script not readable, 69 cluster unavailable or a frame failed on
it, 70 internal error, 73 output not writable, 130 interrupted (Ctrl-C), 143 terminated
(SIGTERM); watch and serve: 130 or 143 when stopped, as render"""


class Console:
    """Where messages go: stderr, coloured only on a terminal (and never with --no-color);
    what they echo of the user's input is ``bounded`` (cut, control characters escaped)."""

    def __init__(self, color: bool, quiet: bool) -> None:
        self.color = color
        self.quiet = quiet

    def info(self, message: str) -> None:
        if not self.quiet:
            print(bounded(message), file=sys.stderr)

    def error(self, message: str) -> None:
        prefix = "\x1b[1;31merror:\x1b[0m" if self.color else "error:"
        print(f"{prefix} {bounded(message)}", file=sys.stderr)

    def diagnostics(self, diags: Sequence[Diagnostic], sources: dict[str, str]) -> None:
        if diags:
            print(render_all(diags, sources, color=self.color), file=sys.stderr)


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
    if not 0 <= value <= 100:
        raise argparse.ArgumentTypeError("must be between 0 and 100")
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
                        help="the background is transparent (PNG, APNG, WebP; GIF: a "
                        "transparent colour)")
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
    render.add_argument("--resume", action="store_true", help=argparse.SUPPRESS)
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
                        help=f"refuse larger canvases (default {Limits.max_pixels} pixels)")
    render.add_argument("--max-mesh-triangles", type=_positive_int,
                        default=Limits.max_mesh_triangles, metavar="N",
                        help=f"refuse bigger mesh files (default {Limits.max_mesh_triangles})")
    render.add_argument("--max-animation-gib", type=_positive_float,
                        default=Limits.max_animation_gib, metavar="GIB",
                        help="refuse renders that would hold more frames in memory at once "
                             f"(default {Limits.max_animation_gib:g})")
    _add_mesh_path(render)
    _add_skip_unknown(render)
    render.add_argument("--open", action="store_true",
                        help="open the result in the system's viewer when it is written")
    render.add_argument("-q", "--quality", choices=tuple(defaults.QUALITY),
                        help="a preset of size, steps and samples, as manim's: low (half the "
                        "size, 20 steps), medium (the script as written), high (twice the "
                        "size, 200 steps, 2x2 samples); --size and --steps override it")
    render.add_argument("--quiet", action="store_true", help="print only errors")
    render.add_argument("--stats", action="store_true",
                        help="print render statistics at the end: triangles, pixels, time "
                             "per stage (printed even with --quiet)")
    render.add_argument("--no-color", action="store_true", help=argparse.SUPPRESS)


def _add_mesh_path(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--mesh-path", action="append", default=[], metavar="DIRS",
                        help="more folders to look for mesh files in (repeatable, or "
                             f"several joined by '{os.pathsep}')")


def mesh_folders(args: argparse.Namespace) -> list[Path]:
    """The --mesh-path folders in order, each flag split on os.pathsep."""
    return [Path(d) for flag in args.mesh_path for d in flag.split(os.pathsep) if d]


class _Parser(argparse.ArgumentParser):
    """argparse, with "did you mean" for a misspelt choice (``moviola rendr x.mdl``)."""

    def error(self, message: str) -> typing.NoReturn:
        m = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        near = m and closest(m.group(1), re.findall(r"'([^']*)'", m.group(2)))
        if message.startswith("argument -q/--quality") and not near:
            message += " (-q is --quality, as in manim; to print only errors use --quiet)"
        super().error(f"{message}; did you mean '{near}'?" if near else message)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="moviola", description="Compile and render MDL scene and animation scripts.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"moviola {__version__}")
    parser.add_argument("--no-color", action="store_true", help="plain diagnostics, no colour")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    render = sub.add_parser("render", help="render a script to images or an animation",
                            epilog=EPILOG)
    _add_render_flags(render)
    watch = sub.add_parser("watch", help="re-render a script every time it is saved",
                           epilog=EPILOG)
    _add_render_flags(watch)

    check = sub.add_parser("check", help="compile only and report every diagnostic")
    check.add_argument("scripts", type=Path, nargs="+", metavar="script")
    _add_mesh_path(check)
    check.add_argument("--no-color", action="store_true", help=argparse.SUPPRESS)
    _add_skip_unknown(check)

    tokens = sub.add_parser("tokens", help="print the token stream of a script")
    tokens.add_argument("script", type=Path)
    from moviola.serve import command as serve  # the flags only: no web imports

    serve.add_parser(sub)
    return parser


def _console(args: argparse.Namespace) -> Console:
    color = (not getattr(args, "no_color", False) and sys.stderr.isatty()
             and "NO_COLOR" not in os.environ)
    return Console(color=color, quiet=getattr(args, "quiet", False))


def main(argv: Sequence[str] | None = None) -> int:
    with sigterm_stops_cleanly() as sigterm:
        code = _main(argv, sigterm)
    # Nothing is left to free that matters: skipping the final collection of every object the
    # render made shortens a short command's exit by about a tenth of a second.
    gc.freeze()
    return code


def run() -> typing.NoReturn:
    """The ``moviola`` command as a process (the console script, ``python -m moviola``):
    ``main``, then the exit without the interpreter's teardown.

    Freeing every module and object of a render at exit is ~35 ms of a ~0.3 s still, for
    nothing: the OS frees it all. So once the exit handlers have run and stdout and stderr
    are flushed and closed (a failed flush, e.g. a closed pipe, is exit code 120, as in
    Python's own exit), the process ends with ``os._exit``. Files are closed by then: every
    writer closes its own. If a thread that Python's exit would wait for is still running,
    the ordinary exit is taken.

    OpenBLAS, which NumPy loads, starts a thread per core at import (~25 ms of CPU in a still);
    Moviola's matrix products are small and its frames already run on every core, so the
    command asks for one unless the user's environment says otherwise.
    """
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    code = main()
    import atexit
    import threading

    if any(t.is_alive() and not t.daemon for t in threading.enumerate()
           if t is not threading.main_thread()):
        raise SystemExit(code)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
            stream.close()
        except (OSError, ValueError):
            code = code or 120
    os._exit(code)


def _main(argv: Sequence[str] | None, sigterm: Sigterm) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    console = _console(args)
    if args.command is None:
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    try:
        if args.command == "render":
            return cmd_render(args, console)
        if args.command == "watch":
            from moviola.watch import watch

            return watch(args.script, lambda: cmd_render(args, console), console)
        if args.command == "check":
            return cmd_check(args, console)
        if args.command == "serve":
            return cmd_serve(args, console)
        return cmd_tokens(args, console)
    except KeyboardInterrupt as stop:
        terminated = isinstance(stop, Terminated) or sigterm.received
        if args.command not in ("watch", "serve"):  # they have said "stopped watching/serving"
            console.error("terminated" if terminated else "interrupted")
        return EXIT_TERMINATED if terminated else EXIT_INTERRUPTED
    except BrokenPipeError:
        return EXIT_OK
    except Exception as exc:  # a bug in Moviola, never the user's fault
        if os.environ.get("MOVIOLA_DEBUG"):
            raise
        console.error(f"internal error: {type(exc).__name__}: {exc}")
        console.info("this is a bug in Moviola; set MOVIOLA_DEBUG=1 to see the traceback")
        return EXIT_SOFTWARE


def _read_script(path: Path, console: Console) -> str | None:
    if not path.is_file():  # /dev/zero would be read for ever, a FIFO would wait
        console.error(f"cannot read {path}: {_why_unreadable(path)}")
        return None
    try:
        return path.read_bytes().decode("utf-8", errors="replace")
    except OSError as exc:
        console.error(f"cannot read {path}: {exc.strerror or exc}")
        return None


def _why_unreadable(path: Path) -> str:
    if path.is_dir():
        return "is a folder, not a script"
    return "not a regular file (a device or a pipe)" if path.exists() else "no such file"


def cmd_check(args: argparse.Namespace, console: Console) -> int:
    from moviola.compiler import compile_file

    worst = EXIT_OK
    for path in args.scripts:
        if not path.is_file():
            console.error(f"cannot read {path}: {_why_unreadable(path)}")
            worst = max(worst, EXIT_NOINPUT)
            continue
        try:
            program = compile_file(path, mesh_path=mesh_folders(args),
                                   skip_unknown=args.skip_unknown,
                                   allow_anywhere=args.allow_anywhere)
        except CompileError as err:
            console.diagnostics(err.diagnostics, err.sources)
            console.info(f"{path}: {summary(err.diagnostics)}")
            worst = max(worst, EXIT_DATAERR)
            continue
        sources = {str(path): _read_script(path, console) or ""}
        console.diagnostics(program.warnings, sources)
        console.info(f"{path}: ok" + (f" ({summary(program.warnings)})"
                                      if program.warnings else ""))
    return worst


def cmd_serve(args: argparse.Namespace, console: Console) -> int:
    from moviola.serve import command as serve

    problem = serve.run(args)
    if problem is not None:
        console.error(problem)
        return EXIT_USAGE
    return EXIT_OK


def cmd_tokens(args: argparse.Namespace, console: Console) -> int:
    from moviola.compiler import format_tokens, tokenize

    text = _read_script(args.script, console)
    if text is None:
        return EXIT_NOINPUT
    try:
        print(format_tokens(tokenize(text, str(args.script))))
    except CompileError as err:
        console.diagnostics(err.diagnostics, err.sources)
        return EXIT_DATAERR
    return EXIT_OK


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
        aa=args.aa or quality.samples, max_depth=args.max_depth)


def _progress(console: Console, frames: int) -> tuple[object, object]:
    """A rich progress bar on a terminal for animations; nothing otherwise."""
    if console.quiet or frames <= 1 or not sys.stderr.isatty():
        return None, None
    from rich.progress import Progress

    bar = Progress(transient=True)
    task = bar.add_task("rendering", total=frames)
    return bar, lambda done, total: bar.update(task, completed=done, total=total)


def _report_written(console: Console, result: engine.RenderResult, animated: bool,
                    pattern: str | None, show: Displayer) -> None:
    frames = [p for p in result.written if animated and naming.is_frame_file(p, pattern)]
    shown = [p for p in show.written if p not in show.noted]  # the display's note said the rest
    if result.reused:
        kept = result.reused
        console.info(f"kept {len(kept)} frames already current (first: frame {kept[0]}); "
                     "--force renders them again")
    # A set: a list's "in" made 10,000 frames take half a minute.
    framed = set(frames) | set(show.written)
    for path in result.written:
        if path not in framed:
            console.info(f"wrote {path}")
    if len(shown) == 1:
        console.info(f"wrote {shown[0]}")
    elif shown:
        more = " more" if show.noted else ""
        console.info(f"wrote {len(shown)}{more} displays: {shown[0]} … {shown[-1].name}")
    if frames:
        console.info(f"wrote {len(frames)} frames: {frames[0]} … {frames[-1].name}")
    for note in result.notes:
        console.info(f"note: {note}")


def _shown(written: Sequence[Path], animated: bool, pattern: str | None) -> Path:
    """What ``--open`` opens: the animation file, else the last still written."""
    whole = [p for p in written if not (animated and naming.is_frame_file(p, pattern))]
    return (whole or list(written))[-1]


def cmd_render(args: argparse.Namespace, console: Console) -> int:
    from moviola import engine, flags
    from moviola.compiler import compile_file
    from moviola.display import Displayer, open_file
    from moviola.geometry.meshes import MeshError

    if not args.script.is_file():
        console.error(f"cannot read {args.script}: {_why_unreadable(args.script)}")
        return EXIT_NOINPUT
    try:
        settings = settings_from(args)
    except naming.NamingError as exc:
        console.error(str(exc))
        return EXIT_USAGE
    began = time.perf_counter()
    try:
        program = compile_file(args.script, max_frames=settings.limits.max_frames,
                               max_pixels=settings.limits.max_pixels,
                               mesh_path=mesh_folders(args),
                               skip_unknown=getattr(args, "skip_unknown", False),
                               allow_anywhere=settings.allow_anywhere)
        settings = naming.resolve(program, settings, args.format)
        extra = engine.missing_extra(program, settings)
        if extra is not None:  # the set-up's problem, not the script's
            console.diagnostics([extra], {})
            return EXIT_USAGE
        engine.preflight(program, settings)
    except naming.NamingError as exc:
        console.error(str(exc))
        return EXIT_USAGE
    except CompileError as err:
        console.diagnostics(err.diagnostics, err.sources)
        console.info(f"{args.script}: {summary(err.diagnostics)}; nothing was rendered")
        return EXIT_DATAERR
    compiled = time.perf_counter() - began
    sources = {str(args.script): _read_script(args.script, console) or ""}
    console.diagnostics(program.warnings, sources)
    console.diagnostics(flags.notes(program, settings, chosen(args)), sources)
    bar, progress = _progress(console, program.frames)
    show = Displayer(settings.output_dir, note=console.info)
    started = time.perf_counter()
    if args.resume:
        console.info("warning: --resume is no longer needed: frames whose files are current "
                     "are always kept (--force renders them again)")
    where = {"cluster": args.cluster, "shared_dir": args.shared_dir}
    if args.cluster is not None and importlib.util.find_spec("distributed") is not None:
        from moviola.cluster import quiet_logs

        quiet_logs()
    try:
        if bar is not None:
            with bar:  # type: ignore[attr-defined]
                result = engine.render(program, settings, show, progress,  # type: ignore[arg-type]
                                       **where)
        else:
            result = engine.render(program, settings, show, **where)
    except MeshError as exc:
        console.error(str(exc))
        return EXIT_DATAERR
    except engine.RenderError as exc:  # the cluster is gone, or a frame failed on it
        console.error(str(exc))
        return EXIT_UNAVAILABLE
    except OSError as exc:
        console.error(f"cannot write output: {exc.strerror or exc}"
                      + (f": {exc.filename}" if exc.filename else ""))
        return EXIT_CANTCREAT
    _report_written(console, result, program.animated, settings.output_name, show)
    rendered = len(result.indices) - len(result.reused)
    console.info(f"rendered {rendered} frame{'s' * (rendered != 1)} in "
                 f"{time.perf_counter() - started:.2f} s")
    if args.open and result.written:
        console.info(open_file(_shown(result.written, program.animated,
                                             settings.output_name)))
    if result.dropped:
        total = sum(result.dropped.values())
        console.info(f"warning: {total} triangles or lines with infinite or NaN coordinates "
                     f"were not drawn (in {len(result.dropped)} frame(s), first: frame "
                     f"{min(result.dropped)})")
    if not result.written and not result.reused:
        console.info("nothing written: the script has no save or display")
    if program.warnings:
        console.info(summary(program.warnings))
    if getattr(args, "stats", False):
        from moviola.stats import RenderStats

        print(RenderStats(tuple(result.stats.values()), compiled,
                          time.perf_counter() - began).table(), file=sys.stderr)
    return EXIT_OK
