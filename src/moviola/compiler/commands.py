"""The MDL command table: every command declared once.

Input: nothing (plain data).
Knows: for each command its keyword, its arguments (``syntax``, below), the node it becomes,
the analyzer method that gives it meaning, its usage line for messages, a one-line doc, and
the commands whose absence changes what the analyzer says about it (``after``).
Output: ``TABLE`` and what is derived from it — ``COMMANDS`` (the keywords, in order),
``SIGNATURES`` (counts of numbers and usage lines for the parser's messages), ``RESERVED``,
``SHADING_MODES`` (as scripts may write them) and ``args_of()`` (the arguments, which the
parser reads in order into the node's fields).

``syntax`` is a space-separated list of the arguments after the keyword:

- ``field:KIND`` — one token into the node's ``field``. KIND is a token of the scanner:
  ``NUMBER`` (a float), ``NAME`` (a ``nodes.Name``), ``FILENAME`` (the text; a node field
  ``<field>_span`` gets its position), ``AXIS`` (a NAME that must be x, y or z), ``MODE`` (a
  shading mode, lower-cased), ``EASING`` (a word as lower-cased text, for the analyzer to
  resolve); ``ANY`` takes every NAME and NUMBER to the next command, each with its position.
- ``field:NUMBER*3`` — three tokens into one tuple.
- a trailing ``?`` makes the argument optional (None when absent); ``?=text`` gives a default.

A command that ``syntax`` cannot say (``mesh``: a word, then maybe ``:FILE``) names the
``parser.Parser`` method that reads it (``read``).
"""

from __future__ import annotations

import itertools

from moviola.compiler import nodes
from moviola.geometry.solids import SOLIDS
from moviola.program import ops
from moviola.program.ops import ShadingMode
from moviola.record import Record, record


@record
class Signature(Record):
    """What a command takes: allowed counts of numbers, their names, and a usage line."""

    counts: tuple[int, ...]
    numbers: str
    usage: str
    needs: str = ""  # the non-number part, for "X expects ..." when the numbers are right


@record
class Command(Record):
    """One MDL command: keyword, arguments, node, meaning (an ``Analyzer`` method), messages."""

    name: str
    syntax: str
    node: type
    handler: str
    numbers: str
    usage: str
    doc: str
    needs: str = ""
    # The commands whose absence (broken by a syntax error) can change what the analyzer says
    # about this one: such findings are dropped while that syntax error stands.
    after: tuple[str, ...] = ()
    read: str = ""  # the ``parser.Parser`` method that reads it, where ``syntax`` cannot say it


_SHAPE = "[constants] {} [coord_system]"
_NAMES = ("constants", "save_coord_system")  # a shape names them
_KNOBS = ("vary", "set", "setknobs", "tween", "frames")  # a transform's knob gets its values
_NO_NUMBERS = ""


def _solid(name: str, doc: str) -> Command:
    """A solid, ``name [constants] numbers [coord_system]``: a ``nodes.Shape``, then an
    ``ops.Solid``, whose mesh and numbers are ``geometry.solids.SOLIDS[name]``'s (``@solid``
    there says how many it takes, and their letters)."""
    numbers = SOLIDS[name].numbers
    syntax = f"material:NAME? numbers:NUMBER*{len(numbers.split())} coords:NAME?"
    return Command(name, syntax, nodes.Shape, "_shape", numbers,
                   f"{name} " + _SHAPE.format(numbers), doc, after=_NAMES)


TABLE: tuple[Command, ...] = (
    # --- the coordinate stack
    Command("push", "", nodes.Push, "_push", _NO_NUMBERS, "push",
            "copy the top of the coordinate stack"),
    Command("pop", "", nodes.Pop, "_pop", _NO_NUMBERS, "pop",
            "remove the top of the coordinate stack", after=("push",)),
    Command("move", "offset:NUMBER*3 knob:NAME?", nodes.Move, "_move", "x y z",
            "move x y z [knob]", "translate the top by (x, y, z), times the knob", after=_KNOBS),
    Command("scale", "factors:NUMBER*3 knob:NAME?", nodes.Scale, "_scale", "x y z",
            "scale x y z [knob]", "scale the top by (x, y, z), times the knob", after=_KNOBS),
    Command("rotate", "axis:AXIS degrees:NUMBER knob:NAME?", nodes.Rotate, "_rotate",
            "degrees", "rotate x|y|z degrees [knob]", "rotate the top about an axis",
            "an axis (x, y or z)", after=_KNOBS),
    Command("save_coord_system", "name:NAME", nodes.SaveCoordSystem, "_save_coord_system",
            _NO_NUMBERS, "save_coord_system name", "remember the top under a name", "a name"),
    # --- shapes
    _solid("sphere", "a sphere of radius r about (x, y, z)"),
    _solid("torus", "a torus of tube radius r0 and ring radius r1 about (x, y, z)"),
    _solid("box", "a box from its left-top-front corner, w wide, h high, d deep"),
    Command("line", "material:NAME? start:NUMBER*3 start_coords:NAME? end:NUMBER*3 "
            "end_coords:NAME?", nodes.Line, "_line", "x0 y0 z0 x1 y1 z1",
            "line [constants] x0 y0 z0 [coord_system] x1 y1 z1 [coord_system]",
            "a line segment; each end may use its own coordinate system", after=_NAMES),
    # `mesh FILE`, `mesh :FILE` and `mesh C :FILE`, each with an optional coordinate system:
    # a word, then maybe `:FILE` (``Parser.mesh``).
    Command("mesh", "", nodes.Mesh, "_mesh", _NO_NUMBERS,
            "mesh [constants] :file [coord_system] (or mesh file [coord_system])",
            "a triangle mesh file (OBJ, STL, PLY, OFF)", "a file name", read="mesh",
            after=_NAMES),
    Command("circle", "center:NUMBER*3 radius:NUMBER", nodes.Circle, "_circle", "x y z r",
            "circle x y z r", "a circle in the x-y plane"),
    Command("hermite", "numbers:NUMBER*8", nodes.Hermite, "_hermite",
            "x0 y0 x1 y1 rx0 ry0 rx1 ry1", "hermite x0 y0 x1 y1 rx0 ry0 rx1 ry1",
            "a Hermite curve: endpoints, then rates"),
    Command("bezier", "numbers:NUMBER*8", nodes.Bezier, "_bezier", "x0 y0 x1 y1 x2 y2 x3 y3",
            "bezier x0 y0 x1 y1 x2 y2 x3 y3", "a cubic Bezier curve"),
    Command("qbezier", "numbers:NUMBER*6", nodes.QBezier, "_qbezier", "x0 y0 x1 y1 x2 y2",
            "qbezier x0 y0 x1 y1 x2 y2", "a quadratic Bezier curve"),
    _solid("cylinder", "a cylinder from the centre of its base, the axis +y"),
    _solid("cone", "a cone from the centre of its base, the apex +y"),
    _solid("pyramid", "a square pyramid from the centre of its base, the apex +y"),
    # --- lighting and materials
    Command("light", "name:NAME? numbers:NUMBER*6", nodes.Light, "_light", "x y z r g b",
            "light [name] x y z r g b (or, unnamed, light r g b x y z)",
            "a directional light"),
    Command("ambient", "color:NUMBER*3", nodes.Ambient, "_ambient", "r g b", "ambient r g b",
            "the ambient light"),
    Command("constants", "name:NAME numbers:NUMBER*9 extra:NUMBER*3?", nodes.Constants,
            "_constants", "kar kdr ksr kag kdg ksg kab kdb ksb [r g b]",
            "constants name kar kdr ksr kag kdg ksg kab kdb ksb [r g b]",
            "a material: reflection coefficients by channel", "a name"),
    Command("finish", "name:NAME words:ANY", nodes.Finish, "_finish", _NO_NUMBERS,
            "finish constants [reflect r] [transmit t] [ior n] [shine e]",
            "mirror, glass and shininess of a material", "a constants name",
            after=("constants",)),
    Command("shading", "mode:MODE", nodes.Shading, "_shading", _NO_NUMBERS,
            "shading " + "|".join(ops.SHADING_MODES), "the shading mode from here on",
            "a shading mode ({} or {})".format(", ".join(ops.SHADING_MODES[:-1]),
                                               ops.SHADING_MODES[-1])),
    # --- animation
    Command("frames", "count:NUMBER", nodes.Frames, "_frames", "count", "frames count",
            "the number of frames", after=("basename",)),
    Command("basename", "name:FILENAME", nodes.Basename, "_basename", _NO_NUMBERS,
            "basename name", "the name of the animation's files", "a name"),
    Command("vary", "knob:NAME start_frame:NUMBER end_frame:NUMBER start_value:NUMBER "
            "end_value:NUMBER easing:EASING?=linear", nodes.Vary, "_knob_command",
            "f0 f1 v0 v1", "vary knob f0 f1 v0 v1 [easing]",
            "a knob goes from v0 to v1 over frames f0 to f1", "a knob name", after=("frames",)),
    Command("set", "knob:NAME value:NUMBER", nodes.SetKnob, "_knob_command", "value",
            "set knob value", "the value of a knob no vary drives", "a knob name",
            after=("frames", "vary")),
    Command("setknobs", "value:NUMBER", nodes.SetKnobs, "_knob_command", "value",
            "setknobs value", "the value of every knob"),
    Command("save_knobs", "name:NAME", nodes.SaveKnobs, "_knob_command", _NO_NUMBERS,
            "save_knobs list", "remember every knob's value under a name", "a knob list name"),
    Command("tween", "start_frame:NUMBER end_frame:NUMBER start_list:NAME end_list:NAME "
            "easing:EASING?=linear",
            nodes.Tween, "_knob_command", "f0 f1", "tween f0 f1 list0 list1 [easing]",
            "every knob goes from one saved list to another", "two knob list names",
            after=("frames", "save_knobs")),
    # --- the earlier assignments' form (one global matrix and an edge/polygon list)
    Command("ident", "", nodes.Ident, "_ident", _NO_NUMBERS, "ident",
            "reset the global matrix to the identity (earlier assignments)"),
    Command("apply", "", nodes.Apply, "_apply", _NO_NUMBERS, "apply",
            "transform the edge/polygon list by the global matrix (earlier assignments)"),
    Command("clear", "", nodes.Clear, "_clear", _NO_NUMBERS, "clear",
            "wipe the picture: the canvas and z-buffer, or the edge/polygon list"),
    # --- output, view and the rest
    Command("save", "path:FILENAME", nodes.Save, "_save", _NO_NUMBERS, "save file",
            "write the image", "a file name"),
    Command("display", "", nodes.Display, "_display", _NO_NUMBERS, "display",
            "show the image"),
    Command("screen", "width:NUMBER height:NUMBER", nodes.Screen, "_screen", "width height",
            "screen width height", "the canvas size"),
    Command("camera", "eye:NUMBER*3 aim:NUMBER*3", nodes.Camera, "_camera",
            "ex ey ez ax ay az", "camera ex ey ez ax ay az", "a perspective view"),
    Command("focal", "length:NUMBER", nodes.Focal, "_focal", "length", "focal length",
            "the camera's focal length", after=("camera",)),
    Command("generate_rayfiles", "", nodes.Rayfiles, "_rayfiles", _NO_NUMBERS,
            "generate_rayfiles", "also write each frame as a POV-Ray scene"),
    Command("web", "", nodes.NoEffect, "_no_effect", _NO_NUMBERS, "web",
            "accepted, no effect"),
    Command("texture", "path:FILENAME corners:NUMBER*12", nodes.Texture, "_texture",
            "x0 y0 z0 x1 y1 z1 x2 y2 z2 x3 y3 z3",
            "texture file x0 y0 z0 x1 y1 z1 x2 y2 z2 x3 y3 z3",
            "an image on the quadrilateral of four corners (its bottom-left at the first)",
            "an image file"),
)

BY_NAME: dict[str, Command] = {c.name: c for c in TABLE}
COMMANDS: tuple[str, ...] = tuple(BY_NAME)
# A shading mode as a script may write it → the mode it means (an old spelling warns).
MODES: dict[str, ShadingMode] = {**{m: m for m in ops.SHADING_MODES}, "goroud": "gouraud"}
SHADING_MODES = tuple(MODES)
RESERVED = frozenset(COMMANDS) | frozenset(SHADING_MODES)
# `quit` and `end` end a script; not reserved: `tween 0 9 start end` is fine.
STOP_WORDS = ("quit", "end")


# --- what is derived -----------------------------------------------------------------------


@record
class Arg(Record):
    """One argument of ``syntax``: the node field, the kind, how many tokens, optional."""

    field: str
    kind: str
    count: int = 1
    optional: bool = False
    default: str | None = None
    as_tuple: bool = False


def args_of(syntax: str) -> tuple[Arg, ...]:
    """``syntax`` read into ``Arg``s."""
    out = []
    for item in syntax.split():
        field, _, kind = item.partition(":")
        kind, _, default = kind.partition("?=")
        optional = item.endswith("?") or bool(default)
        kind = kind.rstrip("?")
        kind, star, count = kind.partition("*")
        out.append(Arg(field, kind, int(count) if star else 1, optional, default or None,
                       bool(star)))
    return tuple(out)


def _counts(args: tuple[Arg, ...]) -> tuple[int, ...]:
    if any(a.kind == "ANY" for a in args):
        return ()
    numbers = [a for a in args if a.kind == "NUMBER"]
    fixed = sum(a.count for a in numbers if not a.optional)
    extras = [a.count for a in numbers if a.optional]
    sums = {fixed + sum(pick) for n in range(len(extras) + 1)
            for pick in itertools.combinations(extras, n)}
    return tuple(sorted(sums))


SIGNATURES: dict[str, Signature] = {
    c.name: Signature(_counts(args_of(c.syntax)), c.numbers, c.usage, c.needs) for c in TABLE}
