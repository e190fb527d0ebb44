"""The AST builder: Lark's parse tree → ``nodes`` (frozen dataclasses with spans).

Input: a parse tree of complete commands (from ``parser``) and the file name.
Knows: the command table's ``syntax`` of each command, which says which children of its rule
fill which field of its node (the node is made by field name, never by a hand-kept position);
and what the grammar cannot check: finite numbers, rotation axes, names that are reserved words.
Output: a list of ``nodes.Command``; errors appended to the caller's diagnostics list.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from typing import Any

from lark import Token, Tree

from moviola.compiler import nodes
from moviola.compiler.commands import BY_NAME, RESERVED, SHADING_MODES, SIGNATURES, args_of
from moviola.diagnostics import Diagnostic, Severity, Span

# (field, first child, number of children, kind, optional default, as a tuple, the field that
# gets the token's span or "")
Slot = tuple[str, int, int, str, Any, bool, str]


def token_span(filename: str, tok: Token) -> Span:
    return Span(filename, tok.line or 1, tok.column or 1, tok.end_line, tok.end_column)


def short(text: str, limit: int = 40) -> str:
    """Text for a message: long runs are cut, control characters escaped."""
    cut = text if len(text) <= limit else text[:limit] + "…"
    return cut.encode("unicode_escape").decode("ascii") if not cut.isprintable() else cut


@functools.cache
def layout(command: str) -> tuple[type, tuple[Slot, ...], bool]:
    """Where each field of ``command``'s node is among its rule's children (the keyword is
    child 0; ``maybe_placeholders`` keeps absent optionals as None, so positions are fixed),
    and whether the node records the command's name."""
    entry = BY_NAME[command]
    fields = {f.name for f in dataclasses.fields(entry.node)}
    slots: list[Slot] = []
    at = 1
    for arg in args_of(entry.syntax):
        if arg.field:
            span_field = arg.field + "_span" if arg.field + "_span" in fields else ""
            slots.append((arg.field, at, arg.count, arg.kind, arg.default, arg.as_tuple,
                          span_field))
        at += arg.count
    return entry.node, tuple(slots), "command" in fields


class Builder:
    """Lark tree → nodes; checks what the grammar cannot (finite numbers, axes, reserved names)."""

    def __init__(self, filename: str, diagnostics: list[Diagnostic]) -> None:
        self.filename = filename
        self.diagnostics = diagnostics
        self.convert: dict[str, Callable[[Token], Any]] = {
            "NUMBER": self.number, "NAME": self.name, "AXIS": self.axis, "FILENAME": str,
            "MODE": _lower, "EASING": _lower}

    def _span(self, tok: Token) -> Span:
        return token_span(self.filename, tok)

    def _error(self, message: str, span: Span, hint: str | None = None) -> None:
        self.diagnostics.append(Diagnostic(Severity.ERROR, message, span, hint))

    def transform(self, tree: Tree[Token]) -> list[nodes.Command]:
        """The commands of a ``start`` tree (``?command`` is inlined: its children are the
        commands' own trees)."""
        out = []
        for sub in tree.children:
            assert isinstance(sub, Tree)
            out.append(self.command(str(sub.data), sub.children))  # type: ignore[arg-type]
        return out

    def command(self, name: str, children: list[Token | None]) -> Any:
        node, slots, named = layout(name)
        keyword = children[0]
        assert keyword is not None
        values: dict[str, Any] = {"span": self._span(keyword)}
        if named:
            values["command"] = name
        for field, at, count, kind, default, as_tuple, span_field in slots:
            if kind == "ANY":
                values[field] = tuple(self.word(t) for t in children[at:] if t is not None)
                continue
            first = children[at]
            if first is None:
                values[field] = default
            elif as_tuple:
                convert = self.convert[kind]
                values[field] = tuple(convert(t) for t in children[at:at + count]
                                      if t is not None)
            else:
                values[field] = self.convert[kind](first)
                if span_field:
                    values[span_field] = self._span(first)
        return node(**values)

    # -- tokens --------------------------------------------------------------------------------
    def number(self, tok: Token) -> float:
        value = float(tok)
        if not math.isfinite(value):
            self._error(f"number out of range: '{short(tok)}'", self._span(tok),
                        "numbers must be finite (at most about 1.8e308)")
            return 0.0
        return value

    def name(self, tok: Token) -> nodes.Name:
        if tok.lower() in RESERVED:
            what = "a shading mode" if tok.lower() in SHADING_MODES else "a command name"
            self._error(f"'{tok}' is {what} and cannot be used as a name", self._span(tok))
        return nodes.Name(str(tok), self._span(tok))

    def axis(self, tok: Token) -> nodes.Name:
        axis = self.name(tok)
        if axis.text.lower() not in ("x", "y", "z"):
            self._error(f"rotate axis must be x, y or z, got '{axis.text}'", axis.span,
                        "usage: " + SIGNATURES["rotate"].usage)
        return nodes.Name(axis.text.lower(), axis.span)

    def word(self, tok: Token) -> str | float:
        """An argument of ``texture``: a number or a name's text."""
        return self.number(tok) if tok.type == "NUMBER" else self.name(tok).text


def _lower(tok: Token) -> str:
    return str(tok).lower()
