"""The slow twin of the parser, for tests: MDL as a Lark LALR grammar (``mdl.lark``, the
lexical part, and one rule per command made from the command table), its trees turned into
the syntax tree's nodes.

It says what a script that parses means, as plainly as it can: which token is a number, a
name, a keyword, where a command ends (a keyword ends it where a keyword may stand: Lark's
contextual lexer), what each node's fields are. It says nothing about broken scripts (Lark
raises; the parser's recovery is tested by ``cases/*.mdl``). ``tests/compiler/test_parser.py``
compares it with ``moviola.compiler.parser``.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from pathlib import Path
from typing import Any

from lark import Lark, Token, Tree

from moviola.compiler import nodes
from moviola.compiler.commands import (
    BY_NAME,
    COMMANDS,
    RESERVED,
    SHADING_MODES,
    SIGNATURES,
    STOP_WORDS,
    TABLE,
    args_of,
)
from moviola.compiler.knobs import resolve_easing
from moviola.diagnostics import Diagnostic, Severity, Span, closest, short
from moviola.source_map import Pos, pos

# The rules of the commands whose arguments the table's syntax cannot say (their own reader).
RULES = {"mesh": "MESH MESH_WORD [COLON FILENAME] [NAME] | MESH COLON FILENAME [NAME]"}
_WORD_END = "(?![A-Za-z0-9_.])"
_TERMINAL = {"NUMBER": "NUMBER", "NAME": "NAME", "FILENAME": "FILENAME", "AXIS": "NAME",
             "MODE": "SHADING_MODE", "EASING": "EASING"}


def _body(kind: str, count: int, optional: bool) -> str:
    if kind == "ANY":
        return "(NAME | NUMBER)*"
    tokens = " ".join([_TERMINAL[kind]] * count)
    return f"[{tokens}]" if optional else tokens


def grammar_text() -> str:
    """``mdl.lark`` and the rules made from the command table: one rule a command, its
    keyword (ASCII, any case, ending at a word boundary: ``spheres`` is a name), the shading
    modes, the easing (any word; a direction may follow as a second word on the line), and
    the word after ``mesh`` (any run of non-blank characters but ``:``, no keyword)."""
    lines = ["?command: " + " | ".join(COMMANDS)]
    for cmd in TABLE:
        body = " ".join(_body(a.kind, a.count, a.optional) for a in args_of(cmd.syntax))
        lines.append(f"{cmd.name}: " + RULES.get(cmd.name, f"{cmd.name.upper()} {body}".rstrip()))
        lines.append(f"{cmd.name.upper()}.2: /(?ai:{cmd.name}){_WORD_END}/")
    keywords = "|".join((*COMMANDS, *STOP_WORDS))
    lines.append(f"MESH_WORD.-2: /(?!(?ai:{keywords}){_WORD_END})[^\\s:]+/")
    modes = "|".join(sorted(SHADING_MODES, key=len, reverse=True))
    lines.append(f"SHADING_MODE.2: /(?ai:{modes}){_WORD_END}/")
    lines.append("EASING.-1: /(?ai:[A-Za-z_][A-Za-z0-9_-]*"
                 f"([ \\t]+(in_out|in-out|inout|in|out){_WORD_END})?)/")
    lexical = (Path(__file__).parent / "mdl.lark").read_text("utf-8")
    return lexical + "\n" + "\n".join(lines) + "\n"


@functools.cache
def lark_parser() -> Lark:
    return Lark(grammar_text(), parser="lalr", lexer="contextual", maybe_placeholders=True)


def parse(text: str, filename: str = "f.mdl") -> tuple[list[Any], list[Diagnostic]] | None:
    """The nodes of ``text`` and what its tokens say (reserved names, numbers out of range,
    a stray word after a vary), or None when Lark finds a syntax error."""
    from lark.exceptions import UnexpectedInput

    try:
        tree = lark_parser().parse(text.removeprefix("\ufeff"))
    except UnexpectedInput:
        return None
    builder = _Builder(filename)
    out = builder.commands(tree)
    return out, sorted(builder.diagnostics + builder.strays, key=lambda d: d.position)


def _span(filename: str, tok: Token) -> Span:
    return Span(filename, tok.line or 1, tok.column or 1, tok.end_line, tok.end_column)


def _at(tok: Token) -> Pos:
    assert tok.start_pos is not None and tok.end_pos is not None
    return pos(tok.start_pos, tok.end_pos)


class _Builder:
    def __init__(self, filename: str) -> None:
        self.filename = filename
        self.diagnostics: list[Diagnostic] = []
        self.strays: list[Diagnostic] = []  # unknown commands: they leave the vary whole

    def _error(self, message: str, span: Span, hint: str | None = None) -> None:
        self.diagnostics.append(Diagnostic(Severity.ERROR, message, span, hint))

    def commands(self, tree: Tree[Token]) -> list[Any]:
        out = []
        for sub in tree.children:
            if not isinstance(sub, Tree):
                continue
            if sub.data == "stop":
                keyword, rest = sub.children
                if rest is not None:
                    assert isinstance(keyword, Token) and isinstance(rest, Token)
                    word = str(rest).split(None, 1)[0]
                    self.diagnostics.append(Diagnostic(
                        Severity.WARNING, f"everything after '{keyword}' is ignored",
                        Span(self.filename, rest.line or 1, rest.column or 1, rest.line,
                             (rest.column or 1) + len(word)),
                        f"'{keyword.lower()}' ends the script"))
                continue
            before = len(self.diagnostics)
            node = self.command(str(sub.data), sub.children)  # type: ignore[arg-type]
            if not any(d.is_error for d in self.diagnostics[before:]):
                out.append(node)
        return out

    def command(self, name: str, children: list[Token | None]) -> Any:
        keyword = children[0]
        assert keyword is not None
        span = _at(keyword)
        if name == "mesh":
            return self.mesh(children, span)
        entry = BY_NAME[name]
        fields = {f.name for f in dataclasses.fields(entry.node)}
        values: dict[str, Any] = {"span": span}
        if "command" in fields:
            values["command"] = name
        at = 1
        for arg in args_of(entry.syntax):
            if arg.kind == "ANY":
                values[arg.field] = tuple((self.number(t) if t.type == "NUMBER"
                                           else self.name(t).text, _at(t))
                                          for t in children[at:] if t is not None)
                break
            got = children[at:at + arg.count]
            first = got[0]
            if first is None or self.stray(arg.kind, first, children[at - 1]):
                values[arg.field] = arg.default
            elif arg.as_tuple:
                values[arg.field] = tuple(self.convert(arg.kind, t) for t in got if t is not None)
            else:
                values[arg.field] = self.convert(arg.kind, first)
                if arg.field + "_span" in fields:
                    values[arg.field + "_span"] = _at(first)
            at += arg.count
        return entry.node(**values)

    def stray(self, kind: str, tok: Token, before: Token | None) -> bool:
        """An easing word alone at the start of a later line than the token before it, that
        names no easing, is not the easing but an unknown command (a student's own
        ``heart``); the vary before it is whole without it."""
        if kind != "EASING" or before is None:
            return False
        if (tok.line or 0) <= (before.end_line or before.line or 0) or resolve_easing(tok):
            return False
        near = closest(str(tok), COMMANDS)
        self.strays.append(Diagnostic(Severity.ERROR, f"unknown command '{short(str(tok))}'",
                                      _span(self.filename, tok),
                                      f"did you mean '{near}'?" if near else None))
        return True

    def convert(self, kind: str, tok: Token) -> Any:
        if kind == "NUMBER":
            return self.number(tok)
        if kind == "NAME":
            return self.name(tok)
        if kind == "AXIS":
            axis = self.name(tok)
            if axis.text.lower() not in ("x", "y", "z"):
                self._error(f"rotate axis must be x, y or z, got '{axis.text}'",
                            _span(self.filename, tok),
                            "usage: " + SIGNATURES["rotate"].usage)
            return nodes.Name(axis.text.lower(), axis.span)
        return str(tok) if kind == "FILENAME" else str(tok).lower()  # MODE, EASING

    def number(self, tok: Token) -> float:
        value = float(tok)
        if not math.isfinite(value):
            self._error(f"number out of range: '{short(tok)}'", _span(self.filename, tok),
                        "numbers must be finite (at most about 1.8e308)")
            return 0.0
        return value

    def name(self, tok: Token) -> nodes.Name:
        span = _span(self.filename, tok)
        if tok.lower() in RESERVED:
            what = "a shading mode" if tok.lower() in SHADING_MODES else "a command name"
            self._error(f"'{tok}' is {what} and cannot be used as a name", span)
        return nodes.Name(str(tok), _at(tok))

    def mesh(self, children: list[Token | None], span: Pos) -> nodes.Mesh:
        if len(children) == 5:  # MESH MESH_WORD [COLON FILENAME] [NAME]
            _, word, _, file, coords = children
        else:  # MESH COLON FILENAME [NAME]
            (_, _, file, coords), word = children, None
        material = None
        if word is not None and file is not None:
            from moviola.compiler.scanner import NAME

            if not NAME.fullmatch(word):
                self._error(f"'{short(word)}' is not a constants name",
                            _span(self.filename, word),
                            "a name is a letter, '_' or '.', then letters, digits, '_' and '.'")
            material = self.name(word)
        path = file if file is not None else word
        assert path is not None
        return nodes.Mesh(material, str(path), _at(path),
                          None if coords is None else self.name(coords), span)
