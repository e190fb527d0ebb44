"""Scripts of the earlier assignments (before the coordinate stack, the notes' §5.1).

Input: a script's operations, and its first ``ident`` or ``apply``.
Knows: MDL.md's rule for telling them apart — a script that uses ``ident`` or ``apply`` keeps one
global matrix (transforms left-multiply it, shapes collect in a list that ``apply`` transforms),
so the stack commands ``push``, ``pop`` and ``save_coord_system`` mean nothing in it.
Output: a script's operations in that form (its stack's skipped, with warnings).
"""

from __future__ import annotations

import dataclasses
from typing import Any

from moviola.compiler import nodes
from moviola.diagnostics import Diagnostic, Severity, Span
from moviola.program import ops
from moviola.source_map import SourceMap

# The stack's operations, each by the command that writes it.
STACK_ONLY: dict[type, str] = {
    ops.Push: "push", ops.Pop: "pop", ops.SaveCoordSystem: "save_coord_system"}
_COORDS = ("coords", "start_coords", "end_coords")  # the fields that name a coordinate system


def one_matrix(program: list[ops.Op], first: nodes.Ident | nodes.Apply, source: SourceMap
               ) -> tuple[list[ops.Op], list[Diagnostic]]:
    """The operations of a script in the earlier assignments' form (``first``: its first
    ``ident`` or ``apply``): the stack's are skipped, each with a warning, and no shape uses
    a coordinate system."""
    kept: list[ops.Op] = []
    warnings = []
    op: Any
    for op in program:
        word = STACK_ONLY.get(type(op))
        if word is not None:
            warnings.append(no_stack(word, source.maybe_span(op.span), first, source))
            continue
        named = {f: None for f in _COORDS if getattr(op, f, None) is not None}
        kept.append(dataclasses.replace(op, **named) if named else op)
    return kept, warnings


def no_stack(word: str, span: Span | None, first: nodes.Ident | nodes.Apply,
             source: SourceMap) -> Diagnostic:
    """A stack command in a one-matrix script: skipped, with a warning."""
    return Diagnostic(
        Severity.WARNING, f"{word} has no effect: this script uses ident/apply (one global "
        "matrix, no coordinate stack)", span,
        f"the {type(first).__name__.lower()} on line {source.line(first.span)} puts the whole "
        "script in the earlier assignments' form")
