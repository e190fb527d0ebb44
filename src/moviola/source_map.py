"""Where things are in a script: a position (``Pos``) and the map that turns one into a line
and a column (``SourceMap``).

Input: a script's file name and text; the start and end offsets of a token (``pos``).
Knows: a position is one int, the start offset shifted up past the end offset. The syntax tree
and the operations hold positions, not spans: a script of a million lines holds a million of
them, an int is made in a fifth of a span's time and the cyclic collector never tracks one
(benchmarks/README.md, "The compiler"). Go's ``token.Pos`` and Clang's ``SourceLocation`` are
offsets the same way; lines and columns are counted only when a message or a tool asks.
Output: the ``Span`` of a position (line and columns 1-based, on the start's line).
"""

from __future__ import annotations

import bisect
import re

from moviola.diagnostics import Span

Pos = int  # start << _SHIFT | end, offsets into the script's text
_SHIFT = 40  # offsets below 2**40: no script is a terabyte
_END = (1 << _SHIFT) - 1
_NEWLINE = re.compile("\n")
_CHUNK = 1 << 16  # characters counted at least at a time: a line early on costs no whole count


def pos(start: int, end: int) -> Pos:
    """The position of ``text[start:end]``."""
    return start << _SHIFT | end


def start_of(at: Pos) -> int:
    """Where the text of ``at`` starts (an offset)."""
    return at >> _SHIFT


def end_of(at: Pos) -> int:
    """Where the text of ``at`` ends (an offset, exclusive)."""
    return at & _END


class SourceMap:
    """The lines of one script, counted as far as the questions reach (a clean compile asks
    about its first lines at most). Safe to ask from several threads at once (the frames of
    a render share their program's map): what is counted is published as one new value, never
    changed in place, so each question reads a whole count."""

    __slots__ = ("_lines", "file", "text")

    def __init__(self, file: str, text: str) -> None:
        self.file, self.text = file, text
        # Where each line starts, for the text up to the offset beside it.
        self._lines: tuple[list[int], int] = ([0], 0)

    def __reduce__(self) -> tuple[type[SourceMap], tuple[str, str]]:
        return SourceMap, (self.file, self.text)

    def span(self, at: Pos) -> Span:
        """The span of ``at`` (a token's: on one line)."""
        start, end = at >> _SHIFT, at & _END
        starts = self._starts_to(start)
        line = bisect.bisect_right(starts, start)
        col = start - starts[line - 1] + 1
        return Span(self.file, line, col, line, col + end - start)

    def maybe_span(self, at: Pos | None) -> Span | None:
        return None if at is None else self.span(at)

    def line(self, at: Pos) -> int:
        """The line ``at`` starts on."""
        return self.line_of(at >> _SHIFT)

    def covering(self, first: Pos | None, last: Pos | None) -> Pos | None:
        """From ``first``'s start to ``last``'s end (``frames 0 50`` of a vary: the range a
        message names), or None when either is missing; where they are on different lines,
        ``first``."""
        if first is None or last is None:
            return None
        if self.line(first) != self.line(last):
            return first
        return first >> _SHIFT << _SHIFT | last & _END

    def line_of(self, offset: int) -> int:
        """The 1-based line of ``offset`` (a line break belongs to the line it ends)."""
        return bisect.bisect_right(self._starts_to(offset), offset)

    def _starts_to(self, offset: int) -> list[int]:
        """Where each line starts, counted at least as far as ``offset``; each count goes at
        least twice as far as the last (a whole file's counting stays linear)."""
        starts, counted = self._lines
        if offset > counted < len(self.text):
            end = min(len(self.text), max(offset, 2 * counted, counted + _CHUNK))
            starts = [*starts, *(m.end() for m in _NEWLINE.finditer(self.text, counted, end))]
            self._lines = (starts, end)
        return starts
