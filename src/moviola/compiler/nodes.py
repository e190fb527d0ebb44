"""The MDL syntax tree: one frozen record (a dataclass made by ``record.py``) per command.

Input: made by ``parser.py``, field by field as the command table's ``syntax`` names them
(``commands.py``).
Knows: what each command wrote, as written — numbers are floats, names carry their own
positions, optional parts are None; a ``span`` is a position (``source_map.Pos``: offsets, no
line counted yet). Nothing is resolved or defaulted here (that is ``analyzer.py``'s job).
Output: ``Script`` — the commands in source order.
"""

from __future__ import annotations

from moviola.record import Record, record
from moviola.source_map import Pos

Num3 = tuple[float, float, float]


@record
class Name(Record):
    """An identifier (constants, light, knob, coordinate system, knob list, axis)."""

    text: str
    span: Pos


# --- coordinate stack ---------------------------------------------------------------------


@record
class Push(Record):
    """``push``: a copy of the top coordinate system."""

    span: Pos


@record
class Pop(Record):
    """``pop``: back to the coordinate system below."""

    span: Pos


@record
class Move(Record):
    """``move x y z [knob]``."""

    offset: Num3
    knob: Name | None
    span: Pos


@record
class Scale(Record):
    """``scale x y z [knob]``."""

    factors: Num3
    knob: Name | None
    span: Pos


@record
class Rotate(Record):
    """``rotate axis degrees [knob]``."""

    axis: Name
    degrees: float
    knob: Name | None
    span: Pos


@record
class SaveCoordSystem(Record):
    """``save_coord_system name``: the current top kept under ``name``."""

    name: Name
    span: Pos


# --- shapes ----------------------------------------------------------------------------------


@record
class Shape(Record):
    """A solid written ``keyword [constants] numbers [coord_system]`` (sphere, box, ...):
    ``command`` is the keyword, ``numbers`` as many as its table entry takes."""

    command: str
    material: Name | None
    numbers: tuple[float, ...]
    coords: Name | None
    span: Pos


@record
class Line(Record):
    """``line [constants] x0 y0 z0 [cs0] x1 y1 z1 [cs1]``."""

    material: Name | None
    start: Num3
    start_coords: Name | None
    end: Num3
    end_coords: Name | None
    span: Pos


@record
class Mesh(Record):
    """``mesh [constants] :file [cs]``: ``path`` without the colon."""

    material: Name | None
    path: str
    path_span: Pos
    coords: Name | None
    span: Pos


@record
class Texture(Record):
    """``texture file x0 y0 z0 x1 y1 z1 x2 y2 z2 x3 y3 z3``: the image and its four corners."""

    path: str
    path_span: Pos
    corners: tuple[float, ...]
    span: Pos


# --- curves ----------------------------------------------------------------------------------


@record
class Circle(Record):
    """``circle x y z r``."""

    center: Num3
    radius: float
    span: Pos


@record
class Hermite(Record):
    """x0 y0 x1 y1 rx0 ry0 rx1 ry1, as written."""

    numbers: tuple[float, ...]
    span: Pos


@record
class Bezier(Record):
    """x0 y0 x1 y1 x2 y2 x3 y3, as written."""

    numbers: tuple[float, ...]
    span: Pos


@record
class QBezier(Record):
    """x0 y0 x1 y1 x2 y2, as written."""

    numbers: tuple[float, ...]
    span: Pos


# --- lighting and materials ----------------------------------------------------------------


@record
class Light(Record):
    """Six numbers in the order written; which triple is the colour is the analyzer's call."""

    name: Name | None
    numbers: tuple[float, ...]
    span: Pos


@record
class Ambient(Record):
    """``ambient r g b``."""

    color: Num3
    span: Pos


@record
class Constants(Record):
    """``numbers``: kar kdr ksr kag kdg ksg kab kdb ksb; ``extra``: the optional r g b."""

    name: Name
    numbers: tuple[float, ...]
    extra: Num3 | None
    span: Pos


@record
class Finish(Record):
    """``finish NAME [reflect R] [transmit T] [ior N] [shine E]``: ``words`` are the tokens
    after the name as written (a property's name as text, or a number), each with its position;
    pairing and checking them is the analyzer's job."""

    name: Name
    words: tuple[tuple[str | float, Pos], ...]
    span: Pos


@record
class Shading(Record):
    """``mode`` lower-cased as written (``goroud`` and ``raytrace`` included)."""

    mode: str
    span: Pos


# --- animation -----------------------------------------------------------------------------


@record
class Frames(Record):
    """``count`` as written; the analyzer checks it is a whole number within the limit."""

    count: float
    span: Pos
    count_span: Pos | None = None  # where the count was written


@record
class Basename(Record):
    """``name`` as written (a file name, so any run of non-blank characters)."""

    name: str
    span: Pos


@record
class Vary(Record):
    """``knob`` goes from ``start_value`` at ``start_frame`` to ``end_value`` at
    ``end_frame`` (numbers as written; pass 1 checks the range against the frames)."""

    knob: Name
    start_frame: float
    end_frame: float
    start_value: float
    end_value: float
    easing: str  # lower-cased as written, any name (the analyzer resolves it); "linear" if none
    span: Pos
    easing_span: Pos | None = None  # where the easing was written (None when it was not)
    start_frame_span: Pos | None = None
    end_frame_span: Pos | None = None


@record
class SetKnob(Record):
    """The value of a knob that no ``vary`` drives."""

    knob: Name
    value: float
    span: Pos


@record
class SetKnobs(Record):
    """The value of every knob that no ``vary`` drives."""

    value: float
    span: Pos


@record
class SaveKnobs(Record):
    """Every knob's value so far, remembered under ``name`` for ``tween``."""

    name: Name
    span: Pos


@record
class Tween(Record):
    """Every knob of the two saved lists goes from its value in ``start_list`` to its value
    in ``end_list`` over ``start_frame``..``end_frame``."""

    start_frame: float
    end_frame: float
    start_list: Name
    end_list: Name
    easing: str  # as on Vary: any name, "linear" if none (course scripts ease tweens too)
    span: Pos
    easing_span: Pos | None = None
    start_frame_span: Pos | None = None
    end_frame_span: Pos | None = None


# --- output, view and the rest ---------------------------------------------------------------


@record
class Save(Record):
    """``save file``."""

    path: str
    span: Pos


@record
class Display(Record):
    """``display``."""

    span: Pos


@record
class Screen(Record):
    """``screen width height``."""

    width: float
    height: float
    span: Pos
    width_span: Pos | None = None
    height_span: Pos | None = None


@record
class Camera(Record):
    """``camera eye aim``."""

    eye: Num3
    aim: Num3
    span: Pos


@record
class Focal(Record):
    """``focal length``."""

    length: float
    span: Pos
    length_span: Pos | None = None


@record
class Rayfiles(Record):
    """``generate_rayfiles``: also write each frame as a POV-Ray scene."""

    span: Pos


@record
class NoEffect(Record):
    """``web``: accepted, warned about, not executed."""

    command: str
    span: Pos



# --- earlier assignments (before the stack): one global matrix, an edge/polygon list ----------


@record
class Ident(Record):
    """``ident``: the top coordinate system made the identity (course engines)."""

    span: Pos


@record
class Apply(Record):
    """``apply``: accepted and ignored, as the course engines do."""

    span: Pos


@record
class Clear(Record):
    """``clear``: accepted and ignored, as the course engines do."""

    span: Pos


Command = (
    Push | Pop | Move | Scale | Rotate | SaveCoordSystem
    | Shape | Line | Mesh | Texture
    | Circle | Hermite | Bezier | QBezier
    | Light | Ambient | Constants | Finish | Shading
    | Frames | Basename | Vary | SetKnob | SetKnobs | SaveKnobs | Tween
    | Save | Display | Screen | Camera | Focal | Rayfiles | NoEffect
    | Ident | Apply | Clear
)


@record
class Script(Record):
    """A whole script: its file name and its commands in order."""

    filename: str
    commands: tuple[Command, ...]
