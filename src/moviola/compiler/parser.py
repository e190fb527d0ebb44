"""The MDL parser: source text → ``Script`` (AST) or every syntax error at once.

Input: the text of a script and its file name (for spans).
Knows: how to drive the grammar (``grammar``) over a whole file and when to stop; the AST is
built by ``builder``, errors are explained by ``recovery``.
Output: ``Script``; or ``CompileError`` holding every syntax error of the file. ``tokenize`` gives
the token stream for ``moviola tokens``.

How errors are recovered: Lark parses from a position until it meets an error. The commands before
the broken one are complete, so their tokens are fed to a fresh parser to get their tree; the
broken command is explained from its tokens; parsing resumes at the next command keyword.
Plain, correct commands take the fast path (``fastpath``); Lark parses from the first other one.
"""

from __future__ import annotations

from dataclasses import dataclass

from lark.exceptions import UnexpectedCharacters, UnexpectedToken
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
    CompileError (so the analyzer can check the rest in the same run)."""
    text = text.removeprefix(BOM)
    commands, lark_from = fastpath.parse(text, filename)  # plain, correct commands
    if lark_from is None:
        return Parsed(nodes.Script(filename, tuple(commands)), [], [])
    run = _run(text, filename, skip_unknown=skip_unknown, start=lark_from)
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

