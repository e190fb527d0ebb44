"""The MDL parser: source text → ``Script`` (AST) or every syntax error at once.

Input: the text of a script and its file name (for spans).
Knows: how to drive the grammar (``grammar``) over a whole file and when to stop; the AST is
built by ``builder``, errors are explained by ``recovery``.
Output: ``Script``; or ``CompileError`` holding every syntax error of the file. ``tokenize`` gives
the token stream for ``moviola tokens``.

How errors are recovered: Lark parses from a position until it meets an error. The commands before
the broken one are complete, so their tokens are fed to a fresh parser to get their tree; the
broken command is explained from its tokens; parsing resumes at the next command keyword.
Plain, correct commands take the fast path (``fastpath``); Lark parses the lines of the others.
"""

from __future__ import annotations

from dataclasses import dataclass

from lark import Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedToken
from lark.utils import TextSlice

from moviola.compiler import fastpath, nodes
from moviola.compiler.builder import Builder, short
from moviola.compiler.commands import COMMANDS
from moviola.compiler.grammar import lark_parser, parse_from
from moviola.compiler.recovery import Run, TokenInfo, recover
from moviola.diagnostics import CompileError, Diagnostic, Severity, Span

__all__ = ["COMMANDS", "Parsed", "TokenInfo", "format_tokens", "parse", "parse_all", "tokenize"]

MAX_ERRORS = 50
# Editors on Windows start UTF-8 files with a byte-order mark; it is not part of the script.
BOM = "\ufeff"


def _run(text: str, filename: str, want_tokens: bool = False,
         skip_unknown: bool = False, start: int = 0) -> Run:
    """Lark's parse of ``text`` from ``start`` (a command keyword, or 0) to its end."""
    run = Run(text, filename, [], [], [], want_tokens, skip_unknown)
    if not want_tokens:
        try:  # a script without syntax errors is parsed in one go
            run.trees.append(lark_parser().parse(TextSlice(text, start, len(text))))
            return run
        except (UnexpectedToken, UnexpectedCharacters):
            pass
    pos = start
    while True:
        tokens, tree, err = parse_from(text, pos)
        if err is None:
            for tok in tokens:
                run.keep(tok)
            if tree is not None:
                run.trees.append(tree)
            return run
        resume = recover(run, tokens, err)
        if run.errors >= MAX_ERRORS:
            run.diagnostics.append(Diagnostic(
                Severity.NOTE, f"stopped after {run.errors} errors; fix these and run again"))
            return run
        if resume >= len(text):
            return run
        pos = max(resume, pos + 1)


# --- public -------------------------------------------------------------------------------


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
    commands, where, stopped = reader.read(0)
    while stopped is not None:
        start = _give_back(reader, commands, where, stopped)
        stop = reader.resume(stopped)
        part = None if stop is None else _quiet_part(text, filename, start, stop,
                                                     reader.line_of(start))
        if part is None or stop is None:
            return _lark_from(text, filename, commands, start, skip_unknown)
        commands.extend(part)
        more, where, stopped = reader.read(stop)
        commands.extend(more)
    return Parsed(nodes.Script(filename, tuple(commands)), [], [])


def _give_back(reader: fastpath.Reader, commands: list[nodes.Command],
               where: list[tuple[int, int]], stopped: int) -> int:
    """Where Lark starts: the start of the line of the command before the one the fast path
    stopped at (Lark might read that one on); the fast path's commands from there on (the
    last ``len(where)`` of ``commands``) are given back."""
    start = reader.line_start(where[-1][0] if where else stopped)
    while where and where[-1][1] > start:
        begin, _ = where.pop()
        commands.pop()
        start = min(start, reader.line_start(begin))
    return start


def _quiet_part(text: str, filename: str, start: int, stop: int, first_line: int
                ) -> list[nodes.Command] | None:
    """The commands of the lines ``text[start:stop]`` by Lark, if they parse and build with
    nothing to say (no error, warning, ``quit``, stray word); else None."""
    try:
        tree = lark_parser().parse(text[start:stop])
    except (UnexpectedToken, UnexpectedCharacters, UnexpectedEOF):
        return None
    if any(isinstance(c, Tree) and c.data == "stop" for c in tree.children):
        return None  # `quit` ends the script: what follows is Lark's to judge
    for tok in tree.scan_values(lambda v: isinstance(v, Token)):
        tok.line = (tok.line or 1) + first_line - 1
        tok.end_line = (tok.end_line or 1) + first_line - 1
    diagnostics: list[Diagnostic] = []
    broken: list[tuple[str | None, Span]] = []
    strays: list[Token] = []
    built = Builder(filename, diagnostics, broken, strays.append).transform(tree)
    return None if diagnostics or broken or strays else built


def _lark_from(text: str, filename: str, commands: list[nodes.Command], start: int,
               skip_unknown: bool) -> Parsed:
    """``commands`` and Lark's parse of ``text`` from ``start`` to the end."""
    run = _run(text, filename, skip_unknown=skip_unknown, start=start)
    builder = Builder(filename, run.diagnostics, run.broken, run.unknown_word)
    for tree in run.trees:
        commands.extend(builder.transform(tree))
    return Parsed(nodes.Script(filename, tuple(commands)),
                  sorted(run.diagnostics, key=lambda d: d.position), run.broken)


def parse(text: str, filename: str = "<string>", *, skip_unknown: bool = False) -> nodes.Script:
    """Source text → Script. Raises CompileError with every syntax error of the file."""
    parsed = parse_all(text, filename, skip_unknown=skip_unknown)
    if any(d.is_error for d in parsed.diagnostics):
        raise CompileError(parsed.diagnostics, {filename: text.removeprefix(BOM)})
    return parsed.script


def tokenize(text: str, filename: str = "<string>") -> list[TokenInfo]:
    """Every token of ``text`` in order, lexed as the parser lexes it (even around errors)."""
    tokens = _run(text.removeprefix(BOM), filename, want_tokens=True).tokens
    return sorted(tokens, key=lambda t: (t.span.line, t.span.col))


def format_tokens(tokens: list[TokenInfo]) -> str:
    """One token a line: ``line:col  TYPE  'text'`` (for teaching what a lexer does)."""
    return "\n".join(f"{t.span.line}:{t.span.col}  {t.type}  {short(t.text, 60)!r}"
                     for t in tokens)

