"""Diagnostics: source spans, messages and their rendering.

Input: a span (file, line, column) and a message from any stage.
Knows: how a compiler error looks — ``file:line:col: error: message``, the source line, a caret.
Output: text for a terminal (optionally coloured) and ``CompileError`` carrying every diagnostic.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from enum import StrEnum


class Severity(StrEnum):
    ERROR = "error"
    WARNING = "warning"
    NOTE = "note"


@dataclass(frozen=True, slots=True)
class Span:
    """A region of a source file. Lines and columns are 1-based; ``end_col`` is exclusive."""

    file: str
    line: int
    col: int
    end_line: int | None = None
    end_col: int | None = None

    def location(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


@dataclass(frozen=True, slots=True)
class Diagnostic:
    severity: Severity
    message: str
    span: Span | None = None
    hint: str | None = None

    @property
    def is_error(self) -> bool:
        return self.severity is Severity.ERROR

    @property
    def position(self) -> tuple[int, int]:
        """(line, column), the order diagnostics are shown in; those without a place last."""
        return (self.span.line, self.span.col) if self.span else (1 << 30, 0)


@dataclass
class CompileError(Exception):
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


def _source_line(sources: dict[str, str], span: Span) -> str | None:
    text = sources.get(span.file)
    if text is None:
        return None
    lines = text.split("\n")  # the lexer counts only \n as a line break
    if not 1 <= span.line <= len(lines):
        return None
    return lines[span.line - 1]


def _caret(line: str, span: Span) -> str:
    start = max(span.col - 1, 0)
    if span.end_col is not None and (span.end_line in (None, span.line)):
        width = max(span.end_col - span.col, 1)
    else:
        width = 1
    width = min(width, max(len(line) - start, 1))
    # Keep tabs so the caret lines up under the same glyphs as the source line.
    pad = "".join("\t" if ch == "\t" else " " for ch in line[:start])
    return pad + "^" + "~" * (width - 1)


def render(diag: Diagnostic, sources: dict[str, str], color: bool = False) -> str:
    """One diagnostic as text: header, source line and caret, then the hint."""

    def paint(code: str, text: str) -> str:
        return f"{code}{text}{_RESET}" if color else text

    sev = paint(_COLORS[diag.severity], f"{diag.severity.value}:")
    where = paint(_BOLD, diag.span.location() + ":") + " " if diag.span else ""
    out = [f"{where}{sev} {paint(_BOLD, diag.message) if color else diag.message}"]
    if diag.span is not None:
        line = _source_line(sources, diag.span)
        if line is not None and len(line) <= 400:
            gutter = f"{diag.span.line:>5} | "
            out.append(gutter + line)
            out.append(" " * (len(gutter) - 2) + "| " + paint(_GREEN, _caret(line, diag.span)))
    if diag.hint:
        out.append(paint(_COLORS[Severity.NOTE], "help:") + " " + diag.hint)
    return "\n".join(out)


def render_all(diags: Iterable[Diagnostic], sources: dict[str, str], color: bool = False) -> str:
    return "\n".join(render(d, sources, color) for d in diags)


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
    """The candidate most like ``name`` (for "did you mean"), or None if nothing is close."""
    import difflib

    by_lower = {c.lower(): c for c in candidates}
    matches = difflib.get_close_matches(name.lower(), list(by_lower), n=1, cutoff=0.6)
    return by_lower[matches[0]] if matches else None
