"""Plans: how each command is read, made from its entry in the command table.

Input: a command's name (its entry in ``commands.TABLE``, its node class).
Knows: for each argument of the entry's ``syntax``, in order, how the parser takes it: the
token kind and how many, whether it may be left out, which field of the node (and of its
position) it fills, whether the command may end before it, whether a number may stand there,
whether vary's easing may come before the numbers; the node's fields before any is read.
Output: ``Plan`` (made once a run per command, on its first use: ``plan_of``).
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Any, NamedTuple

from moviola.compiler.commands import BY_NAME, Command, args_of

# One argument: (kind, count, optional, at, span_at, as_tuple, ends, number_here,
# easing_first) — its kind (``commands``' syntax), how many tokens, whether it may be left out,
# the position of its field (and of its span's field, or -1) among the node's, whether it
# makes a tuple, whether the command may end before it, whether a number may stand where it
# starts, whether an easing written before the numbers is taken here.
Step = tuple[str, int, bool, int, int, bool, bool, bool, bool]


class Plan(NamedTuple):
    """How one command is read: its entry, its node, the node's arguments before any is read
    (the defaults, ``command`` filled in), where the keyword's span goes, its steps, and the
    positions of its easing's fields (or -1)."""

    entry: Command
    node: type
    defaults: tuple[Any, ...]
    span_at: int
    steps: tuple[Step, ...]
    easing_at: tuple[int, int]
    read: str  # the parser's method that reads it, where its syntax cannot say it ("": none)


@functools.cache
def plan_of(name: str) -> Plan:
    """The plan of the command ``name``, made on its first use."""
    entry = BY_NAME[name]
    fields = [f.name for f in dataclasses.fields(entry.node)]
    defaults: list[Any] = [
        entry.name if f.name == "command" else None if f.default is dataclasses.MISSING
        else f.default for f in dataclasses.fields(entry.node)]
    args = args_of(entry.syntax)
    kinds = [a.kind for a in args]
    # ``vary k linear 0 9 0 1``: where the easing follows numbers, it may be written first.
    easing_first = kinds.index("NUMBER") if kinds[-2:] == ["NUMBER", "EASING"] else -1
    steps: list[Step] = []
    easing_at = (-1, -1)
    for i, arg in enumerate(args):
        rest = [(a.kind, a.optional or a.kind == "ANY") for a in args[i:]]
        number_here = False
        for kind, optional in rest:
            number_here = kind in ("NUMBER", "ANY")
            if number_here or not optional:
                break
        at = fields.index(arg.field)
        span_at = fields.index(arg.field + "_span") if arg.field + "_span" in fields else -1
        if arg.default is not None or arg.kind == "ANY":
            defaults[at] = arg.default if arg.kind != "ANY" else ()
        if arg.kind == "EASING":
            easing_at = (at, span_at)
        steps.append((arg.kind, arg.count, rest[0][1], at, span_at, arg.as_tuple,
                      all(optional for _, optional in rest), number_here, i == easing_first))
    return Plan(entry, entry.node, tuple(defaults), fields.index("span"), tuple(steps),
                easing_at, entry.read)
