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
import re
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from moviola.compiler import nodes
from moviola.compiler.commands import BY_NAME, RESERVED, SHADING_MODES, SIGNATURES, args_of
from moviola.compiler.knobs import resolve_easing
from moviola.diagnostics import Diagnostic, Severity, Span

if TYPE_CHECKING:  # Lark is imported only where it parses (the fast path needs it not)
    from lark import Token, Tree

# (field, first child, number of children, kind, optional default, as a tuple, the field that
# gets the token's span or "")
Slot = tuple[str, int, int, str, Any, bool, str]


def token_span(filename: str, tok: Token) -> Span:
    return Span(filename, tok.line or 1, tok.column or 1, tok.end_line, tok.end_column)


def short(text: str, limit: int = 40) -> str:
    """Text for a message: long runs are cut, control characters escaped."""
    cut = text if len(text) <= limit else text[:limit] + "…"
    return cut.encode("unicode_escape").decode("ascii") if not cut.isprintable() else cut


NAME = re.compile(r"[A-Za-z_.][A-Za-z0-9_.]*")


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

    def __init__(self, filename: str, diagnostics: list[Diagnostic],
                 broken: list[tuple[str | None, Span]] | None = None,
                 unknown: Callable[[Token], None] | None = None) -> None:
        self.filename = filename
        self.diagnostics = diagnostics
        self.broken = broken if broken is not None else []  # see ``recovery.Run.broken``
        # Reports a word that parsed as an easing but is an unknown command (``stray``).
        self.unknown = unknown
        self.convert: dict[str, Callable[[Token], Any]] = {
            "NUMBER": self.number, "NAME": self.name, "AXIS": self.axis, "FILENAME": str,
            "MODE": _lower, "EASING": _lower}

    def _span(self, tok: Token) -> Span:
        return token_span(self.filename, tok)

    def _error(self, message: str, span: Span, hint: str | None = None) -> None:
        self.diagnostics.append(Diagnostic(Severity.ERROR, message, span, hint))

    def transform(self, tree: Tree[Token]) -> list[nodes.Command]:
        """The commands of a ``start`` tree (``?command`` is inlined: its children are the
        commands' own trees; the last may be ``stop``, or None)."""
        from lark import Tree  # loaded already: a tree was parsed

        out = []
        for sub in tree.children:
            if not isinstance(sub, Tree):
                continue
            if sub.data == "stop":
                self.stop(sub.children)  # type: ignore[arg-type]
                continue
            errors = len(self.diagnostics)
            node = self.command(str(sub.data), sub.children)  # type: ignore[arg-type]
            if len(self.diagnostics) == errors:
                out.append(node)
            else:  # a command with an error is left out, as a broken one is
                self.broken.append((str(sub.data), node.span))
        return out

    def stop(self, children: list[Token | None]) -> None:
        """``quit`` or ``end``: one warning if anything but comments follows it."""
        keyword, rest = children
        if rest is not None:
            assert keyword is not None
            word = str(rest).split(None, 1)[0]
            line, col = rest.line or 1, rest.column or 1
            self.diagnostics.append(Diagnostic(
                Severity.WARNING, f"everything after '{keyword}' is ignored",
                Span(self.filename, line, col, line, col + len(word)),
                f"'{keyword.lower()}' ends the script"))

    def mesh(self, children: list[Token | None], span: Span) -> nodes.Mesh:
        """``mesh FILE``, ``mesh :FILE``, ``mesh C :FILE``, each with an optional ``CS``: the
        two alternatives of the rule, told apart by their number of children."""
        if len(children) == 5:  # MESH MESH_WORD [COLON FILENAME] [NAME]
            _, word, _, file, coords = children
        else:  # MESH COLON FILENAME [NAME]
            (_, _, file, coords), word = children, None
        assert (word or file) is not None
        material = None if word is None or file is None else self.name_of_word(word)
        path = file if file is not None else word
        assert path is not None
        return nodes.Mesh(material, str(path), self._span(path),
                          None if coords is None else self.name(coords), span)

    def finish(self, children: list[Token | None], span: Span) -> nodes.Finish:
        """``finish NAME`` and the names and numbers after it, each with its span."""
        name = children[1]
        assert name is not None
        words = tuple((self.word(t), self._span(t)) for t in children[2:] if t is not None)
        return nodes.Finish(self.name(name), words, span)

    def command(self, name: str, children: list[Token | None]) -> Any:
        """The node of one command (errors found on the way are appended to diagnostics)."""
        keyword = children[0]
        assert keyword is not None
        build = BY_NAME[name].build
        if build:
            return getattr(self, build)(children, self._span(keyword))
        node, slots, named = layout(name)
        values: dict[str, Any] = {"span": self._span(keyword)}
        if named:
            values["command"] = name
        for field, at, count, kind, default, as_tuple, span_field in slots:
            if kind == "ANY":
                values[field] = tuple(self.word(t) for t in children[at:] if t is not None)
                continue
            first = children[at]
            if first is None or self._stray(kind, first, children[at - 1]):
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

    def _stray(self, kind: str, tok: Token, before: Token | None) -> bool:
        """An easing word alone at the start of a later line than the number before it, that
        names no easing, is not the easing: it is an unknown command (a student's own
        ``heart``), reported as one; the command before it is complete without it."""
        if kind != "EASING" or before is None or self.unknown is None:
            return False
        if (tok.line or 0) <= (before.end_line or before.line or 0) or resolve_easing(tok):
            return False
        self.unknown(tok)
        return True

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

    def name_of_word(self, tok: Token) -> nodes.Name:
        """A word lexed before it was known to be a name (``mesh WORD :FILE``)."""
        if not NAME.fullmatch(tok):
            self._error(f"'{short(tok)}' is not a constants name", self._span(tok),
                        "a name is a letter, '_' or '.', then letters, digits, '_' and '.'")
        return self.name(tok)

    def axis(self, tok: Token) -> nodes.Name:
        axis = self.name(tok)
        if axis.text.lower() not in ("x", "y", "z"):
            self._error(f"rotate axis must be x, y or z, got '{axis.text}'", axis.span,
                        "usage: " + SIGNATURES["rotate"].usage)
        return nodes.Name(axis.text.lower(), axis.span)

    def word(self, tok: Token) -> str | float:
        """An argument of ``texture`` or ``finish``: a number or a name's text."""
        return self.number(tok) if tok.type == "NUMBER" else self.name(tok).text


def _lower(tok: Token) -> str:
    return str(tok).lower()
