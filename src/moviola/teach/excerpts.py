"""The text of a command in its script, for captions and picks.

Input: the script's text and its program (the ops' positions: a command's keyword).
Knows: where a command's text ends: at the next op's keyword on the same line, or at the end
of the line (a command split over lines shows its first line); comments are not part of it.
Output: the command's text with its blanks collapsed, e.g. ``sphere red 250 250 0 100``.
"""

from __future__ import annotations

import re

from moviola.diagnostics import Span, escaped
from moviola.program import ops

_COMMENT = re.compile(r"(//|#).*")


def excerpts(source: str, program: ops.Program) -> dict[int, str]:
    """By index into ``program.ops``: the text of each op that has a place in ``source``."""
    lines = source.split("\n")
    out: dict[int, str] = {}
    spans = [program.where(op) for op in program.ops]
    for k, span in enumerate(spans):
        if span is None or not 0 < span.line <= len(lines):
            continue
        after = next((s for s in spans[k + 1:] if s is not None), None)
        out[k] = _text(lines[span.line - 1], span, after)
    return out


def _text(line: str, span: Span, after: Span | None) -> str:
    end = after.col - 1 if after is not None and after.line == span.line else len(line)
    text = _COMMENT.sub("", line[span.col - 1:end])
    return escaped(" ".join(text.split()))
