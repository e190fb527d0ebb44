"""The parser's fast path: a script of plain, correct commands → ``nodes``, a regex a command.

Input: the text of a script and its file name.
Knows: the command table (``commands``) and the terminals of ``mdl.lark``, from which it makes,
on a command's first use, a compiled regex that matches the whole command (for the common
kinds: every command whose arguments are numbers, names, an axis, a shading mode or a file
name) with its separators (blanks and line comments); and which token texts Lark would lex
differently (a keyword where a name may stand, a number where a name may stand), so it never
takes them.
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
from array import array
from collections.abc import Sequence
from typing import Any

from moviola.compiler import nodes
from moviola.compiler.builder import layout
from moviola.compiler.commands import (
    RESERVED,
    SHADING_MODES,
    STOP_WORDS,
    TABLE,
    Arg,
    Command,
    args_of,
)
from moviola.diagnostics import Span

# The terminals of mdl.lark, as they lex between blanks (NUMBER ends before a name character).
_WORD_END = r"(?![A-Za-z0-9_.])"
_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?" + _WORD_END
# A number where one may stand: a run of the characters NUMBER is made of, one character-class
# loop (NUMBER's alternation inside a counted group was three quarters of a command's match);
# ``float`` refuses what is no NUMBER (over these characters its syntax is NUMBER's) and the
# command goes to Lark. A separator or the end must follow, so NUMBER's word end holds.
_DIGITS = r"[-+.0-9eE]+"
# WS and COMMENT, taken whole as Lark's lexer takes them (atomic: a comment never gives back
# its tail to be read as a name); blanks before a token, the common case, by a loop of their own.
_SEP = r"(?:[ \t]++(?![\s/\#])|(?>(?:\s|//[^\n]*|\#[^\n]*)+))"
# A block comment is no separator here: where one starts, the fast path stops (so it never
# reads into one; ``/*`` inside a line comment or a file name is no comment for Lark either).

# A name where Lark would lex a name. Lark's lexer prefers NUMBER and a keyword to a name: a
# token here that lexes as either is refused after the match (``_name``: the line goes to Lark),
# not by a look-ahead in the pattern, which made every pattern ten times as long to compile.
_NAME = r"[A-Za-z_.][A-Za-z0-9_.]*"
_MODE = "(?i:{}){}".format("|".join(sorted(SHADING_MODES, key=len, reverse=True)), _WORD_END)
_FILENAME = r"(?!//|\#|/\*)\S+"  # at a comment's start, Lark lexes the comment
_TOKEN = {"NUMBER": _DIGITS, "NAME": _NAME, "AXIS": _NAME, "MODE": _MODE,
          "FILENAME": _FILENAME}
# A command's keyword as Lark lexes one (ASCII; anything else goes to Lark), and a name that
# Lark would lex as a number.
_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*" + _WORD_END)
_NUMBER_AT = re.compile(_NUMBER)
_RUN = re.compile(f"{_SEP}({_DIGITS})")  # the numbers of a run with comments between them
_KEYWORDS = frozenset(c.name for c in TABLE) | frozenset(STOP_WORDS)
_LEAD = re.compile(r"(?>(?:\s|//[^\n]*|\#[^\n]*)*)")

# How one command's match becomes its node: the node class, its arguments with what is fixed
# filled in (defaults, the command's name), where the keyword's span goes and the keyword's
# group; then per kind of argument (a loop each: no test of the kind per argument), where it
# goes and its group: runs of numbers, single numbers, names (and whether an axis), and modes
# and file names (whether lowered, where the token's span goes or -1).
Plan = tuple[type, list[Any], int, int, tuple[tuple[int, int], ...], tuple[tuple[int, int], ...],
             tuple[tuple[int, int, bool], ...], tuple[tuple[int, int, bool, int], ...]]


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
        name = f"c{number}_{len(groups) + 1}"
        if arg.count > 1:  # a run of numbers, one group (unrolled, it took 5x as long to compile)
            groups += [name] + [None] * (arg.count - 1)
            piece = f"(?P<{name}>(?:{_SEP}{_TOKEN[arg.kind]}){{{arg.count}}})"
        else:
            groups.append(name)
            piece = f"{_SEP}(?P<{name}>{_TOKEN[arg.kind]})"
        parts.append(f"(?:{piece})?" if arg.optional else piece)
    return f"(?P<c{number}>{''.join(parts)}(?:{_SEP}|\\Z))", groups


def _trails(arg: Arg) -> bool:
    return arg.kind == "NAME" and arg.optional and arg.count == 1


_SUPPORTED = {c.name: c for c in TABLE if _supported(c)}


@functools.cache
def _grammar(name: str) -> tuple[re.Pattern[str], Plan, int]:
    """The regex of the supported command ``name``, how its match becomes a node, and the
    group of its trailing optional name (0: none), made on the command's first use (a script
    uses a few commands; Python's regex compiler is Python, ~1 ms a command)."""
    pattern, groups = _pattern(_SUPPORTED[name], 0)
    regex = re.compile(pattern)
    index = [None if g is None else regex.groupindex[g] for g in groups]
    last = index[-1] if index and _trails(args_of(_SUPPORTED[name].syntax)[-1]) else None
    return regex, _plan(name, index, regex.groupindex["c0_0"]), last or 0


class _Known(dict[str, "tuple[re.Pattern[str], Plan, int] | None"]):
    """A command's regex, plan and trailing group by its keyword as written (None: no command
    the fast path takes); looked up once a keyword, not lowered and hashed each command."""

    def __missing__(self, word: str) -> tuple[re.Pattern[str], Plan, int] | None:
        name = word.lower()
        self[word] = found = _grammar(name) if name in _SUPPORTED else None
        return found


def _match(text: str, pos: int, known: _Known) -> tuple[re.Match[str], Plan, int, int] | None:
    """The supported command at ``pos``: its match, plan, end, and the group of its match
    that is not its own (0: none); or None. A trailing optional name that Lark lexes as a
    keyword or a number is the next command's start (``move 1 2 3`` then ``rotate``): the
    command ends before it, as Lark ends it there (after the blanks before it)."""
    word = _WORD.match(text, pos)
    if word is None or (found := known[word.group()]) is None:
        return None
    regex, plan, last = found
    m = regex.match(text, pos)
    if m is None:
        return None
    if last and (tail := m.group(last)) is not None and _not_a_name(tail.lower()):
        return m, plan, m.start(last), last
    return m, plan, m.end(), 0


def _not_a_name(lower: str) -> bool:
    """Whether Lark lexes ``lower`` (a match of ``_NAME``, lower-cased) as a keyword or a
    number."""
    return lower in _KEYWORDS or (lower[0] == "." and _NUMBER_AT.match(lower) is not None)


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
    runs, numbers, names, others = [], [], [], []
    for field, child, count, kind, default, _as_tuple, span_field in slots:
        template[at[field]] = default
        group = children[child - 1]
        if group is None:  # an easing: not in the pattern
            continue
        if count > 1:  # every run of numbers is a tuple (commands.Arg.as_tuple)
            runs.append((at[field], group))
        elif kind == "NUMBER":
            numbers.append((at[field], group))
        elif kind in ("NAME", "AXIS"):
            names.append((at[field], group, kind == "AXIS"))
        else:  # MODE, FILENAME
            others.append((at[field], group, kind == "MODE", at[span_field] if span_field else -1))
    return (node, template, at["span"], keyword, tuple(runs), tuple(numbers), tuple(names),
            tuple(others))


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
        self.lines = _Lines(text, filename)
        self.known = _Known()

    def read(self, pos: int) -> tuple[list[nodes.Command], array[int], int | None]:
        """The commands from ``pos`` on, where each starts (each ends where the next starts,
        the last where reading stopped), and the position of the first command it cannot
        take (None: it read to the end)."""
        text, known = self.text, self.known
        pos, end = _LEAD.match(text, pos).end(), len(text)  # type: ignore[union-attr]
        out: list[nodes.Command] = []
        starts = array("q")  # not a tuple a command: 8 bytes, not 100
        try:
            while pos < end:
                found = _match(text, pos, known)
                if found is None:
                    return out, starts, pos
                m, plan, stop, skip = found
                out.append(_node(m, plan, self.lines, skip))
                starts.append(pos)
                pos = stop
        except _Bail:
            return out, starts, pos
        return out, starts, None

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
            if first < end and _match(text, first, self.known) is not None:
                return start
            start = text.find("\n", max(first, start)) + 1
        return None


def parse(text: str, filename: str) -> tuple[list[nodes.Command], int | None]:
    """The commands of ``text`` read by the fast path, and where Lark must take over (None:
    nowhere, the fast path read it all). At the first command it cannot take, it stops and
    gives back the command before it too (Lark might read that one on: ``sphere 0 0 0 5 k``
    then ``-1``), so Lark starts at a command keyword both paths agree is one."""
    out, starts, stopped = Reader(text, filename).read(0)
    if stopped is None:
        return out, None
    if not out:
        return out, 0
    out.pop()
    return out, starts[-1]


def _node(m: re.Match[str], plan: Plan, lines: _Lines, skip: int) -> Any:
    """The node of one matched command, as ``Builder.command`` makes it from Lark's tree
    (group ``skip`` left out: it is the next command's)."""
    node, values, span_at, keyword, runs, numbers, names, others = plan
    texts = (None, *m.groups())  # by group number
    values = values.copy()
    start = m.start(keyword)
    values[span_at] = lines.span(start, m.end(keyword) - start)
    for at, group in runs:
        if (run := texts[group]) is not None:  # blanks alone between them, mostly: split is exact
            values[at] = _numbers(run.split() if "/" not in run and "#" not in run
                                  else _RUN.findall(run))
    for at, group in numbers:
        if (text := texts[group]) is not None:
            values[at] = _numbers((text,))[0]
    for at, group, axis in names:
        if (text := texts[group]) is not None and group != skip:
            values[at] = _name(text, m.start(group), lines, axis)
    for at, group, lower, span_at in others:
        if (text := texts[group]) is not None:
            values[at] = text.lower() if lower else text
            if span_at >= 0:
                values[span_at] = lines.span(m.start(group), len(text))
    return node(*values)


def _numbers(texts: Sequence[str]) -> tuple[float, ...]:
    try:
        values = tuple(map(float, texts))
    except ValueError:  # no NUMBER ('1-2', 'e'): Lark lexes it and says what it is
        raise _Bail from None
    total = sum(values)
    if total - total != 0 and not all(map(math.isfinite, values)):  # inf or nan: one is
        raise _Bail  # out of range (Lark's path says so)
    return values


def _name(text: str, pos: int, lines: _Lines, axis: bool) -> nodes.Name:
    lower = text.lower()
    if lower in RESERVED or (axis and lower not in ("x", "y", "z")) or _not_a_name(lower):
        raise _Bail
    return nodes.Name(lower if axis else text, lines.span(pos, len(text)))
