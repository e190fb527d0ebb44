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
import sys
import time
import typing
from collections.abc import Sequence
from pathlib import Path

from moviola import arguments
from moviola.arguments import chosen, mesh_folders, settings_from
from moviola.diagnostics import CompileError, Diagnostic, bounded, render_all, summary
from moviola.output import naming
from moviola.signals import Sigterm, Terminated, sigterm_stops_cleanly

if typing.TYPE_CHECKING:
    from moviola import job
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
(SIGTERM); watch and serve: 130 or 143 when stopped, as render; serve: 2 also when it
cannot listen (its port is taken)"""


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


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    return arguments.build_parser(EPILOG, argv)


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
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser(argv)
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


def _progress(console: Console, frames: int) -> tuple[object, object]:
    """A rich progress bar on a terminal for animations; nothing otherwise."""
    if console.quiet or frames <= 1 or not sys.stderr.isatty():
        return None, None
    from rich.progress import Progress

    bar = Progress(transient=True)
    task = bar.add_task("rendering", total=frames)
    return bar, lambda done, total: bar.update(task, completed=done, total=total)


def _report_written(console: Console, result: job.RenderResult, animated: bool,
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
    from moviola import job, preflight
    from moviola.compiler import compile_file
    from moviola.display import Displayer, open_file
    from moviola.errors import RenderError
    from moviola.geometry.meshes import MeshError
    from moviola.output import caveats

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
        extra = preflight.missing_extra(program, settings)
        if extra is not None:  # the set-up's problem, not the script's
            console.diagnostics([extra], {})
            return EXIT_USAGE
        assets = preflight.check(program, settings)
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
    console.diagnostics(caveats.notes(program, settings, chosen(args)), sources)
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
                result = job.render(program, settings, assets, show,
                                    progress,  # type: ignore[arg-type]
                                       **where)
        else:
            result = job.render(program, settings, assets, show, **where)
    except MeshError as exc:
        console.error(str(exc))
        return EXIT_DATAERR
    except RenderError as exc:  # the cluster is gone, or a frame failed on it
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
