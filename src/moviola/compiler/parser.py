"""The MDL parser: source text → ``Script`` (AST) or every syntax error at once.

Input: the text of a script and its file name (for spans).
Knows: the grammar (``mdl.lark``, the single source of the syntax), a signature table per command
for friendly messages, and how to resynchronise after an error: skip to the next command keyword.
Output: ``Script``; or ``CompileError`` holding every syntax error of the file. ``tokenize`` gives
the token stream for ``moviola tokens``.

How errors are recovered: Lark parses from a position until it meets an error. The commands before
the broken one are complete, so their tokens are fed to a fresh parser to get their tree; the
broken command is explained from its tokens; parsing resumes at the next command keyword.
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Iterator
from dataclasses import dataclass
from importlib import resources
from typing import Any

from lark import Lark, Token, Transformer, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.utils import TextSlice

from moviola.compiler import nodes
from moviola.diagnostics import CompileError, Diagnostic, Severity, Span, closest

MAX_ERRORS = 50

COMMANDS: tuple[str, ...] = (
    "push", "pop", "move", "scale", "rotate", "save_coord_system",
    "sphere", "torus", "box", "line", "mesh", "circle", "hermite", "bezier", "qbezier",
    "cylinder", "cone", "pyramid", "light", "ambient", "constants", "shading",
    "frames", "basename", "vary", "set", "setknobs", "save_knobs", "tween",
    "save", "display", "screen", "camera", "focal", "generate_rayfiles", "web", "texture",
)
COMMAND_TYPES = frozenset(c.upper() for c in COMMANDS)
SHADING_MODES = ("wireframe", "flat", "gouraud", "goroud", "phong", "raytrace")
EASINGS = ("linear", "ease_in", "ease_out", "ease_in_out")
RESERVED = frozenset(COMMANDS) | frozenset(SHADING_MODES)


@dataclass(frozen=True)
class Signature:
    """What a command takes: allowed counts of numbers, their names, and a usage line."""

    counts: tuple[int, ...]
    numbers: str
    usage: str
    needs: str = ""  # the non-number part, for "X expects ..." when the numbers are right


_SHAPE = "[constants] {} [coord_system]"
SIGNATURES: dict[str, Signature] = {
    "push": Signature((0,), "", "push"),
    "pop": Signature((0,), "", "pop"),
    "move": Signature((3,), "x y z", "move x y z [knob]"),
    "scale": Signature((3,), "x y z", "scale x y z [knob]"),
    "rotate": Signature((1,), "degrees", "rotate x|y|z degrees [knob]", "an axis (x, y or z)"),
    "save_coord_system": Signature((0,), "", "save_coord_system name", "a name"),
    "sphere": Signature((4,), "x y z r", "sphere " + _SHAPE.format("x y z r")),
    "torus": Signature((5,), "x y z r0 r1", "torus " + _SHAPE.format("x y z r0 r1")),
    "box": Signature((6,), "x y z w h d", "box " + _SHAPE.format("x y z w h d")),
    "cylinder": Signature((5,), "x y z r h", "cylinder " + _SHAPE.format("x y z r h")),
    "cone": Signature((5,), "x y z r h", "cone " + _SHAPE.format("x y z r h")),
    "pyramid": Signature((5,), "x y z s h", "pyramid " + _SHAPE.format("x y z s h")),
    "line": Signature((6,), "x0 y0 z0 x1 y1 z1",
                      "line [constants] x0 y0 z0 [coord_system] x1 y1 z1 [coord_system]"),
    "mesh": Signature((0,), "", "mesh [constants] :file [coord_system]",
                      "':' and a file name"),
    "circle": Signature((4,), "x y z r", "circle x y z r"),
    "hermite": Signature((8,), "x0 y0 x1 y1 rx0 ry0 rx1 ry1",
                         "hermite x0 y0 x1 y1 rx0 ry0 rx1 ry1"),
    "bezier": Signature((8,), "x0 y0 x1 y1 x2 y2 x3 y3", "bezier x0 y0 x1 y1 x2 y2 x3 y3"),
    "qbezier": Signature((6,), "x0 y0 x1 y1 x2 y2", "qbezier x0 y0 x1 y1 x2 y2"),
    "light": Signature((6,), "x y z r g b",
                       "light [name] x y z r g b (or, unnamed, light r g b x y z)"),
    "ambient": Signature((3,), "r g b", "ambient r g b"),
    "constants": Signature((9, 12), "kar kdr ksr kag kdg ksg kab kdb ksb [r g b]",
                           "constants name kar kdr ksr kag kdg ksg kab kdb ksb [r g b]",
                           "a name"),
    "shading": Signature((0,), "", "shading wireframe|flat|gouraud|phong|raytrace",
                         "a shading mode (wireframe, flat, gouraud, phong or raytrace)"),
    "frames": Signature((1,), "count", "frames count"),
    "basename": Signature((0,), "", "basename name", "a name"),
    "vary": Signature((4,), "f0 f1 v0 v1",
                      "vary knob f0 f1 v0 v1 [linear|ease_in|ease_out|ease_in_out]",
                      "a knob name"),
    "set": Signature((1,), "value", "set knob value", "a knob name"),
    "setknobs": Signature((1,), "value", "setknobs value"),
    "save_knobs": Signature((0,), "", "save_knobs list", "a knob list name"),
    "tween": Signature((2,), "f0 f1", "tween f0 f1 list0 list1", "two knob list names"),
    "save": Signature((0,), "", "save file", "a file name"),
    "display": Signature((0,), "", "display"),
    "screen": Signature((2,), "width height", "screen width height"),
    "camera": Signature((6,), "ex ey ez ax ay az", "camera ex ey ez ax ay az"),
    "focal": Signature((1,), "length", "focal length"),
    "generate_rayfiles": Signature((0,), "", "generate_rayfiles"),
    "web": Signature((0,), "", "web"),
    "texture": Signature((), "", "texture [names and numbers]"),
}


@dataclass(frozen=True)
class TokenInfo:
    """One token for ``moviola tokens``: Lark's terminal name, the text, where it is."""

    type: str
    text: str
    span: Span


@functools.lru_cache(maxsize=1)
def _lark() -> Lark:
    """The parser, built once per process (construction is tens of milliseconds)."""
    grammar = resources.files("moviola.compiler").joinpath("mdl.lark").read_text("utf-8")
    return Lark(grammar, parser="lalr", lexer="contextual", maybe_placeholders=True)


# A crude scanner used only while skipping a broken command: it needs to find the next command
# keyword and to count the numbers on the way, never to parse. Keep its patterns in step with
# the terminals of mdl.lark.
_SCAN = re.compile(
    r"(?P<ws>\s+)|(?P<comment>(?://|\#)[^\n]*)"
    r"|(?P<NUMBER>[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?(?![A-Za-z0-9_.]))"
    r"|(?P<NAME>[A-Za-z_.][A-Za-z0-9_.]*)|(?P<OTHER>\S+?(?=[\s]|$))|(?P<CHAR>\S)"
)


def _scan(text: str, pos: int, line: int,
          line_start: int) -> Iterator[tuple[str, str, int, int, int]]:
    """Yield (type, text, char_pos, line, col) from ``pos`` on; keywords typed as in the grammar."""
    for m in _SCAN.finditer(text, pos):
        kind = m.lastgroup or "CHAR"
        value = m.group()
        if kind in ("ws", "comment"):
            newlines = value.count("\n")
            if newlines:
                line += newlines
                line_start = m.start() + value.rindex("\n") + 1
            continue
        if kind == "NAME" and value.lower() in COMMANDS:
            kind = value.upper()
        yield kind, value, m.start(), line, m.start() - line_start + 1


class _Builder(Transformer[Token, list[nodes.Command]]):
    """Lark tree → nodes; checks what the grammar cannot (finite numbers, axes, reserved names)."""

    def __init__(self, filename: str, diagnostics: list[Diagnostic]) -> None:
        # Terminals are converted by ``_args`` inside each rule: cheaper than Lark's per-token
        # callback dispatch, which dominated the time of big scripts.
        super().__init__(visit_tokens=False)
        self.filename = filename
        self.diagnostics = diagnostics

    def _span(self, tok: Token) -> Span:
        return _token_span(self.filename, tok)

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
            self._error(f"number out of range: '{_short(tok)}'", self._span(tok),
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


def _token_span(filename: str, tok: Token) -> Span:
    return Span(filename, tok.line or 1, tok.column or 1, tok.end_line, tok.end_column)


def _short(text: str, limit: int = 40) -> str:
    """Text for a message: long runs are cut, control characters escaped."""
    cut = text if len(text) <= limit else text[:limit] + "…"
    return cut.encode("unicode_escape").decode("ascii") if not cut.isprintable() else cut


# --- parsing with recovery ---------------------------------------------------------------------


@dataclass
class _Run:
    """The working state of one parse (one per call; nothing here outlives it)."""

    text: str
    filename: str
    diagnostics: list[Diagnostic]
    trees: list[Tree[Token]]
    tokens: list[TokenInfo]
    want_tokens: bool = False  # only ``tokenize`` needs them; parse skips the bookkeeping
    errors: int = 0

    def error(self, message: str, span: Span, hint: str | None = None) -> None:
        self.errors += 1
        self.diagnostics.append(Diagnostic(Severity.ERROR, message, span, hint))

    def span_at(self, line: int, col: int, length: int = 1) -> Span:
        return Span(self.filename, line, col, line, col + max(length, 1))

    def keep(self, tok: Token) -> None:
        if self.want_tokens:
            self.tokens.append(TokenInfo(tok.type, str(tok), _token_span(self.filename, tok)))


def _parse_from(text: str, pos: int) -> tuple[list[Token], Tree[Token] | None,
                                               UnexpectedInput | None]:
    """Parse from ``pos`` to the end or to the first error; the tokens seen on the way."""
    interactive = _lark().parse_interactive(TextSlice(text, pos, len(text)))
    tokens: list[Token] = []
    try:
        for tok in interactive.iter_parse():
            tokens.append(tok)
        return tokens, interactive.feed_eof(tokens[-1] if tokens else None), None
    except (UnexpectedToken, UnexpectedCharacters) as err:
        return tokens, None, err


def _tree_of(tokens: list[Token]) -> Tree[Token] | None:
    """The tree of complete commands, from tokens already lexed (no text is read again)."""
    if not tokens:
        return None
    interactive = _lark().parse_interactive("")
    for tok in tokens:
        interactive.feed_token(tok)
    result: Tree[Token] = interactive.feed_eof(tokens[-1])
    return result


def _run(text: str, filename: str, want_tokens: bool = False) -> _Run:
    run = _Run(text, filename, [], [], [], want_tokens)
    if not want_tokens:
        try:  # the fast path: a script without syntax errors is parsed in one go
            run.trees.append(_lark().parse(text))
            return run
        except (UnexpectedToken, UnexpectedCharacters):
            pass
    pos = 0
    while True:
        tokens, tree, err = _parse_from(text, pos)
        if err is None:
            for tok in tokens:
                run.keep(tok)
            if tree is not None:
                run.trees.append(tree)
            return run
        resume = _recover(run, tokens, err)
        if run.errors >= MAX_ERRORS:
            run.diagnostics.append(Diagnostic(
                Severity.NOTE, f"stopped after {run.errors} errors; fix these and run again"))
            return run
        if resume >= len(text):
            return run
        pos = max(resume, pos + 1)


def _describe(kind: str, value: str) -> str:
    if kind == "NUMBER":
        return f"number '{_short(value)}'"
    if kind == "NAME":
        return f"name '{_short(value)}'"
    if kind == "$END":
        return "end of file"
    return f"'{_short(value)}'"


def _skip(run: _Run, start: int) -> tuple[list[tuple[str, str, Span]], int]:
    """From ``start`` to the next command keyword: (the tokens skipped, where to resume)."""
    text = run.text
    line = text.count("\n", 0, start) + 1
    line_start = text.rfind("\n", 0, start) + 1
    skipped: list[tuple[str, str, Span]] = []
    for kind, value, at, ln, col in _scan(text, start, line, line_start):
        if kind in COMMAND_TYPES:
            return skipped, at
        span = run.span_at(ln, col, len(value))
        skipped.append((kind, value, span))
        if run.want_tokens:
            run.tokens.append(TokenInfo("UNKNOWN" if kind in ("OTHER", "CHAR") else kind,
                                        value, span))
    return skipped, len(text)


def _recover(run: _Run, tokens: list[Token], err: UnexpectedInput) -> int:
    """Report the error ``err`` met after ``tokens``; keep complete commands; where to resume."""
    bad: Token | None = err.token if isinstance(err, UnexpectedToken) else None
    if bad is not None and tokens and tokens[-1] is bad:
        tokens.pop()
    # Ask the parse table, not the exception: a command may end here iff the end of file may.
    state = err.state
    at_end_ok = state is not None and "$END" in state.parse_conf.parse_table.states[state.position]
    cmd_idx = next((i for i in range(len(tokens) - 1, -1, -1)
                    if tokens[i].type in COMMAND_TYPES), None)
    at_boundary = at_end_ok or cmd_idx is None
    if at_boundary and not (bad is not None and bad.type == "NUMBER" and cmd_idx is not None):
        complete, broken = tokens, []
    else:
        assert cmd_idx is not None
        complete, broken = tokens[:cmd_idx], tokens[cmd_idx:]
    for tok in tokens:
        run.keep(tok)
    tree = _tree_of(complete)
    if tree is not None:
        run.trees.append(tree)

    if bad is None:  # a character no terminal starts with
        assert isinstance(err, UnexpectedCharacters)
        at = err.pos_in_stream or 0
        char = run.text[at:at + 1]
        span = run.span_at(err.line, err.column)
        if run.want_tokens:
            run.tokens.append(TokenInfo("ERROR", char, span))
        where = f" in {broken[0].lower()}" if broken else ""
        run.error(f"unexpected character '{_short(char)}'{where}", span)
        return _skip(run, at + 1)[1]
    if bad.type in COMMAND_TYPES:
        rest: list[tuple[str, str, Span]] = []
        resume = bad.start_pos or 0
    elif bad.type == "$END":
        rest, resume = [], len(run.text)
    else:
        run.keep(bad)
        bad_span = _token_span(run.filename, bad)
        rest, resume = _skip(run, bad.end_pos or 0)
        rest.insert(0, (bad.type, str(bad), bad_span))
    if broken:
        _explain_command(run, broken, bad, rest)
    else:
        _explain_stray(run, tokens, bad)
    return resume


def _explain_stray(run: _Run, before: list[Token], bad: Token) -> None:
    """An error where a command should start."""
    span = _token_span(run.filename, bad)
    value = str(bad)
    if bad.type == "NAME" and len(before) >= 6 and before[-6].type == "VARY":
        hint = closest(value, EASINGS)
        run.error(f"unknown easing '{_short(value)}'", span,
                  f"did you mean '{hint}'?" if hint else "easings: " + ", ".join(EASINGS))
    elif bad.type in ("NAME", "SHADING_MODE", "EASING"):
        near = closest(value, COMMANDS)
        hint_text = f"did you mean '{near}'?" if near else None
        if bad.type == "SHADING_MODE":
            hint_text = f"did you mean 'shading {value.lower()}'?"
        run.error(f"unknown command '{_short(value)}'", span, hint_text)
    elif bad.type == "NUMBER":
        run.error(f"expected a command, got number '{_short(value)}'", span)
    else:
        run.error(f"unexpected {_describe(bad.type, value)}", span)


def _explain_command(run: _Run, broken: list[Token], bad: Token,
                     rest: list[tuple[str, str, Span]]) -> None:
    """An error inside the command whose tokens are ``broken`` (keyword first)."""
    keyword = broken[0]
    cmd = keyword.lower()
    sig = SIGNATURES[cmd]
    kw_span = _token_span(run.filename, keyword)
    usage = f"{cmd} takes {sig.usage[len(cmd):].strip() or 'nothing'}"
    args = [t.type for t in broken[1:]] + [kind for kind, _, _ in rest]
    junk = next(((v, s) for k, v, s in rest if k in ("FILENAME", "OTHER", "CHAR", "COLON")
                 and not (k == "COLON" and cmd == "mesh")), None)
    count = args.count("NUMBER")
    if junk is not None and cmd != "texture":
        run.error(f"unexpected '{_short(junk[0])}' in {cmd}", junk[1], usage)
    elif sig.counts and count not in sig.counts:
        run.error(_count_message(cmd, sig, count), kw_span, usage)
    elif cmd == "shading" and bad.type != "$END" and bad.type not in COMMAND_TYPES:
        hint = closest(str(bad), SHADING_MODES)
        run.error(f"unknown shading mode '{_short(str(bad))}'", _token_span(run.filename, bad),
                  f"did you mean '{hint}'?" if hint else usage)
    elif bad.type == "$END" or bad.type in COMMAND_TYPES or (sig.needs and len(broken) == 1):
        got = "" if bad.type == "$END" or bad.type in COMMAND_TYPES else \
            f", got {_describe(bad.type, str(bad))}"
        run.error(f"{cmd} expects {sig.needs or sig.usage}{got}", kw_span, usage)
    else:
        run.error(f"unexpected {_describe(bad.type, str(bad))} in {cmd}",
                  _token_span(run.filename, bad), usage)


def _count_message(cmd: str, sig: Signature, count: int) -> str:
    if sig.counts == (0,):
        return f"{cmd} takes no numbers, got {count}"
    allowed = " or ".join(str(n) for n in sig.counts)
    plural = "s" if sig.counts[-1] != 1 else ""
    return f"{cmd} expects {allowed} number{plural} ({sig.numbers}), got {count}"


# --- public -------------------------------------------------------------------------------


def parse(text: str, filename: str = "<string>") -> nodes.Script:
    """Source text → Script. Raises CompileError with every syntax error of the file."""
    run = _run(text, filename)
    builder = _Builder(filename, run.diagnostics)
    commands: list[nodes.Command] = []
    for tree in run.trees:
        commands.extend(builder.transform(tree))
    if any(d.is_error for d in run.diagnostics):
        errors = sorted(run.diagnostics, key=_order)
        raise CompileError(errors, {filename: text})
    return nodes.Script(filename, tuple(commands))


def tokenize(text: str, filename: str = "<string>") -> list[TokenInfo]:
    """Every token of ``text`` in order, lexed as the parser lexes it (even around errors)."""
    tokens = _run(text, filename, want_tokens=True).tokens
    return sorted(tokens, key=lambda t: (t.span.line, t.span.col))


def format_tokens(tokens: list[TokenInfo]) -> str:
    """One token a line: ``line:col  TYPE  'text'`` (for teaching what a lexer does)."""
    return "\n".join(f"{t.span.line}:{t.span.col}  {t.type}  {_short(t.text, 60)!r}"
                     for t in tokens)


def _order(d: Diagnostic) -> tuple[int, int]:
    return (d.span.line, d.span.col) if d.span else (1 << 30, 0)
