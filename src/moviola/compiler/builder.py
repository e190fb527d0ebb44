"""The AST builder: Lark's parse tree → ``nodes`` (frozen dataclasses with spans).

Input: a parse tree of complete commands (from ``parser``) and the file name.
Knows: which node each grammar rule makes, and what the grammar cannot check: finite numbers,
rotation axes, names that are reserved words.
Output: a list of ``nodes.Command``; errors appended to the caller's diagnostics list.
"""

from __future__ import annotations

import math
from typing import Any

from lark import Token, Transformer

from moviola.compiler import nodes
from moviola.compiler.signatures import RESERVED, SHADING_MODES, SIGNATURES
from moviola.diagnostics import Diagnostic, Severity, Span


def token_span(filename: str, tok: Token) -> Span:
    return Span(filename, tok.line or 1, tok.column or 1, tok.end_line, tok.end_column)


def short(text: str, limit: int = 40) -> str:
    """Text for a message: long runs are cut, control characters escaped."""
    cut = text if len(text) <= limit else text[:limit] + "…"
    return cut.encode("unicode_escape").decode("ascii") if not cut.isprintable() else cut


class Builder(Transformer[Token, list[nodes.Command]]):
    """Lark tree → nodes; checks what the grammar cannot (finite numbers, axes, reserved names)."""

    def __init__(self, filename: str, diagnostics: list[Diagnostic]) -> None:
        # Terminals are converted by ``_args`` inside each rule: cheaper than Lark's per-token
        # callback dispatch, which dominated the time of big scripts.
        super().__init__(visit_tokens=False)
        self.filename = filename
        self.diagnostics = diagnostics

    def _span(self, tok: Token) -> Span:
        return token_span(self.filename, tok)

    def _error(self, message: str, span: Span, hint: str | None = None) -> None:
        self.diagnostics.append(Diagnostic(Severity.ERROR, message, span, hint))

    def _args(self, children: list[Token | None]) -> list[Any]:
        """Children of a rule: NUMBER → float, NAME → Name, keywords and the rest as Tokens."""
        out: list[Any] = []
        for tok in children:
            if tok is None:
                out.append(None)
            elif tok.type == "NUMBER":
                out.append(self.number(tok))
            elif tok.type == "NAME":
                out.append(self.name(tok))
            else:
                out.append(tok)
        return out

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

    def start(self, c: list[nodes.Command]) -> list[nodes.Command]:
        return c

    # -- commands; every rule's first child is its keyword token ---------------------------
    def push(self, c: list) -> nodes.Push:
        c = self._args(c)
        return nodes.Push(self._span(c[0]))

    def pop(self, c: list) -> nodes.Pop:
        c = self._args(c)
        return nodes.Pop(self._span(c[0]))

    def move(self, c: list) -> nodes.Move:
        c = self._args(c)
        return nodes.Move((c[1], c[2], c[3]), c[4], self._span(c[0]))

    def scale(self, c: list) -> nodes.Scale:
        c = self._args(c)
        return nodes.Scale((c[1], c[2], c[3]), c[4], self._span(c[0]))

    def rotate(self, c: list) -> nodes.Rotate:
        c = self._args(c)
        axis: nodes.Name = c[1]
        if axis.text.lower() not in ("x", "y", "z"):
            self._error(f"rotate axis must be x, y or z, got '{axis.text}'", axis.span,
                        "usage: " + SIGNATURES["rotate"].usage)
        return nodes.Rotate(nodes.Name(axis.text.lower(), axis.span), c[2], c[3],
                            self._span(c[0]))

    def save_coord_system(self, c: list) -> nodes.SaveCoordSystem:
        c = self._args(c)
        return nodes.SaveCoordSystem(c[1], self._span(c[0]))

    def sphere(self, c: list) -> nodes.Sphere:
        c = self._args(c)
        return nodes.Sphere(c[1], (c[2], c[3], c[4]), c[5], c[6], self._span(c[0]))

    def torus(self, c: list) -> nodes.Torus:
        c = self._args(c)
        return nodes.Torus(c[1], (c[2], c[3], c[4]), c[5], c[6], c[7], self._span(c[0]))

    def box(self, c: list) -> nodes.Box:
        c = self._args(c)
        return nodes.Box(c[1], (c[2], c[3], c[4]), (c[5], c[6], c[7]), c[8], self._span(c[0]))

    def cylinder(self, c: list) -> nodes.Cylinder:
        c = self._args(c)
        return nodes.Cylinder(c[1], (c[2], c[3], c[4]), c[5], c[6], c[7], self._span(c[0]))

    def cone(self, c: list) -> nodes.Cone:
        c = self._args(c)
        return nodes.Cone(c[1], (c[2], c[3], c[4]), c[5], c[6], c[7], self._span(c[0]))

    def pyramid(self, c: list) -> nodes.Pyramid:
        c = self._args(c)
        return nodes.Pyramid(c[1], (c[2], c[3], c[4]), c[5], c[6], c[7], self._span(c[0]))

    def line(self, c: list) -> nodes.Line:
        c = self._args(c)
        return nodes.Line(c[1], (c[2], c[3], c[4]), c[5], (c[6], c[7], c[8]), c[9],
                          self._span(c[0]))

    def mesh(self, c: list) -> nodes.Mesh:
        c = self._args(c)
        path: Token = c[3]
        return nodes.Mesh(c[1], str(path), self._span(path), c[4], self._span(c[0]))

    def circle(self, c: list) -> nodes.Circle:
        c = self._args(c)
        return nodes.Circle((c[1], c[2], c[3]), c[4], self._span(c[0]))

    def hermite(self, c: list) -> nodes.Hermite:
        c = self._args(c)
        return nodes.Hermite(tuple(c[1:]), self._span(c[0]))

    def bezier(self, c: list) -> nodes.Bezier:
        c = self._args(c)
        return nodes.Bezier(tuple(c[1:]), self._span(c[0]))

    def qbezier(self, c: list) -> nodes.QBezier:
        c = self._args(c)
        return nodes.QBezier(tuple(c[1:]), self._span(c[0]))

    def light(self, c: list) -> nodes.Light:
        c = self._args(c)
        return nodes.Light(c[1], tuple(c[2:8]), self._span(c[0]))

    def ambient(self, c: list) -> nodes.Ambient:
        c = self._args(c)
        return nodes.Ambient((c[1], c[2], c[3]), self._span(c[0]))

    def constants(self, c: list) -> nodes.Constants:
        c = self._args(c)
        extra = None if c[11] is None else (c[11], c[12], c[13])
        return nodes.Constants(c[1], tuple(c[2:11]), extra, self._span(c[0]))

    def shading(self, c: list) -> nodes.Shading:
        c = self._args(c)
        return nodes.Shading(str(c[1]).lower(), self._span(c[0]))

    def frames(self, c: list) -> nodes.Frames:
        c = self._args(c)
        return nodes.Frames(c[1], self._span(c[0]))

    def basename(self, c: list) -> nodes.Basename:
        c = self._args(c)
        return nodes.Basename(str(c[1]), self._span(c[0]))

    def vary(self, c: list) -> nodes.Vary:
        c = self._args(c)
        easing = "linear" if c[6] is None else str(c[6]).lower()
        return nodes.Vary(c[1], c[2], c[3], c[4], c[5], easing, self._span(c[0]))

    def set(self, c: list) -> nodes.SetKnob:
        c = self._args(c)
        return nodes.SetKnob(c[1], c[2], self._span(c[0]))

    def setknobs(self, c: list) -> nodes.SetKnobs:
        c = self._args(c)
        return nodes.SetKnobs(c[1], self._span(c[0]))

    def save_knobs(self, c: list) -> nodes.SaveKnobs:
        c = self._args(c)
        return nodes.SaveKnobs(c[1], self._span(c[0]))

    def tween(self, c: list) -> nodes.Tween:
        c = self._args(c)
        return nodes.Tween(c[1], c[2], c[3], c[4], self._span(c[0]))

    def save(self, c: list) -> nodes.Save:
        c = self._args(c)
        return nodes.Save(str(c[1]), self._span(c[0]))

    def display(self, c: list) -> nodes.Display:
        c = self._args(c)
        return nodes.Display(self._span(c[0]))

    def screen(self, c: list) -> nodes.Screen:
        c = self._args(c)
        return nodes.Screen(c[1], c[2], self._span(c[0]))

    def camera(self, c: list) -> nodes.Camera:
        c = self._args(c)
        return nodes.Camera((c[1], c[2], c[3]), (c[4], c[5], c[6]), self._span(c[0]))

    def focal(self, c: list) -> nodes.Focal:
        c = self._args(c)
        return nodes.Focal(c[1], self._span(c[0]))

    def _no_effect(self, c: list) -> nodes.NoEffect:
        c = self._args(c)
        args = tuple(a.text if isinstance(a, nodes.Name) else a for a in c[1:])
        return nodes.NoEffect(str(c[0]).lower(), args, self._span(c[0]))

    generate_rayfiles = web = texture = _no_effect

    def ident(self, c: list) -> nodes.Ident:
        return nodes.Ident(self._span(c[0]))

    def apply(self, c: list) -> nodes.Apply:
        return nodes.Apply(self._span(c[0]))

    def clear(self, c: list) -> nodes.Clear:
        return nodes.Clear(self._span(c[0]))
