"""The ``moviola`` command: render, check, tokens, watch, serve, steps, diff, gallery.

Input: the command line.
Knows: the subcommands and their flags (``arguments``), and every exit code (here, and only
here); messages go through ``console``.
Output: files rendered, messages on stderr, an exit code.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import typing
from collections.abc import Sequence
from pathlib import Path

from moviola import arguments
from moviola.arguments import chosen, settings_from
from moviola.console import Console, console_for
from moviola.diagnostics import CompileError, summary
from moviola.output import naming
from moviola.signals import STOPPED, Sigterm, Terminated, sigterm_stops_cleanly

if typing.TYPE_CHECKING:
    from moviola import job
    from moviola.assets import Assets
    from moviola.display import Displayer
    from moviola.program import ops
    from moviola.settings import RenderSettings

# Exit codes (sysexits.h where one fits).
EXIT_OK = 0
EXIT_DIFFERENT = 1  # diff: a picture differs from its reference (as diff(1) and cmp(1))
EXIT_USAGE = 2
EXIT_DATAERR = 65  # the script (or a file it names) has errors
EXIT_NOINPUT = 66  # the script file cannot be read
EXIT_UNAVAILABLE = 69  # the cluster cannot be reached or went away, or a frame failed on it
EXIT_SOFTWARE = 70  # a bug in Moviola
EXIT_OSERR = 71  # the system refused the memory a render needs
EXIT_CANTCREAT = 73  # an output file cannot be written
EXIT_INTERRUPTED = 130  # Ctrl-C (SIGINT): 128 + 2, as shells report it
EXIT_TERMINATED = 143  # SIGTERM (kill, a job scheduler's time limit): 128 + 15

EPILOG = """exit codes: 0 ok, 2 bad command line (or an extra it needs, mp4, serve or cluster,
is not installed), 65 errors in the script, 66 script not readable, 69 cluster unavailable or
a frame failed on it, 70 internal error, 71 out of memory, 73 output not writable,
130 interrupted (Ctrl-C), 143 terminated (SIGTERM); watch and serve: 130 or 143 when
stopped, as render; serve: 2 also when it cannot listen (its port is taken); diff: 0 the
pictures match, 1 one differs, 2 one cannot be read or rendered, or the sizes differ"""


def build_parser() -> argparse.ArgumentParser:
    return arguments.build_parser(EPILOG)


def main(argv: Sequence[str] | None = None) -> int:
    """The command's run, its exit code returned; a Ctrl-C (or SIGTERM) at any moment of it,
    parsing the command line included, is its one line and 130 (143), never a traceback."""
    with sigterm_stops_cleanly() as sigterm:
        try:
            code = _main(argv, sigterm)
            if sigterm.received and code != EXIT_TERMINATED:  # caught and dropped on the way
                Console(color=False, quiet=False).error("terminated")  # (as process.py says)
                return EXIT_TERMINATED
            return code
        except KeyboardInterrupt as stop:  # before a command's own handler is in place
            console = Console(color=False, quiet=False)
            argv = sys.argv[1:] if argv is None else argv
            command = next((a for a in argv if not a.startswith("-")), None)
            if command in STOPPED:  # what they say however they stop
                console.info(STOPPED[command])
                return _stopped(stop, sigterm, command, console)
            return _stopped(stop, sigterm, None, console)


def _interrupt_inside(exc: BaseException) -> KeyboardInterrupt | None:
    """The Ctrl-C (or SIGTERM) that ``exc`` was raised from, if any: Python 3.11 turns one
    that strikes while a class is made (a dataclass field's ``__set_name__``, as a module
    loads) into a RuntimeError whose cause it is."""
    seen: set[int] = set()
    cause = exc.__cause__ or exc.__context__
    while cause is not None and id(cause) not in seen:
        if isinstance(cause, KeyboardInterrupt):
            return cause
        seen.add(id(cause))
        cause = cause.__cause__ or cause.__context__
    return None


def _stopped(stop: KeyboardInterrupt, sigterm: Sigterm, command: str | None,
             console: Console) -> int:
    """The line and exit code of a Ctrl-C or SIGTERM (watch and serve have said theirs)."""
    terminated = isinstance(stop, Terminated) or sigterm.received
    if command not in ("watch", "serve"):
        console.error("terminated" if terminated else "interrupted")
    return EXIT_TERMINATED if terminated else EXIT_INTERRUPTED


def _main(argv: Sequence[str] | None, sigterm: Sigterm) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser()
    args = parser.parse_args(argv)
    console = console_for(args)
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
        if args.command in ("steps", "diff", "gallery"):
            return cmd_teach(args, console)
        return cmd_tokens(args, console)
    except KeyboardInterrupt as stop:
        return _stopped(stop, sigterm, args.command, console)
    except BrokenPipeError:
        return EXIT_OK
    except MemoryError:
        console.error("out of memory: the system refused the memory this needs (a smaller "
                      "--size or --aa, or fewer --workers, need less)")
        return EXIT_OSERR
    except Exception as exc:  # a bug in Moviola, never the user's fault
        wrapped = _interrupt_inside(exc)
        if wrapped is not None:
            return _stopped(wrapped, sigterm, args.command, console)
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
            program = compile_file(path, mesh_path=args.mesh_path,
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


def cmd_teach(args: argparse.Namespace, console: Console) -> int:
    """``steps``, ``diff`` and ``gallery`` (``moviola.teach.commands``), each ending's code."""
    from moviola.teach import commands
    from moviola.teach.commands import Ending

    run = {"steps": commands.run_steps, "diff": commands.run_diff,
           "gallery": commands.run_gallery}[args.command]
    codes = {Ending.OK: EXIT_OK, Ending.DIFFERENT: EXIT_DIFFERENT, Ending.UNUSABLE: EXIT_USAGE,
             Ending.USAGE: EXIT_USAGE, Ending.SCRIPT: EXIT_DATAERR,
             Ending.NO_INPUT: EXIT_NOINPUT, Ending.CANNOT_WRITE: EXIT_CANTCREAT,
             Ending.UNAVAILABLE: EXIT_UNAVAILABLE}
    return codes[run(args, console)]


def cmd_tokens(args: argparse.Namespace, console: Console) -> int:
    from moviola.compiler import format_tokens, read_script, tokenize

    if not args.script.is_file():
        console.error(f"cannot read {args.script}: {_why_unreadable(args.script)}")
        return EXIT_NOINPUT
    try:
        listing = format_tokens(tokenize(read_script(args.script), str(args.script)))
    except CompileError as err:
        console.diagnostics(err.diagnostics, err.sources)
        return EXIT_DATAERR
    return EXIT_OK if _printed(listing, console) else EXIT_CANTCREAT


def _printed(text: str, console: Console) -> bool:
    """``text`` on the standard output; False, said, when it refuses it (a full disk,
    /dev/full). A reader that stopped (``| head``) is _main's: not an error."""
    try:
        print(text)
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as exc:
        console.error(f"cannot write to the standard output: {exc.strerror or exc}")
        return False
    return True


def _progress(console: Console, frames: int) -> tuple[object, object]:
    """A rich progress bar on a terminal for animations; nothing otherwise."""
    if console.quiet or frames <= 1 or not sys.stderr.isatty():
        return None, None
    from rich.progress import Progress

    bar = Progress(transient=True)
    task = bar.add_task("rendering", total=frames)
    return bar, lambda done, total: bar.update(task, completed=done, total=total)


def _plural(count: int, word: str) -> str:
    return f"{count} {word}{'s' * (count != 1)}"


def _report_written(console: Console, result: job.RenderResult, animated: bool,
                    pattern: str | None, show: Displayer) -> None:
    """Every file written: one line each, the frames and their POV-Ray scenes as a run."""
    framed = [p for p in result.written if animated and naming.is_frame_file(p, pattern)]
    runs = {"frame": [p for p in framed if p.suffix != ".pov"],
            "POV-Ray scene": [p for p in framed if p.suffix == ".pov"]}
    shown = [p for p in show.written if p not in show.noted]  # the display's note said the rest
    if result.reused:
        kept = result.reused
        console.info(f"kept {_plural(len(kept), 'frame')} already current (first: frame "
                     f"{kept[0]}); --force renders them again")
    # A set: a list's "in" made 10,000 frames take half a minute.
    listed = set(framed) | set(show.written)
    for path in result.written:
        if path not in listed:
            console.info(f"wrote {path}")
    if len(shown) == 1:
        console.info(f"wrote {shown[0]}")
    elif shown:
        more = " more" if show.noted else ""
        console.info(f"wrote {len(shown)}{more} displays: {shown[0]} … "
                     f"{shown[-1].name}")
    for word, paths in runs.items():
        if len(paths) == 1:
            console.info(f"wrote 1 {word}: {paths[0]}")
        elif paths:
            console.info(f"wrote {_plural(len(paths), word)}: {paths[0]} … "
                         f"{paths[-1].name}")
    for note in result.notes:
        console.info(f"note: {note}")


def _shown(written: Sequence[Path], animated: bool, pattern: str | None) -> Path:
    """What ``--open`` opens: the animation file, else the last still written."""
    pictures = [p for p in written if p.suffix not in (".pov", ".ini")]
    whole = [p for p in pictures if not (animated and naming.is_frame_file(p, pattern))]
    return (whole or pictures or list(written))[-1]


def _unwritable(exc: OSError) -> str:
    """Why an output file cannot be written, in words: a folder on its way that is a file
    or a device (``-o /dev/full``) is named as such, not as "File exists"."""
    name = Path(exc.filename) if exc.filename else None
    if isinstance(exc, FileExistsError | NotADirectoryError) and name is not None:
        for folder in name.parents:
            if folder.exists() and not folder.is_dir():
                kind = "a file" if folder.is_file() else "a device or a pipe"
                return f"cannot write {name}: {folder} is {kind}, not a folder"
    where = f": {name}" if name is not None else ""
    return f"cannot write output: {exc.strerror or exc}{where}"


def _quiet_mesh_library(program: ops.Program) -> None:
    """trimesh's log lines (a file's normals it could not read, with a traceback) are not
    the command's to show: a mesh that cannot be used has its one line (``MeshError``)."""
    from moviola.program import ops

    if any(isinstance(op, ops.Mesh) for op in program.ops):
        import logging

        logging.getLogger("trimesh").setLevel(logging.CRITICAL + 1)


def _compile(args: argparse.Namespace, console: Console
             ) -> tuple[ops.Program, RenderSettings, Assets] | int:
    """The script compiled and checked for this render, or the exit code of why not."""
    from moviola import preflight
    from moviola.compiler import compile_file
    from moviola.mesh_cache import MeshCache

    try:
        settings = settings_from(args)
        program = compile_file(args.script, max_frames=settings.limits.max_frames,
                               max_pixels=settings.limits.max_pixels,
                               mesh_path=args.mesh_path,
                               skip_unknown=getattr(args, "skip_unknown", False),
                               allow_anywhere=settings.allow_anywhere)
        settings = naming.resolve(program, settings, args.format)
        _quiet_mesh_library(program)
        if settings.frame_range is not None and not program.animated:
            console.error(f"--frame and --frames choose frames of an animation; "
                          f"{args.script} is a still (it has no frames command)")
            return EXIT_USAGE
        extra = preflight.missing_extra(program, settings, args.cluster)
        if extra is not None:  # the set-up's problem, not the script's
            console.diagnostics([extra], {})
            return EXIT_USAGE
        return program, settings, preflight.check(program, settings,
                                                  MeshCache.from_environment())
    except naming.NamingError as exc:
        console.error(str(exc))
        return EXIT_USAGE
    except CompileError as err:
        console.diagnostics(err.diagnostics, err.sources)
        console.info(f"{args.script}: {summary(err.diagnostics)}; nothing was rendered")
        return EXIT_DATAERR


def _render(args: argparse.Namespace, console: Console, program: ops.Program,
            settings: RenderSettings, assets: Assets, show: Displayer) -> job.RenderResult | int:
    """The render job, with a progress bar on a terminal; or the exit code of its failure."""
    from moviola import job
    from moviola.errors import RenderError
    from moviola.geometry.meshes import MeshError

    bar, progress = _progress(console, program.frames)
    where = {"cluster": args.cluster, "shared_dir": args.shared_dir}
    if args.cluster is not None and program.animated:
        from moviola.cluster import quiet_logs

        quiet_logs()
    try:
        if bar is None:
            return job.render(program, settings, assets, show, **where)
        with bar:  # type: ignore[attr-defined]
            return job.render(program, settings, assets, show,
                              progress, **where)  # type: ignore[arg-type]
    except MeshError as exc:
        console.error(str(exc))
        return EXIT_DATAERR
    except RenderError as exc:  # the cluster is gone, or a frame failed on it
        console.error(str(exc))
        return EXIT_UNAVAILABLE
    except OSError as exc:
        console.error(_unwritable(exc))
        return EXIT_CANTCREAT


def cmd_render(args: argparse.Namespace, console: Console) -> int:
    from moviola import preflight
    from moviola.display import Displayer, open_file
    from moviola.output import caveats

    if not args.script.is_file():
        console.error(f"cannot read {args.script}: {_why_unreadable(args.script)}")
        return EXIT_NOINPUT
    began = time.perf_counter()
    compiled = _compile(args, console)
    if isinstance(compiled, int):
        return compiled
    program, settings, assets = compiled
    compiled_seconds = time.perf_counter() - began
    sources = {str(args.script): _read_script(args.script, console) or ""}
    console.diagnostics(program.warnings, sources)
    console.diagnostics([*preflight.asset_notes(program, assets),
                         *caveats.notes(program, settings, chosen(args))], sources)
    show = Displayer(settings.output_dir, note=console.info)
    started = time.perf_counter()
    result = _render(args, console, program, settings, assets, show)
    if isinstance(result, int):
        return result
    _report_written(console, result, program.animated, settings.output_name, show)
    rendered = len(result.indices) - len(result.reused)
    console.info(f"rendered {_plural(rendered, 'frame')} in "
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

        print(RenderStats(tuple(result.stats.values()), compiled_seconds,
                          time.perf_counter() - began).table(), file=sys.stderr)
    return EXIT_OK
