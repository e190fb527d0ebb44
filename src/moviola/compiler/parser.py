"""The MDL parser: source text → ``Script`` (AST) or every syntax error at once.

Input: the text of a script and its file name (for spans).
Knows: how to drive the grammar (``grammar``) over a whole file and when to stop; the AST is
built by ``builder``, errors are explained by ``recovery``.
Output: ``Script``; or ``CompileError`` holding every syntax error of the file. ``tokenize`` gives
the token stream for ``moviola tokens``.

How errors are recovered: Lark parses from a position until it meets an error. The commands before
the broken one are complete, so their tokens are fed to a fresh parser to get their tree; the
broken command is explained from its tokens; parsing resumes at the next command keyword.
"""

from __future__ import annotations

from lark.exceptions import UnexpectedCharacters, UnexpectedToken

from moviola.compiler import nodes
from moviola.compiler.builder import Builder, short
from moviola.compiler.commands import COMMANDS
from moviola.compiler.grammar import lark_parser, parse_from
from moviola.compiler.recovery import Run, TokenInfo, recover
from moviola.diagnostics import CompileError, Diagnostic, Severity

__all__ = ["COMMANDS", "TokenInfo", "format_tokens", "parse", "tokenize"]

MAX_ERRORS = 50
# Editors on Windows start UTF-8 files with a byte-order mark; it is not part of the script.
BOM = "\ufeff"


def _run(text: str, filename: str, want_tokens: bool = False) -> Run:
    run = Run(text, filename, [], [], [], want_tokens)
    if not want_tokens:
        try:  # the fast path: a script without syntax errors is parsed in one go
            run.trees.append(lark_parser().parse(text))
            return run
        except (UnexpectedToken, UnexpectedCharacters):
            pass
    pos = 0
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


def parse(text: str, filename: str = "<string>") -> nodes.Script:
    """Source text → Script. Raises CompileError with every syntax error of the file."""
    text = text.removeprefix(BOM)
    run = _run(text, filename)
    builder = Builder(filename, run.diagnostics)
    commands: list[nodes.Command] = []
    for tree in run.trees:
        commands.extend(builder.transform(tree))
    if any(d.is_error for d in run.diagnostics):
        errors = sorted(run.diagnostics, key=_order)
        raise CompileError(errors, {filename: text})
    return nodes.Script(filename, tuple(commands))


def tokenize(text: str, filename: str = "<string>") -> list[TokenInfo]:
    """Every token of ``text`` in order, lexed as the parser lexes it (even around errors)."""
    tokens = _run(text.removeprefix(BOM), filename, want_tokens=True).tokens
    return sorted(tokens, key=lambda t: (t.span.line, t.span.col))


def format_tokens(tokens: list[TokenInfo]) -> str:
    """One token a line: ``line:col  TYPE  'text'`` (for teaching what a lexer does)."""
    return "\n".join(f"{t.span.line}:{t.span.col}  {t.type}  {short(t.text, 60)!r}"
                     for t in tokens)


def _order(d: Diagnostic) -> tuple[int, int]:
    return (d.span.line, d.span.col) if d.span else (1 << 30, 0)
