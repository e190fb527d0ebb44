"""The MDL scanner: source text → tokens, one at a time, each with where it is.

Input: the text of a script (its byte-order mark removed) and its file name (for spans).
Knows: MDL's lexical structure (MDL.md, "Lexical structure"), stated here and nowhere else —
blanks and comments (``//`` or ``#`` to the end of the line, ``/* … */`` over lines) separate
tokens, and a token is
  * NUMBERS: one number (``-3``, ``4.``, ``.5``, ``+2``, ``1e-3``; it may not run into a name
    character: ``3x`` is no number), or several separated by blanks on one line, as one token
    (the parser takes as many as a command needs, ``take_numbers``);
  * WORD: a letter, ``_`` or ``.``, then letters, digits, ``_`` and ``.`` (ASCII): a name, a
    command keyword, a shading mode or ``quit``/``end``, which is the parser's call by where
    it stands;
  * COLON (``:``); OTHER: any other run of non-blank characters (junk, or an unclosed ``/*``);
    END.
And the tokens that exist only where the parser asks for one (``take``): a FILENAME (any run of
non-blank characters), a MESH_WORD (the word after ``mesh``: non-blank, no ``:``), an EASING (a
word, ``-`` allowed, maybe a direction as a second word on the line: ``sine in``), a NAME where
a number may not stand (``.5`` is a name there), and REST (everything after ``quit``).
Output: the current token (``kind``, ``text``, ``start``, ``end``); positions (``source_map``)
and, for messages, spans.
"""

from __future__ import annotations

import re
from collections.abc import Iterator

from moviola.diagnostics import Span
from moviola.source_map import Pos, SourceMap, pos

NUMBERS, WORD, COLON, OTHER, END = 1, 2, 3, 4, 5  # the group of each kind in ``_TOKEN``

_NAME_CHAR = "A-Za-z0-9_."
# Possessive: a shorter match would end before a digit, '.', 'e' or 'E', where no number ends.
NUMBER = rf"[+-]?+(?:\d++(?:\.\d*+)?+|\.\d++)(?:[eE][+-]?+\d++)?+(?![{_NAME_CHAR}])"
_RUN = rf"{NUMBER}(?:[ \t]++{NUMBER})*+"
NAME = re.compile(rf"[A-Za-z_.][{_NAME_CHAR}]*")
_BLANKS_AND_COMMENTS = r"(?:\s+|//[^\n]*|\#[^\n]*|/\*[\s\S]*?\*/)*+"
_TOKEN = re.compile(_BLANKS_AND_COMMENTS + rf"(?:({_RUN})|({NAME.pattern})|(:)|(\S+)|(\Z))")
FILENAME = re.compile(r"\S+")
MESH_WORD = re.compile(r"[^\s:]+")
EASING = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*"
                    rf"(?:[ \t]+(?:in_out|in-out|inout|in|out)(?![{_NAME_CHAR}]))?",
                    re.ASCII | re.IGNORECASE)
REST = re.compile(r"\S[\s\S]*")
_ONE_NUMBER = re.compile(NUMBER)


class Scanner:
    """The tokens of one text, read forward; ``seek`` goes back or on (error recovery)."""

    __slots__ = ("_limit", "_match", "_tokens", "end", "filename", "kind", "map", "source",
                 "start", "text")

    def __init__(self, text: str, filename: str, source_map: SourceMap | None = None) -> None:
        self.source, self.filename = text, filename
        self.map = SourceMap(filename, text) if source_map is None else source_map
        self.seek(0)

    def seek(self, pos: int, limit: int | None = None) -> None:
        """The current token becomes the first one at or after ``pos``; with ``limit``, the
        text ends there until the next ``seek``."""
        self._limit = len(self.source) if limit is None else limit
        self._tokens = _TOKEN.finditer(self.source, pos, self._limit)
        self.advance()

    def advance(self) -> None:
        """The next token (never past END: it matches at the end of the text)."""
        m = next(self._tokens)
        self._match: re.Match[str] | None = m  # None once it is no longer the current token's
        kind = self.kind = m.lastindex or END
        self.text = m[kind]
        self.start, self.end = m.span(kind)

    def starts_line(self) -> bool:
        """Whether a line break comes between the token before and the current one."""
        m = self._match
        return m is not None and self.source.find("\n", m.start(), self.start) >= 0

    def take(self, pattern: re.Pattern[str]) -> tuple[str, int, int] | None:
        """A token of ``pattern`` where the current token starts (a FILENAME, an EASING, …),
        as (text, start, end), and the scanner after it; None if it does not match there."""
        m = pattern.match(self.source, self.start, self._limit)
        if m is None:
            return None
        if m.end() != self.end:
            self._tokens = _TOKEN.finditer(self.source, m.end(), self._limit)
        self.advance()
        return m.group(), m.start(), m.end()

    def take_numbers(self, count: int) -> list[str]:
        """Up to ``count`` numbers of the current NUMBERS token, as written; the ones left
        stay the current token."""
        parts = self.text.split(None, count)
        if len(parts) > count:
            rest = parts.pop()
            self.text, self.start, self._match = rest, self.end - len(rest), None
        else:
            self.advance()
        return parts

    def newline_between(self, start: int, end: int) -> bool:
        return self.source.find("\n", start, end) >= 0

    def tokens_from(self, pos: int) -> Iterator[tuple[int, str, int, int]]:
        """(kind, text, start, end) of every token from ``pos`` to the end (END excluded)."""
        for m in _TOKEN.finditer(self.source, pos):
            kind = m.lastindex or END
            if kind == END:
                return
            yield kind, m[kind], m.start(kind), m.end(kind)

    def number_at(self, start: int) -> Pos:
        """The position of the number that starts at ``start``."""
        m = _ONE_NUMBER.match(self.source, start)
        assert m is not None
        return pos(start, m.end())

    def span(self, start: int, end: int) -> Span:
        """The span of ``source[start:end]`` (on one line), for a message."""
        return self.map.span(pos(start, end))


def numbers_of(text: str, start: int) -> list[tuple[str, int, int]]:
    """Each number of a NUMBERS token that starts at ``start``: (text, start, end)."""
    return [(m.group(), start + m.start(), start + m.end())
            for m in _ONE_NUMBER.finditer(text)]
