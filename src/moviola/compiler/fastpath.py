"""The parser's fast path: a script of plain, correct commands → ``nodes`` in one regex pass.

Input: the text of a script and its file name.
Knows: the command table (``commands``) and the terminals of ``mdl.lark``, from which it makes
one compiled regex that matches a whole command of the common kinds (every command whose
arguments are numbers, names, an axis, a shading mode or a file name) with its separators
(blanks and line comments); and which token texts Lark would lex differently (a keyword
where a name may stand, a number where a name may stand), so it never takes them.
Output: the commands of the script up to the first unusual one (an error, an unknown command,
``mesh``, ``texture``, an easing, ``quit``, a block comment, a name that is a reserved word, a
number out of range), the very nodes ``builder`` makes from Lark's tree, and where the Lark
parser must take over: it parses the rest and gives every diagnostic
(tests/compiler/test_fastpath checks that the result is the same as Lark's alone).

Why: Lark's lexer and LALR parser spend ~40 µs a command in Python; this takes a few, and it
is linear in the text (positions become lines by counting newlines forward, never from the
start).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re
from typing import Any

from moviola.compiler import nodes
from moviola.compiler.builder import layout
from moviola.compiler.commands import (
    RESERVED,
    SHADING_MODES,
    STOP_WORDS,
    TABLE,
    Command,
    args_of,
)
from moviola.diagnostics import Span

# The terminals of mdl.lark, as they lex between blanks (NUMBER ends before a name character).
_WORD_END = r"(?![A-Za-z0-9_.])"
_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?" + _WORD_END
# WS and COMMENT, taken whole as Lark's lexer takes them (atomic: a comment never gives back
# its tail to be read as a name).
_SEP = r"(?>(?:\s|//[^\n]*|\#[^\n]*)+)"
# A block comment is no separator here: where one starts, the fast path stops (so it never
# reads into one; ``/*`` inside a line comment or a file name is no comment for Lark either).
_KEYWORD = "(?i:(?:{}){})".format("|".join((*(c.name for c in TABLE), *STOP_WORDS)),
                                  _WORD_END)
# A name where Lark would lex a name: not a number (NUMBER has the higher priority), not a
# keyword (a keyword ends the command before it; elsewhere Lark would lex it as a name and
# the builder would refuse it: the fast path leaves both to Lark).
_NAME = rf"(?!{_NUMBER})(?!{_KEYWORD})[A-Za-z_.][A-Za-z0-9_.]*"
_MODE = "(?i:{}){}".format("|".join(sorted(SHADING_MODES, key=len, reverse=True)), _WORD_END)
_FILENAME = r"(?!//|\#|/\*)\S+"  # at a comment's start, Lark lexes the comment
_TOKEN = {"NUMBER": _NUMBER, "NAME": _NAME, "AXIS": _NAME, "MODE": _MODE,
          "FILENAME": _FILENAME}
_LEAD = re.compile(r"(?>(?:\s|//[^\n]*|\#[^\n]*)*)")

# How one command's match becomes its node: the node class, its arguments with what is fixed
# filled in (defaults, the command's name), where the keyword's span goes and the keyword's
# group, and a step per argument read from the match: (argument, kind, groups, where the
# token's span goes or -1).
Step = tuple[int, str, tuple[int, ...], int]
Plan = tuple[type, list[Any], int, int, tuple[Step, ...]]


def _supported(cmd: Command) -> bool:
    kinds = {a.kind for a in args_of(cmd.syntax)}
    return not cmd.rule and kinds <= {*_TOKEN, "EASING"}


def _pattern(cmd: Command, number: int) -> tuple[str, list[str | None]]:
    """The regex of ``cmd`` (its groups named ``c{number}_{child}``) and, per child of its
    rule, its group's name."""
    parts = [f"(?P<c{number}_0>(?i:{cmd.name}){_WORD_END})"]
    groups: list[str | None] = []
    for arg in args_of(cmd.syntax):
        if arg.kind == "EASING":  # left out: a word after vary's numbers goes to Lark
            groups.append(None)
            continue
        piece = ""
        for _ in range(arg.count):
            name = f"c{number}_{len(groups) + 1}"
            groups.append(name)
            piece += f"{_SEP}(?P<{name}>{_TOKEN[arg.kind]})"
        parts.append(f"(?:{piece})?" if arg.optional else piece)
    return f"(?P<c{number}>{''.join(parts)}(?:{_SEP}|\\Z))", groups


@functools.cache
def _grammar() -> tuple[re.Pattern[str], dict[str, Plan]]:
    """The one regex of every supported command, and how each alternative becomes a node."""
    patterns, named = [], {}
    for number, cmd in enumerate(c for c in TABLE if _supported(c)):
        pattern, groups = _pattern(cmd, number)
        patterns.append(pattern)
        named[f"c{number}"] = (cmd.name, groups)
    regex = re.compile("|".join(patterns))
    plans = {alternative: _plan(name, [None if g is None else regex.groupindex[g]
                                       for g in groups], regex.groupindex[alternative + "_0"])
             for alternative, (name, groups) in named.items()}
    return regex, plans


def _plan(name: str, children: list[int | None], keyword: int) -> Plan:
    """``name``'s plan (``Plan``), from ``builder.layout``: the same fields from the same
    children as ``Builder.command`` fills them."""
    node, slots, _named = layout(name)
    fields = dataclasses.fields(node)
    at = {f.name: i for i, f in enumerate(fields)}
    template: list[Any] = [None if f.default is dataclasses.MISSING else f.default
                           for f in fields]
    if "command" in at:
        template[at["command"]] = name
    steps = []
    for field, child, count, kind, default, as_tuple, span_field in slots:
        template[at[field]] = default
        groups = children[child - 1:child - 1 + count]
        if groups[0] is not None:
            step_kind = "NUMBERS" if as_tuple else kind
            steps.append((at[field], step_kind, tuple(g for g in groups if g is not None),
                          at[span_field] if span_field else -1))
    return node, template, at["span"], keyword, tuple(steps)


class _Lines:
    """Line and column of positions met in increasing order, in time linear in the text."""

    def __init__(self, text: str, filename: str) -> None:
        self.text, self.filename = text, filename
        self.pos, self.line, self.start = 0, 1, 0

    def span(self, pos: int, length: int) -> Span:
        if pos < self.pos:  # a position earlier in the same command: count from its start
            self.pos, self.line, self.start = self._back(pos)
        elif (newline := self.text.rfind("\n", self.pos, pos)) >= 0:
            self.line += self.text.count("\n", self.pos, newline + 1)
            self.start = newline + 1
        self.pos = pos
        col = pos - self.start + 1
        return Span(self.filename, self.line, col, self.line, col + length)

    def _back(self, pos: int) -> tuple[int, int, int]:
        newlines = self.text.count("\n", pos, self.pos)
        start = self.start if not newlines else self.text.rfind("\n", 0, pos) + 1
        return pos, self.line - newlines, start


class _Bail(Exception):
    """Something only the Lark path may decide (it gives the diagnostics)."""


class Reader:
    """The fast path over one text, read in stretches: ``read`` from a position to the first
    command it cannot take; ``resume`` finds the next line it can start again at."""

    def __init__(self, text: str, filename: str) -> None:
        self.text = text
        self.regex, self.plans = _grammar()
        self.lines = _Lines(text, filename)

    def read(self, pos: int) -> tuple[list[nodes.Command], list[tuple[int, int]], int | None]:
        """The commands from ``pos`` on, where each starts and ends, and the position of the
        first command it cannot take (None: it read to the end)."""
        text, regex, plans = self.text, self.regex, self.plans
        pos, end = _LEAD.match(text, pos).end(), len(text)  # type: ignore[union-attr]
        out: list[nodes.Command] = []
        where: list[tuple[int, int]] = []
        try:
            while pos < end:
                m = regex.match(text, pos)
                if m is None:
                    return out, where, pos
                out.append(_node(m, plans[m.lastgroup], self.lines))  # type: ignore[index]
                where.append((pos, m.end()))
                pos = m.end()
        except _Bail:
            return out, where, pos
        return out, where, None

    def line_start(self, pos: int) -> int:
        return self.text.rfind("\n", 0, pos) + 1

    def line_of(self, pos: int) -> int:
        return self.lines.span(pos, 0).line

    def resume(self, pos: int) -> int | None:
        """The start of the first line after ``pos``'s whose first command the fast path
        takes, or None."""
        text, end = self.text, len(self.text)
        start = text.find("\n", pos) + 1
        while 0 < start < end:
            first = _LEAD.match(text, start).end()  # type: ignore[union-attr]
            if first < end and self.regex.match(text, first) is not None:
                return start
            start = text.find("\n", max(first, start)) + 1
        return None


def parse(text: str, filename: str) -> tuple[list[nodes.Command], int | None]:
    """The commands of ``text`` read by the fast path, and where Lark must take over (None:
    nowhere, the fast path read it all). At the first command it cannot take, it stops and
    gives back the command before it too (Lark might read that one on: ``sphere 0 0 0 5 k``
    then ``-1``), so Lark starts at a command keyword both paths agree is one."""
    out, where, stopped = Reader(text, filename).read(0)
    if stopped is None:
        return out, None
    if not out:
        return out, 0
    out.pop()
    return out, where[-1][0]


def _node(m: re.Match[str], plan: Plan, lines: _Lines) -> Any:
    """The node of one matched command, as ``Builder.command`` makes it from Lark's tree."""
    node, template, span_at, keyword, steps = plan
    values = template.copy()
    start = m.start(keyword)
    values[span_at] = lines.span(start, m.end(keyword) - start)
    for at, kind, groups, token_span_at in steps:
        if kind == "NUMBERS":
            texts = m.group(*groups)
            if texts[0] is not None:
                values[at] = _numbers(texts)
            continue
        text = m.group(groups[0])
        if text is None:
            continue
        if kind == "NUMBER":
            values[at] = _numbers((text,))[0]
        elif kind == "NAME" or kind == "AXIS":
            values[at] = _name(text, m.start(groups[0]), lines, kind == "AXIS")
        else:  # MODE, FILENAME
            values[at] = text.lower() if kind == "MODE" else text
        if token_span_at >= 0:
            values[token_span_at] = lines.span(m.start(groups[0]), len(text))
    return node(*values)


def _numbers(texts: tuple[str, ...]) -> tuple[float, ...]:
    values = tuple(map(float, texts))
    total = sum(values)
    if total - total != 0 and not all(map(math.isfinite, values)):  # inf or nan: one is
        raise _Bail  # out of range (Lark's path says so)
    return values


def _name(text: str, pos: int, lines: _Lines, axis: bool) -> nodes.Name:
    lower = text.lower()
    if lower in RESERVED or (axis and lower not in ("x", "y", "z")):
        raise _Bail
    return nodes.Name(lower if axis else text, lines.span(pos, len(text)))
