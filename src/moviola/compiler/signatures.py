"""The MDL command table: every command's name and what it takes.

Input: nothing (plain data).
Knows: the command keywords (reserved words), shading modes, easings, and for each command the
counts of numbers it takes and a usage line — what the parser's friendly messages are made of.
Output: ``COMMANDS``, ``SIGNATURES`` and the word lists, shared by the parser and the AST builder.
"""

from __future__ import annotations

from dataclasses import dataclass

COMMANDS: tuple[str, ...] = (
    "push", "pop", "move", "scale", "rotate", "save_coord_system",
    "sphere", "torus", "box", "line", "mesh", "circle", "hermite", "bezier", "qbezier",
    "cylinder", "cone", "pyramid", "light", "ambient", "constants", "shading",
    "frames", "basename", "vary", "set", "setknobs", "save_knobs", "tween",
    "save", "display", "screen", "camera", "focal", "generate_rayfiles", "web", "texture",
    "ident", "apply", "clear",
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
    "ident": Signature((0,), "", "ident"),
    "apply": Signature((0,), "", "apply"),
    "clear": Signature((0,), "", "clear"),
}
