"""The MDL parser: source text → ``Script`` (AST) or every syntax error at once.

Input: the text of a script and its file name (for spans).
Knows: which lines go to which path: plain, correct commands take the fast path
(``fastpath``); Lark parses the lines of the others (``larkpath``, imported only then, so a
plain script never loads Lark).
Output: ``Script``; or ``CompileError`` holding every syntax error of the file. ``tokenize`` gives
the token stream for ``moviola tokens``.
"""

from __future__ import annotations

from array import array
from dataclasses import dataclass

from moviola.compiler import fastpath, nodes
from moviola.compiler.builder import short
from moviola.compiler.commands import COMMANDS
from moviola.diagnostics import CompileError, Diagnostic, Span

__all__ = ["COMMANDS", "Parsed", "TokenInfo", "format_tokens", "parse", "parse_all", "tokenize"]

# Editors on Windows start UTF-8 files with a byte-order mark; it is not part of the script.
BOM = "\ufeff"


@dataclass(frozen=True)
class TokenInfo:
    """One token for ``moviola tokens``: Lark's terminal name, the text, where it is."""

    type: str
    text: str
    span: Span


@dataclass(frozen=True)
class Parsed:
    """What parsing gives even when there are syntax errors: the commands that parsed, every
    diagnostic (in source order), and the commands the errors broke (see ``Run.broken``)."""

    script: nodes.Script
    diagnostics: list[Diagnostic]
    broken: list[tuple[str | None, Span]]


def parse_all(text: str, filename: str = "<string>", *,
              skip_unknown: bool = False) -> Parsed:
    """Source text → the commands that parsed and every syntax diagnostic; never raises
    CompileError (so the analyzer can check the rest in the same run).

    Plain, correct commands are read by the fast path; from the line of the first other one
    (the command before it included) Lark parses up to the next line the fast path can take,
    and if that stretch parses without a word to say, the fast path goes on from there; else
    Lark parses everything from that line on and gives every diagnostic."""
    text = text.removeprefix(BOM)
    reader = fastpath.Reader(text, filename)
    commands, starts, stopped = reader.read(0)
    while stopped is not None:
        from moviola.compiler import larkpath  # Lark is loaded only for the lines it reads

        start = _give_back(reader, commands, starts, stopped)
        stop = reader.resume(stopped)
        if stop is not None and _open_comment(text, start, stop):
            stop = None  # Lark reads on to the end: its comment does not end at ``stop``
        part = None if stop is None else larkpath.quiet_part(text, filename, start, stop,
                                                             reader.line_of(start))
        if part is None or stop is None:
            return _lark_from(text, filename, commands, start, skip_unknown)
        commands.extend(part)
        more, starts, stopped = reader.read(stop)
        commands.extend(more)
    return Parsed(nodes.Script(filename, tuple(commands)), [], [])


def _open_comment(text: str, start: int, stop: int) -> bool:
    """Whether a block comment may be open at ``stop``: the last ``/*`` from ``start`` on has no
    ``*/`` after it before ``stop`` (they do not nest, so then every comment opened there
    is closed). A ``/*`` in a line comment or a file name counts too: Lark then reads on."""
    opened = text.rfind("/*", start, stop)
    return opened >= 0 and text.find("*/", opened + 2, stop) < 0


def _give_back(reader: fastpath.Reader, commands: list[nodes.Command],
               starts: array[int], stopped: int) -> int:
    """Where Lark starts: the start of the line of the command before the one the fast path
    stopped at (Lark might read that one on); the fast path's commands from there on (of the
    last ``len(starts)`` of ``commands``, each ending where the next starts and the last at
    ``stopped``) are given back."""
    start = reader.line_start(starts[-1] if starts else stopped)
    end = stopped
    while starts and end > start:
        end = starts.pop()
        commands.pop()
        start = min(start, reader.line_start(end))
    return start


def _lark_from(text: str, filename: str, commands: list[nodes.Command], start: int,
               skip_unknown: bool) -> Parsed:
    """``commands`` and Lark's parse of ``text`` from ``start`` to the end."""
    from moviola.compiler import larkpath

    diagnostics, broken = larkpath.lark_from(text, filename, commands, start, skip_unknown)
    return Parsed(nodes.Script(filename, tuple(commands)), diagnostics, broken)


def parse(text: str, filename: str = "<string>", *, skip_unknown: bool = False) -> nodes.Script:
    """Source text → Script. Raises CompileError with every syntax error of the file."""
    parsed = parse_all(text, filename, skip_unknown=skip_unknown)
    if any(d.is_error for d in parsed.diagnostics):
        raise CompileError(parsed.diagnostics, {filename: text.removeprefix(BOM)})
    return parsed.script


def tokenize(text: str, filename: str = "<string>") -> list[TokenInfo]:
    """Every token of ``text`` in order, lexed as the parser lexes it (even around errors)."""
    from moviola.compiler import larkpath

    tokens = larkpath.run(text.removeprefix(BOM), filename, want_tokens=True).tokens
    return sorted(tokens, key=lambda t: (t.span.line, t.span.col))


def format_tokens(tokens: list[TokenInfo]) -> str:
    """One token a line: ``line:col  TYPE  'text'`` (for teaching what a lexer does)."""
    return "\n".join(f"{t.span.line}:{t.span.col}  {t.type}  {short(t.text, 60)!r}"
                     for t in tokens)

