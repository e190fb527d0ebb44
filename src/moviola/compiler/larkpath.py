"""The parser's Lark path: the lines the fast path does not take → Lark's trees and diagnostics.

Input: the text of a script, its file name, where Lark starts (a line the fast path gave up).
Knows: how to drive the grammar (``grammar``) over the rest of a file and when to stop; the
AST is built by ``builder``, errors are explained by ``recovery``.
Output: the commands Lark parsed and every syntax diagnostic (``Run``).

Why a module of its own: it is the only one of the parser's that imports Lark, and ``parser``
imports it only when a script has a line the fast path does not take, so a plain still never
loads Lark (tests/test_boundaries.py checks it).

How errors are recovered: Lark parses from a position until it meets an error. The commands
before the broken one are complete, so their tokens are fed to a fresh parser to get their
tree; the broken command is explained from its tokens; parsing resumes at the next command
keyword.
"""

from __future__ import annotations

from lark import Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedToken
from lark.utils import TextSlice

from moviola.compiler import nodes
from moviola.compiler.builder import Builder
from moviola.compiler.grammar import lark_parser, parse_from
from moviola.compiler.recovery import Run, recover
from moviola.diagnostics import Diagnostic, Severity, Span

MAX_ERRORS = 50


def run(text: str, filename: str, want_tokens: bool = False,
        skip_unknown: bool = False, start: int = 0) -> Run:
    """Lark's parse of ``text`` from ``start`` (a command keyword, or 0) to its end."""
    result = Run(text, filename, [], [], [], want_tokens, skip_unknown)
    if not want_tokens:
        try:  # a script without syntax errors is parsed in one go
            result.trees.append(lark_parser().parse(TextSlice(text, start, len(text))))
            return result
        except (UnexpectedToken, UnexpectedCharacters):
            pass
    pos = start
    while True:
        tokens, tree, err = parse_from(text, pos)
        if err is None:
            for tok in tokens:
                result.keep(tok)
            if tree is not None:
                result.trees.append(tree)
            return result
        resume = recover(result, tokens, err)
        if result.errors >= MAX_ERRORS:
            result.diagnostics.append(Diagnostic(
                Severity.NOTE, f"stopped after {result.errors} errors; fix these and run again"))
            return result
        if resume >= len(text):
            return result
        pos = max(resume, pos + 1)


def quiet_part(text: str, filename: str, start: int, stop: int, first_line: int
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


def lark_from(text: str, filename: str, commands: list[nodes.Command], start: int,
              skip_unknown: bool) -> tuple[list[Diagnostic], list[tuple[str | None, Span]]]:
    """Lark's parse of ``text`` from ``start`` to the end, its commands appended to
    ``commands``; its diagnostics (in source order) and the commands the errors broke."""
    result = run(text, filename, skip_unknown=skip_unknown, start=start)
    builder = Builder(filename, result.diagnostics, result.broken, result.unknown_word)
    for tree in result.trees:
        commands.extend(builder.transform(tree))
    return sorted(result.diagnostics, key=lambda d: d.position), result.broken
