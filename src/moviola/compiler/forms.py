"""Scripts of the earlier assignments (before the coordinate stack, the notes' §5.1).

Input: a parsed script's commands.
Knows: MDL.md's rule for telling them apart — a script that uses ``ident`` or ``apply`` keeps one
global matrix (transforms left-multiply it, shapes collect in a list that ``apply`` transforms),
so the stack commands ``push``, ``pop`` and ``save_coord_system`` mean nothing in it.
Output: where the script first uses the form, and the warning for a stack command in it.
"""

from __future__ import annotations

from collections.abc import Sequence

from moviola.compiler import nodes
from moviola.diagnostics import Diagnostic, Severity

STACK_ONLY: dict[type, str] = {
    nodes.Push: "push", nodes.Pop: "pop", nodes.SaveCoordSystem: "save_coord_system"}


def first_use(commands: Sequence[nodes.Command]) -> nodes.Ident | nodes.Apply | None:
    """The first ``ident`` or ``apply``, or None for a coordinate-stack script."""
    return next((c for c in commands if isinstance(c, nodes.Ident | nodes.Apply)), None)


def no_stack(command: nodes.Push | nodes.Pop | nodes.SaveCoordSystem,
             first: nodes.Ident | nodes.Apply) -> Diagnostic:
    """A stack command in a one-matrix script: skipped, with a warning."""
    word = STACK_ONLY[type(command)]
    return Diagnostic(
        Severity.WARNING, f"{word} has no effect: this script uses ident/apply (one global "
        "matrix, no coordinate stack)", command.span,
        f"the {type(first).__name__.lower()} on line {first.span.line} puts the whole script "
        "in the earlier assignments' form")
