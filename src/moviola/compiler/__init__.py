"""The MDL compiler: source text → parse (AST) → analyze → ``Program`` (the operation list).

Input: an MDL script (text or a file), where to find its mesh files, the safety limits.
Knows: nothing itself; it strings the stages together and guarantees that whatever the input,
the only exception that leaves is ``CompileError`` (holding every diagnostic and the source).
Output: ``Program`` with its warnings; ``read_script``, ``tokenize`` and ``format_tokens`` for
``moviola tokens``.
"""

from __future__ import annotations

import bisect
import dataclasses
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from moviola.compiler import nodes
from moviola.compiler.analyzer import Analyzer, Places
from moviola.compiler.commands import BY_NAME, TABLE, Command
from moviola.compiler.parser import TokenInfo, format_tokens, parse_all
from moviola.compiler.parser import tokenize as _tokenize
from moviola.compiler.source import BOM, read_script
from moviola.diagnostics import CompileError, Diagnostic, Severity, Span
from moviola.program.ops import Program
from moviola.settings import Limits
from moviola.source_map import SourceMap

__all__ = ["CompileError", "TokenInfo", "compile_file", "compile_source", "format_tokens",
           "read_script", "tokenize"]


def compile_source(text: str, filename: str = "<string>", *, script_dir: Path | None = None,
                   cwd: Path | None = None, max_frames: int = Limits.max_frames,
                   max_pixels: int = Limits.max_pixels, mesh_path: Iterable[str | Path] = (),
                   skip_unknown: bool = False, allow_anywhere: bool = False) -> Program:
    """Compile MDL ``text``; raises CompileError carrying every error (and warning).

    Syntax and semantic errors come together: the commands that parsed are analyzed even when
    others did not, and what the analyzer says only because a broken command is missing is
    left out. ``skip_unknown``: an unknown command is a warning and is skipped.
    ``mesh_path``: more folders where mesh files are looked up (after the usual places).
    ``allow_anywhere``: outputs may leave the output folder and meshes come from anywhere."""
    return _compile(text, filename, Places(
        script_dir, cwd if cwd is not None else Path.cwd(), max_frames, max_pixels,
        tuple(Path(p) for p in mesh_path), allow_anywhere), skip_unknown)


def _compile(text: str, filename: str, places: Places, skip_unknown: bool) -> Program:
    """``compile_source`` once its places are known: the analyzer takes each command as the
    parser reads it."""
    text = text.removeprefix(BOM)
    source = SourceMap(filename, text)
    try:
        analyzer = Analyzer(places, source)
        parsed = parse_all(text, filename, skip_unknown=skip_unknown, sink=analyzer.feed,
                           source=source)
        program: Program | None = None
        try:
            program = analyzer.result()
            semantic = list(program.warnings)
        except CompileError as err:
            semantic = err.diagnostics
    except RecursionError as err:  # belt and braces: no stage recurses on input size
        raise _internal(filename, text, err) from err
    if parsed.broken:  # the commands again (the parser kept none), to tell what they caused
        again = parse_all(text, filename, skip_unknown=skip_unknown, source=source)
        semantic = _not_caused(semantic, parsed.broken, again.script, source)
    diagnostics = sorted(parsed.diagnostics + semantic, key=lambda d: d.position)
    if program is None or any(d.is_error for d in diagnostics):
        # CRLF files: the source lines shown under a message end without a stray \r.
        raise CompileError(diagnostics, {filename: text.replace("\r\n", "\n")})
    source_path = None if filename == "<string>" else filename
    return dataclasses.replace(program, source_path=source_path, warnings=tuple(diagnostics))


def _not_caused(semantic: list[Diagnostic], broken: list[tuple[str | None, Span]],
                script: nodes.Script, source: SourceMap) -> list[Diagnostic]:
    """The analyzer's findings less those a syntax error may have caused: a finding about a
    command whose table entry lists, in ``after``, a command that a syntax error broke (a
    ``pop`` once a misspelt ``push`` is missing, a ``vary`` once ``frames`` is)."""
    names = {name for name, _ in broken if name is not None}
    starts = [(span.line, span.col) for span in (source.span(c.span) for c in script.commands)]
    kept = []
    for diag in semantic:
        if diag.span is not None:
            at = bisect.bisect_right(starts, (diag.span.line, diag.span.col)) - 1
            if at >= 0 and names & set(_entry(script.commands[at]).after):
                continue
        kept.append(diag)
    return kept


def compile_file(path: str | Path, **kw: Any) -> Program:
    """Read and compile a script file (UTF-8); its folder is where meshes are looked up first."""
    path = Path(path)
    text = read_script(path)
    kw.setdefault("script_dir", path.resolve().parent)
    return compile_source(text, str(path), **kw)


def _entry(command: nodes.Command) -> Command:
    """The table entry of a parsed command (by its name where its node is shared)."""
    name = getattr(command, "command", None)
    return BY_NAME[name] if name in BY_NAME else BY_NODE[type(command)]


BY_NODE = {c.node: c for c in reversed(TABLE)}


def tokenize(text: str, filename: str = "<string>") -> list[TokenInfo]:
    """Every token of ``text`` as the parser's lexer sees it (for ``moviola tokens``)."""
    return _tokenize(text, filename)


def _internal(filename: str, text: str, err: BaseException) -> CompileError:
    diag = Diagnostic(Severity.ERROR, f"the script is too deeply structured to compile ({err})")
    return CompileError([diag], {filename: text})
