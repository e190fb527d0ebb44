"""Diagnostics: source spans, messages and their rendering.

Input: a span (file, line, column) and a message from any stage.
Knows: how a compiler error looks — ``file:line:col: error: message``, the source line, a caret.
Output: text for a terminal (optionally coloured) and ``CompileError`` carrying every diagnostic.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import NamedTuple

from moviola.errors import MoviolaError

ECHO_LIMIT = 80  # characters of a name or path the user wrote, echoed in a message
_WORD_LIMIT = 240  # any other run of non-blank characters (an absolute path in a hint)
# Control characters (C0 and C1, DEL) but the tab and newline a message may hold.
_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f]")
_QUOTED = re.compile(rf"'([^'\n]{{{ECHO_LIMIT + 1},}})'")
_LONG_WORD = re.compile(rf"\S{{{_WORD_LIMIT + 1},}}")


def escaped(text: str) -> str:
    """``text`` with control characters shown as escapes (``\\x00``, ``\\x1b``): a NUL or an
    ESC from a script never reaches the terminal raw."""
    return _CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}", text)


def bounded(text: str) -> str:
    """A message as shown: control characters escaped, a quoted name or path longer than
    ``ECHO_LIMIT`` cut with an ellipsis (a 10 MB ``save`` name is not echoed whole), and any
    other very long run of non-blank characters likewise."""
    text = _QUOTED.sub(lambda m: f"'{m.group(1)[:ECHO_LIMIT]}…'", escaped(text))
    return _LONG_WORD.sub(lambda m: m.group()[:_WORD_LIMIT] + "…", text)


def short(text: str, limit: int = 40) -> str:
    """Text a script wrote, for a message: long runs cut, control characters escaped."""
    cut = text if len(text) <= limit else text[:limit] + "…"
    return cut.encode("unicode_escape").decode("ascii") if not cut.isprintable() else cut


class Severity(StrEnum):
    ERROR = "error"
    WARNING = "warning"
    NOTE = "note"


class Span(NamedTuple):
    """A region of a source file. Lines and columns are 1-based; ``end_col`` is exclusive.
    A named tuple, not a dataclass: a script of a million lines makes two million of them,
    and a tuple is made in 40% of a frozen dataclass's time."""

    file: str
    line: int
    col: int
    end_line: int | None = None
    end_col: int | None = None

    def location(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One finding; its message and hint are ``bounded`` as made, whoever made them."""

    severity: Severity
    message: str
    span: Span | None = None
    hint: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "message", bounded(self.message))
        if self.hint is not None:
            object.__setattr__(self, "hint", bounded(self.hint))

    @property
    def is_error(self) -> bool:
        return self.severity is Severity.ERROR

    @property
    def position(self) -> tuple[int, int]:
        """(line, column), the order diagnostics are shown in; those without a place last."""
        return (self.span.line, self.span.col) if self.span else (1 << 30, 0)


@dataclass
class CompileError(MoviolaError):
    """Raised when a script cannot be compiled; carries every diagnostic of the run."""

    diagnostics: list[Diagnostic]
    sources: dict[str, str] = field(default_factory=dict)

    def __str__(self) -> str:
        return render_all(self.diagnostics, self.sources, color=False)


_COLORS = {
    Severity.ERROR: "\x1b[1;31m",
    Severity.WARNING: "\x1b[1;35m",
    Severity.NOTE: "\x1b[1;36m",
}
_BOLD = "\x1b[1m"
_GREEN = "\x1b[1;32m"
_RESET = "\x1b[0m"


def _source_line(lines: dict[str, list[str]], sources: dict[str, str], span: Span
                 ) -> str | None:
    """The line ``span`` is on; each source is split once (``lines`` keeps the splits for
    one rendering), so showing many diagnostics of a large file stays linear."""
    if span.file not in lines:
        text = sources.get(span.file)
        if text is None:
            return None
        lines[span.file] = text.split("\n")  # the lexer counts only \n as a line break
    found = lines[span.file]
    if not 1 <= span.line <= len(found):
        return None
    return found[span.line - 1]


def _caret(line: str, span: Span) -> str:
    """The caret under ``span`` in ``line`` as shown (``escaped``: a control character takes
    the width of its escape)."""
    start = max(span.col - 1, 0)
    if span.end_col is not None and (span.end_line in (None, span.line)):
        width = max(span.end_col - span.col, 1)
    else:
        width = 1
    width = min(width, max(len(line) - start, 1))
    width = max(len(escaped(line[start:start + width])), 1)
    # Keep tabs so the caret lines up under the same glyphs as the source line.
    pad = "".join("\t" if ch == "\t" else " " for ch in escaped(line[:start]))
    return pad + "^" + "~" * (width - 1)


def render(diag: Diagnostic, sources: dict[str, str], color: bool = False,
           lines: dict[str, list[str]] | None = None) -> str:
    """One diagnostic as text: header, source line (control characters escaped) and caret,
    then the hint. ``lines``: the sources already split, shared by ``render_all``."""

    def paint(code: str, text: str) -> str:
        return f"{code}{text}{_RESET}" if color else text

    sev = paint(_COLORS[diag.severity], f"{diag.severity.value}:")
    where = paint(_BOLD, diag.span.location() + ":") + " " if diag.span else ""
    out = [f"{where}{sev} {paint(_BOLD, diag.message) if color else diag.message}"]
    if diag.span is not None:
        line = _source_line({} if lines is None else lines, sources, diag.span)
        if line is not None and len(line) <= 400:
            gutter = f"{diag.span.line:>5} | "
            out.append(gutter + escaped(line))
            out.append(" " * (len(gutter) - 2) + "| " + paint(_GREEN, _caret(line, diag.span)))
    if diag.hint:
        out.append(paint(_COLORS[Severity.NOTE], "help:") + " " + diag.hint)
    return "\n".join(out)


MAX_SHOWN = 100  # diagnostics shown at once: 100,000 stray pops need not all be printed


def render_all(diags: Iterable[Diagnostic], sources: dict[str, str], color: bool = False,
               limit: int = MAX_SHOWN) -> str:
    """Every diagnostic as text, up to ``limit`` of them, then how many more there are."""
    diags = list(diags)
    lines: dict[str, list[str]] = {}
    shown = [render(d, sources, color, lines) for d in diags[:limit]]
    if len(diags) > limit:
        more = diags[limit:]
        shown.append(render(Diagnostic(Severity.NOTE, f"{len(more)} more not shown "
                                       f"({summary(more)}); fix these and run again"),
                            sources, color))
    return "\n".join(shown)


def summary(diags: Sequence[Diagnostic]) -> str:
    """``2 errors, 1 warning`` style count, or an empty string."""
    errors = sum(d.severity is Severity.ERROR for d in diags)
    warnings = sum(d.severity is Severity.WARNING for d in diags)
    parts = []
    if errors:
        parts.append(f"{errors} error{'s' if errors != 1 else ''}")
    if warnings:
        parts.append(f"{warnings} warning{'s' if warnings != 1 else ''}")
    return ", ".join(parts)


def closest(name: str, candidates: Iterable[str]) -> str | None:
    """The candidate most like ``name`` (for "did you mean"), or None if nothing is close.

    Close: about one edit (a letter added, dropped or changed, or two neighbours swapped) for
    every five letters of ``name`` (rounded), at least one — ``sphre`` is ``sphere``,
    ``bxo`` is ``box``, ``bounce_ot`` is ``bounce_out``, but ``tetra`` (three edits from
    ``texture``) is no command. Case is ignored; the fewest edits win, then the first
    candidate."""
    word = name.lower()
    allowed = max(1, len(word) // 5 + (len(word) % 5 > 2))
    best: tuple[int, str] | None = None
    for candidate in candidates:
        other = candidate.lower()
        if abs(len(other) - len(word)) > allowed:
            continue
        edits = _edits(word, other)
        if edits <= allowed and (best is None or edits < best[0]):
            best = (edits, candidate)
    return None if best is None else best[1]


def _edits(a: str, b: str) -> int:
    """The optimal string alignment distance: additions, removals, changes and swaps of two
    neighbouring letters, each one edit, no letter edited twice."""
    before: list[int] = []
    row = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        earlier, before, row = before, row, [i] + [0] * len(b)
        for j, cb in enumerate(b, 1):
            row[j] = min(before[j] + 1, row[j - 1] + 1, before[j - 1] + (ca != cb))
            if i > 1 and j > 1 and ca == b[j - 2] and a[i - 2] == cb:
                row[j] = min(row[j], earlier[j - 2] + 1)
    return row[-1]
