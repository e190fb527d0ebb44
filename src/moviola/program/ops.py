"""The operation list: the boundary between the compiler and the engine.

Input: nothing (these are plain data types).
Knows: every operation the engine performs, with every default already filled in by the analyzer.
Output: ``Program`` — the ops in script order plus the scene-wide settings (canvas size, lights,
ambient light, camera, frame count, knob table).

Nothing here reads source text (an op's ``span`` is a position in it, which the program's
``source`` turns into a line and a column); nothing here draws. Coordinates are world units
(1 unit = 1 pixel in the default view). Colours are 0–255 floats. A ``knob`` field names the knob
that scales an op's numbers each frame (None: not animated).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, get_args

import numpy as np

from moviola import settings
from moviola.diagnostics import Diagnostic, Span
from moviola.record import IdentityRecord, Record, record
from moviola.source_map import Pos, SourceMap

Vec3 = tuple[float, float, float]
Axis = Literal["x", "y", "z"]
ShadingMode = Literal["wireframe", "flat", "gouraud", "phong", "raytrace"]
SHADING_MODES: tuple[ShadingMode, ...] = get_args(ShadingMode)  # said once: the Literal
DEFAULT_SHINE = 4.0  # the course's specular exponent
DEFAULT_IOR = 1.5  # glass


@record
class Material(Record):
    """Reflection coefficients per channel (r, g, b) for ambient, diffuse and specular light,
    and the ``finish`` of the constants: mirror fraction ``reflect`` and transmitted fraction
    ``transmit`` (each 0–1, summing to at most 1; the ray tracer's), index of refraction
    ``ior``, specular exponent ``shine`` (every shading mode)."""

    name: str
    ka: Vec3
    kd: Vec3
    ks: Vec3
    reflect: float = 0.0
    transmit: float = 0.0
    ior: float = DEFAULT_IOR
    shine: float = DEFAULT_SHINE


DEFAULT_MATERIAL = Material("default", (0.2, 0.2, 0.2), (0.5, 0.5, 0.5), (0.5, 0.5, 0.5))


@record
class Light(Record):
    """A directional light. ``direction`` points towards the light and is a unit vector."""

    name: str
    direction: Vec3
    color: Vec3


def unit_direction(v: Sequence[float]) -> Vec3 | None:
    """``v`` scaled to length 1, or None for (0, 0, 0): what a light's direction becomes.
    The squares may under- or overflow (1e-200, 1e200); then the length is taken by hypot."""
    norm = math.sqrt(sum(x * x for x in v))
    if norm == 0 or not math.isfinite(norm):
        norm = math.hypot(*v)
    if norm == 0 or not math.isfinite(norm):
        return None
    return (v[0] / norm, v[1] / norm, v[2] / norm)


# From (0.5, 0.75, 1), normalised.
DEFAULT_LIGHT = Light("default", (0.3713906763541037, 0.5570860145311556, 0.7427813527082074),
                      (255.0, 255.0, 255.0))
DEFAULT_AMBIENT: Vec3 = (50.0, 50.0, 50.0)


@record
class Camera(Record):
    """Perspective view from ``eye`` towards ``aim`` (up +y); ``focal`` is the focal length."""

    eye: Vec3
    aim: Vec3
    focal: float


def readable(path: str | Path, folders: Sequence[str | Path] | None) -> bool:
    """Whether a script may read the file ``path``: inside one of ``folders`` once symbolic
    links are resolved (None: anywhere). The one rule for meshes, images and libraries."""
    if folders is None:
        return True
    found = Path(path).resolve()
    return any(found.is_relative_to(Path(folder).resolve()) for folder in folders)


# --- Coordinate stack -------------------------------------------------------------------------


@record
class Push(Record):
    """Push a copy of the top of the coordinate stack."""

    span: Pos | None = field(default=None, compare=False, repr=False)


@record
class Pop(Record):
    """Remove the top (the analyzer made sure one is left)."""

    span: Pos | None = field(default=None, compare=False, repr=False)


@record
class Move(Record):
    """Post-multiply the top by a translation by ``offset`` (each number times the knob)."""

    offset: Vec3
    knob: str | None = None
    span: Pos | None = field(default=None, compare=False, repr=False)


@record
class Scale(Record):
    """Post-multiply the top by a scaling by ``factors`` (each times the knob)."""

    factors: Vec3
    knob: str | None = None
    span: Pos | None = field(default=None, compare=False, repr=False)


@record
class Rotate(Record):
    """Post-multiply the top by a turn of ``degrees`` (times the knob) about ``axis``, as the
    course's engines turn (``geometry.transforms.rotate``)."""

    axis: Axis
    degrees: float
    knob: str | None = None
    span: Pos | None = field(default=None, compare=False, repr=False)


@record
class SaveCoordSystem(Record):
    """Remember a copy of the top under ``name`` for the shapes that name it."""

    name: str
    span: Pos | None = field(default=None, compare=False, repr=False)


# --- Solids (filled, lit) ---------------------------------------------------------------------
# ``coords`` names a saved coordinate system that replaces the stack top for this shape.


@record
class Solid(Record):
    """A solid named by its MDL keyword (sphere, torus, box, cylinder, cone, pyramid), with
    its numbers as the script writes them (``docs/mdl.md``): sphere x y z r, torus x y z r0 r1
    (tube, ring; the ring in the x–z plane), box x y z w h d (left-top-front corner; +x by w,
    −y by h, −z by d), cylinder/cone x y z r h and pyramid x y z s h (the base's centre; +y by h).
    ``geometry.solids.SOLIDS[kind]`` makes its mesh."""

    kind: str
    material: Material
    numbers: tuple[float, ...]
    coords: str | None = None
    span: Pos | None = field(default=None, compare=False, repr=False)


@record
class Mesh(Record):
    """``path`` is the resolved, existing file (OBJ, STL, PLY or OFF). ``file_materials``:
    the faces take the file's own materials where it has them (an OBJ's ``mtllib``), as no
    constants name was given (one given wins: ``material``)."""

    material: Material
    path: str
    coords: str | None = None
    span: Pos | None = field(default=None, compare=False, repr=False)
    file_materials: bool = True


@record
class Texture(Record):
    """The image ``path`` (resolved, existing) on the quadrilateral ``corners`` P0…P3 in the
    current coordinate system: its bottom-left at P0, bottom-right at P1, top-right at P2,
    top-left at P3; drawn as the triangles (P0, P1, P2) and (P0, P2, P3), lit with
    ka = kd = the texel's colour and the default material's ks."""

    path: str
    corners: tuple[Vec3, Vec3, Vec3, Vec3]
    span: Pos | None = field(default=None, compare=False, repr=False)


# --- Lines and curves (drawn as segments, white unless a material says otherwise) -------------


@record
class Line(Record):
    """A segment from ``start`` to ``end``, each in its saved coordinate system or the top."""

    start: Vec3
    end: Vec3
    start_coords: str | None = None
    end_coords: str | None = None
    material: Material | None = None
    span: Pos | None = field(default=None, compare=False, repr=False)


@record
class Circle(Record):
    """A circle of ``radius`` about ``center``, in the x-y plane."""

    center: Vec3
    radius: float
    span: Pos | None = field(default=None, compare=False, repr=False)


@record
class Hermite(Record):
    """Endpoints p0, p1 and the rates r0, r1 at them (all in the x–y plane, z = 0)."""

    p0: tuple[float, float]
    p1: tuple[float, float]
    r0: tuple[float, float]
    r1: tuple[float, float]
    span: Pos | None = field(default=None, compare=False, repr=False)


@record
class Bezier(Record):
    """Cubic: ends p0, p3 and control points p1, p2 (z = 0)."""

    p0: tuple[float, float]
    p1: tuple[float, float]
    p2: tuple[float, float]
    p3: tuple[float, float]
    span: Pos | None = field(default=None, compare=False, repr=False)


@record
class QBezier(Record):
    """Quadratic: ends p0, p2 and control point p1 (z = 0)."""

    p0: tuple[float, float]
    p1: tuple[float, float]
    p2: tuple[float, float]
    span: Pos | None = field(default=None, compare=False, repr=False)


# --- State and output -------------------------------------------------------------------------


@record
class SetShading(Record):
    """The shading mode from here on."""

    mode: ShadingMode
    span: Pos | None = field(default=None, compare=False, repr=False)


@record
class Save(Record):
    """``path`` is relative to the output folder and always has an extension."""

    path: str
    span: Pos | None = field(default=None, compare=False, repr=False)


@record
class Display(Record):
    """Show the frame (``display``)."""

    span: Pos | None = field(default=None, compare=False, repr=False)



# --- Earlier assignments: one global matrix T and an edge/polygon list (``Program.legacy``) ---


@record
class Ident(Record):
    """T becomes the identity."""

    span: Pos | None = field(default=None, compare=False, repr=False)


@record
class Apply(Record):
    """Everything in the list is transformed by T (T itself is kept)."""

    span: Pos | None = field(default=None, compare=False, repr=False)


@record
class Clear(Record):
    """A legacy script empties its list; a stack script wipes the canvas and z-buffer."""

    span: Pos | None = field(default=None, compare=False, repr=False)


Op = (
    Push | Pop | Move | Scale | Rotate | SaveCoordSystem
    | Solid | Mesh | Texture
    | Line | Circle | Hermite | Bezier | QBezier
    | SetShading | Save | Display
    | Ident | Apply | Clear
)

SOLIDS = (Solid, Mesh)
# the ops that draw (build-up steps, picks)
DRAWING = (*SOLIDS, Texture, Line, Circle, Hermite, Bezier, QBezier)


@record
class KnobTable(IdentityRecord):
    """Every knob's value at every frame: ``values: (frames, K) float64``, columns by ``names``."""

    names: tuple[str, ...]
    values: np.ndarray

    @property
    def frames(self) -> int:
        return int(self.values.shape[0])

    def at(self, frame: int) -> dict[str, float]:
        row = self.values[frame]
        return {name: float(row[i]) for i, name in enumerate(self.names)}


@dataclass(frozen=True, eq=False, slots=True)
class Program:
    """A compiled script: everything the engine needs, nothing it must look up in the source."""

    ops: tuple[Op, ...]
    width: int = settings.DEFAULT_WIDTH
    height: int = settings.DEFAULT_HEIGHT
    frames: int = 1
    basename: str | None = None
    knobs: KnobTable = field(
        default_factory=lambda: KnobTable((), np.zeros((1, 0), dtype=np.float64)))
    lights: tuple[Light, ...] = (DEFAULT_LIGHT,)
    ambient: Vec3 = DEFAULT_AMBIENT
    camera: Camera | None = None
    rayfiles: bool = False  # generate_rayfiles: write each frame as a POV-Ray scene too
    source_path: str | None = None
    warnings: tuple[Diagnostic, ...] = ()
    # The earlier assignments' form (the script uses ident or apply): move, scale and rotate
    # left-multiply one global matrix, shapes collect in a list that apply transforms and
    # save/display draw on a fresh canvas. Otherwise: the coordinate stack.
    legacy: bool = False
    # The folders the files a mesh names (an OBJ's material libraries and their images) may
    # be read from: the script's, the current one, --mesh-path's. None: anywhere
    # (--allow-anywhere; a program built in Python).
    read_from: tuple[str, ...] | None = None
    # The script's text, where each op's ``span`` (a position) is; None: built in Python.
    source: SourceMap | None = None

    def where(self, op: Op) -> Span | None:
        """Where in the script ``op`` was written (its command's keyword), if anywhere."""
        at = getattr(op, "span", None)
        return None if at is None or self.source is None else self.source.span(at)

    @property
    def animated(self) -> bool:
        return self.frames > 1 or self.basename is not None
