"""The parser's fast path: a script of plain, correct commands → ``nodes``, a regex a command.

Input: the text of a script and its file name.
Knows: the command table (``commands``) and the terminals of ``mdl.lark``, from which it makes,
on a command's first use, a compiled regex that matches the whole command (for the common
kinds: every command whose arguments are numbers, names, an axis, a shading mode or a file
name) with its separators (blanks and line comments); and which token texts Lark would lex
differently (a keyword where a name may stand, a number where a name may stand), so it never
takes them.
Output: the commands of the script up to the first unusual one (an error, an unknown command,
``mesh``, an easing of two words or one it does not know, ``quit``, a block
comment, a name that is a reserved word, a number out of range), the very nodes ``builder``
makes from Lark's tree, and where the Lark parser must take over: it parses the rest and
gives every diagnostic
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
from collections.abc import Callable
from typing import Any, cast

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
from moviola.compiler.knobs import resolve_easing
from moviola.diagnostics import Span

# The terminals of mdl.lark, as they lex between blanks (NUMBER ends before a name character).
_WORD_END = r"(?![A-Za-z0-9_.])"
_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?" + _WORD_END
# A number where one may stand: a run of the characters NUMBER is made of, one character-class
# loop (NUMBER's alternation inside a counted group was three quarters of a command's match);
# ``float`` refuses what is no NUMBER (over these characters its syntax is NUMBER's) and the
# command goes to Lark. A separator or the end must follow, so NUMBER's word end holds.
_DIGITS = r"[-+.0-9eE]++"
# WS and COMMENT, taken whole as Lark's lexer takes them (atomic: a comment never gives back
# its tail to be read as a name).
_SEP = r"(?>(?:\s|//[^\n]*|\#[^\n]*)+)"
# The separator before a token, as ``_SEP`` takes it, but blanks, the common case, first by a
# character-class loop of their own (when what follows them is no separator, they are all
# of it). Atomic: were it not, the regex would try each separator two ways where a command
# fails late (found by review: 2^k tries for k separators).
_GAP = rf"(?>[ \t]++(?![\s/\#])|{_SEP})"
# A block comment is no separator here: where one starts, the fast path stops (so it never
# reads into one; ``/*`` inside a line comment or a file name is no comment for Lark either).

# A name where Lark would lex a name. Lark's lexer prefers NUMBER and a keyword to a name: a
# token here that lexes as either is refused after the match (``_name``: the line goes to Lark),
# not by a look-ahead in the pattern, which made every pattern ten times as long to compile.
_NAME = r"[A-Za-z_.][A-Za-z0-9_.]*+"
_MODE = "(?ai:{}){}".format("|".join(sorted(SHADING_MODES, key=len, reverse=True)), _WORD_END)
_FILENAME = r"(?!//|\#|/\*)\S++"  # at a comment's start, Lark lexes the comment
# An easing as the fast path takes one: a word of name characters alone (Lark's EASING takes
# ``-`` and a second word, ``sine in``: there the next word is no command, so Lark reads it).
_EASING = r"[A-Za-z_][A-Za-z0-9_]*+"
_TOKEN = {"NUMBER": _DIGITS, "NAME": _NAME, "AXIS": _NAME, "MODE": _MODE,
          "FILENAME": _FILENAME}
# A command's keyword as Lark lexes one (ASCII; anything else goes to Lark), and a name that
# Lark would lex as a number.
_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*" + _WORD_END)
_NUMBER_AT = re.compile(_NUMBER)
_RUN = re.compile(f"{_SEP}({_DIGITS})")  # the numbers of a run with comments between them
_KEYWORDS = frozenset(c.name for c in TABLE) | frozenset(STOP_WORDS)
_NOT_NAMES = _KEYWORDS | RESERVED  # lowered: where a name stands, Lark's path decides
_LEAD = re.compile(r"(?>(?:\s|//[^\n]*|\#[^\n]*)*)")

def _supported(cmd: Command) -> bool:
    kinds = {a.kind for a in args_of(cmd.syntax)}
    return not cmd.rule and kinds <= {*_TOKEN, "EASING"}


def _pattern(cmd: Command) -> tuple[str, list[str | None]]:
    """The regex of ``cmd`` (the keyword's group named ``kw``, the others ``a{child}``; a
    token is followed by a separator or the end, so its loop never gives back) and, per child
    of its rule, its group's name."""
    parts = [f"(?P<kw>(?ai:{cmd.name}){_WORD_END})"]  # ASCII: as Lark's keywords
    groups: list[str | None] = []
    for arg in args_of(cmd.syntax):
        name = f"a{len(groups) + 1}"
        if arg.kind == "EASING":  # one word on the command's line (``_easing``); else Lark's
            groups.append(name)
            parts.append(f"(?:[ \\t]++(?P<{name}>{_EASING}))?")
            continue
        if arg.count > 1:  # a run of numbers, one group (unrolled, it took 5x as long to compile)
            groups += [name] + [None] * (arg.count - 1)
            piece = f"(?P<{name}>(?:{_GAP}{_TOKEN[arg.kind]}){{{arg.count}}})"
        else:
            groups.append(name)
            piece = f"{_GAP}(?P<{name}>{_TOKEN[arg.kind]})"
        parts.append(f"(?:{piece})?" if arg.optional else piece)
    return f"{''.join(parts)}(?:{_SEP}|\\Z)", groups


def _trails(arg: Arg) -> bool:
    return arg.kind == "NAME" and arg.optional and arg.count == 1


_SUPPORTED = {c.name: c for c in TABLE if _supported(c)}


# A command's reader: at a position of the text (where its keyword is), it appends its node to
# the list and gives where the command ends; or -1 when its regex does not match there. It may
# raise ``_Bail``.
Read = Callable[[str, int, "_Lines", list[Any]], int]


@functools.cache
def _grammar(name: str) -> tuple[re.Pattern[str], Read]:
    """The regex of the supported command ``name`` and its reader, made on the command's first
    use (a script uses a few commands; Python's regex compiler is Python, ~1 ms a command)."""
    pattern, groups = _pattern(_SUPPORTED[name])
    regex = re.compile(pattern)
    index = [None if g is None else regex.groupindex[g] for g in groups]
    return regex, _reader(name, regex, index)


class _Known(dict[str, "Read | None"]):
    """A command's reader by its keyword as written (None: no command the fast path takes);
    looked up once a keyword, not lowered and hashed each command."""

    def __missing__(self, word: str) -> Read | None:
        name = word.lower()
        self[word] = found = _grammar(name)[1] if name in _SUPPORTED else None
        return found


class _Lines:
    """Line and column of positions met mostly in increasing order, in time linear in the
    text: the line of the last one is kept (its start and end), so a position on it or on the
    next line costs no count."""

    __slots__ = ("end", "filename", "line", "start", "text")

    def __init__(self, text: str, filename: str) -> None:
        self.text, self.filename = text, filename
        self.line, self.start, self.end = 1, 0, self._end(0)

    def span(self, pos: int, length: int) -> Span:
        if pos > self.end and pos <= (end := self._end(self.end + 1)):  # the next line
            self.line, self.start, self.end = self.line + 1, self.end + 1, end
        elif not self.start <= pos <= self.end:
            self._seek(pos)
        col = pos - self.start + 1
        return _new_span(Span, (self.filename, self.line, col, self.line, col + length))

    def _end(self, pos: int) -> int:
        end = self.text.find("\n", pos)
        return len(self.text) if end < 0 else end

    def _seek(self, pos: int) -> None:
        """To the line of ``pos``, before the current one (``line_of``, ``resume``) or more than
        one line after it."""
        text = self.text
        if pos < self.start:
            self.line -= text.count("\n", pos, self.start)
        else:
            self.line += text.count("\n", self.end, pos)
        self.start, self.end = text.rfind("\n", 0, pos) + 1, self._end(pos)


# A span made as the tuple it is (Span's own __new__ is Python: a frame a span).
_new_span = cast(Callable[[type[Span], tuple[str, int, int, int, int]], Span], tuple.__new__)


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
        text, known, lines = self.text, self.known, self.lines
        pos, end = _LEAD.match(text, pos).end(), len(text)  # type: ignore[union-attr]
        out: list[nodes.Command] = []
        starts = array("q")  # not a tuple a command: 8 bytes, not 100
        try:
            while pos < end:
                word = _WORD.match(text, pos)
                if word is None or (read := known[word.group()]) is None:
                    return out, starts, pos
                if (stop := read(text, pos, lines, out)) < 0:
                    return out, starts, pos
                starts.append(pos)
                pos = stop
        except _Bail:
            return out, starts, pos
        return out, starts, None

    def line_start(self, pos: int) -> int:
        return self.text.rfind("\n", 0, pos) + 1

    def line_of(self, pos: int) -> int:
        return self.lines.span(pos, 0).line

    def takes(self, pos: int) -> bool:
        """Whether the regex of a command the fast path takes matches at ``pos``."""
        word = _WORD.match(self.text, pos)
        name = "" if word is None else word.group().lower()
        return name in _SUPPORTED and _grammar(name)[0].match(self.text, pos) is not None

    def resume(self, pos: int) -> int | None:
        """The start of the first line after ``pos``'s whose first command the fast path
        takes, or None."""
        text, end = self.text, len(self.text)
        start = text.find("\n", pos) + 1
        while 0 < start < end:
            first = _LEAD.match(text, start).end()  # type: ignore[union-attr]
            if first < end and self.takes(first):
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


def _run(text: str) -> tuple[float, ...]:
    """The numbers of a run (blanks alone between them, mostly: then split is exact)."""
    try:
        values = tuple(map(float, text.split() if "/" not in text and "#" not in text
                           else _RUN.findall(text)))
    except ValueError:  # no NUMBER ('1-2', 'e'): Lark lexes it and says what it is
        raise _Bail from None
    if _may_overflow(text) and not all(map(math.isfinite, values)):
        raise _Bail  # out of range: Lark's path says so
    return values


def _number(text: str) -> float:
    return _run(text)[0]  # a run of one


def _may_overflow(text: str) -> bool:
    """Whether a number of ``text`` may be too large for a float: only with an exponent or
    more than 308 digits, so never in 300 characters without one (``float`` gives inf, never
    nan, for a NUMBER)."""
    return len(text) > 300 or "e" in text or "E" in text


def _name(text: str, pos: int, lines: _Lines, axis: bool) -> nodes.Name:
    lower = text.lower()
    if lower in _NOT_NAMES or (lower[0] == "." and _NUMBER_AT.match(lower) is not None
                               ) or (axis and lower not in ("x", "y", "z")):
        raise _Bail
    return nodes.Name(lower if axis else text, lines.span(pos, len(text)))


def _trailing(text: str, pos: int, lines: _Lines) -> nodes.Name | None:
    """A trailing optional name, or None where Lark lexes it as a keyword or a number: the
    next command starts there (``move 1 2 3`` then ``rotate``)."""
    lower = text.lower()
    if lower in _KEYWORDS or (lower[0] == "." and _NUMBER_AT.match(lower) is not None):
        return None
    if lower in RESERVED:
        raise _Bail
    return nodes.Name(text, lines.span(pos, len(text)))


def _easing(text: str) -> str | None:
    """The easing as Lark's path keeps it (lowered); None where the word is a keyword (the
    next command starts there: Lark's keywords win over EASING); an easing that
    ``resolve_easing`` does not know goes to Lark (its path decides what the word is)."""
    lower = text.lower()
    if lower in _KEYWORDS:
        return None
    if resolve_easing(text) is None:
        raise _Bail
    return lower


def _reader(name: str, regex: re.Pattern[str], index: list[int | None]) -> Read:
    """``name``'s reader (``Read``), written as Python and compiled once, as ``dataclasses``
    writes an ``__init__``: each field of the node in a statement from its group, the same
    fields from the same children as ``Builder.command`` fills them from Lark's (by
    ``builder.layout``); a loop over a plan of the fields was a third of the fast path. A
    trailing optional name that Lark lexes as a keyword or a number is the next command's
    start (``move 1 2 3`` then ``rotate``): the command ends before it, as Lark ends it."""
    node, slots, _named = layout(name)
    last = index[-1] if index and _trails(args_of(_SUPPORTED[name].syntax)[-1]) else None
    env: dict[str, Any] = {"_match": regex.match, "_node": node, "_run": _run, "_name": _name,
                           "_number": _number, "_trailing": _trailing, "_easing": _easing}
    values = {f.name: None if f.default is dataclasses.MISSING else f.default
              for f in dataclasses.fields(node)}
    if "command" in values:
        values["command"] = name
    code = {field: f"d_{field}" for field in values}
    code["span"] = "span"
    body = ["m = _match(text, pos)", "if m is None:", "    return -1", "g = m.groups()",
            "stop = m.end()", f"span = lines.span(pos, len(g[{regex.groupindex['kw'] - 1}]))"]
    for field, child, count, kind, default, as_tuple, span_field in slots:
        values[field], group = default, index[child - 1]
        assert group is not None  # a slot's first child has a group (a run's others none)
        raw, code[field] = f"g[{group - 1}]", f"v_{field}"
        made = ("_run(t)" if count > 1 or as_tuple else "_number(t)" if kind == "NUMBER"
                else f"_name(t, m.start({group}), lines, {kind == 'AXIS'})" if kind != "MODE"
                and kind != "FILENAME" else "t.lower()" if kind == "MODE" else "t")
        body.append(f"t = {raw}")
        if kind == "EASING":  # last; a keyword there is the next command's
            body += ["if t is not None and (t := _easing(t)) is None:",
                     f"    stop = m.start({group})"]
            made = "t"
        if group == last:  # Lark ends the command before it (after the blanks before it)
            body += ["if t is None:", f"    v_{field} = d_{field}",
                     f"elif (v_{field} := _trailing(t, m.start({group}), lines)) is None:",
                     f"    stop, v_{field} = m.start({group}), d_{field}"]
        else:
            body.append(f"v_{field} = d_{field} if t is None else {made}")
        if span_field:
            code[span_field] = f"v_{span_field}"
            body.append(f"v_{span_field} = d_{span_field} if t is None else "
                        f"lines.span(m.start({group}), len(t))")
    env.update((f"d_{field}", value) for field, value in values.items())
    fields = ", ".join(code[f.name] for f in dataclasses.fields(node))
    source = "\n    ".join([f"def read_{name}(text, pos, lines, out):", *body,
                           f"out.append(_node({fields}))", "return stop"])
    exec(source, env)  # noqa: S102 (our own source, from the command table)
    reader: Read = env[f"read_{name}"]
    return reader
