"""Solids as indexed triangle meshes: sphere, torus, box, cylinder, cone, pyramid.

Input: the numbers of a solid op (centre or corner, sizes) and ``steps`` for the curved ones.
Knows: the course's parametrisations (sphere: a semicircle in the x–y plane swept around the x
axis; torus: a circle swept around the y axis so the ring lies in the x–z plane), the MDL.md
placement of each solid, and how to index them so curved surfaces share vertices.
Output: :class:`TriMesh` in object space — ``vertices: (V, 3) float64``, ``faces: (F, 3) int32``,
every face wound COUNTER-CLOCKWISE seen from outside, i.e. ``(p1 − p0) × (p2 − p0)`` points out.

World space is x right, y up, z toward the viewer (see ``transforms``). Curved surfaces share
vertices (welded seams, one vertex per pole) so vertex normals are smooth; flat faces (box,
pyramid, caps) have their own vertices so their edges stay hard. Each solid is made from its
unit tessellation, scaled and translated into a new vertex array; its ``faces`` are read-only
(the interpreter shares a solid's mesh between frames).

Each solid's function is registered where it is defined, under its MDL keyword, with
``@solid(kind, param="letters", ...)``: its parameters in the order a script writes their
numbers, each with the letters of its numbers in a usage line (``center="x y z"``), which say
how many it takes; this is the one place that says how many numbers a solid takes (the
command table and ``Scene`` ask ``SOLIDS``). ``SOLIDS[kind].mesh(numbers, steps)`` is then the
solid of a ``program.ops.Solid`` (the flat numbers as the script wrote them). The registry is
filled once, as this module is imported, and never changed after.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any, TypeVar

import numpy as np

from moviola.geometry.transforms import apply
from moviola.settings import DEFAULT_STEPS


@dataclass(frozen=True, eq=False)
class TriMesh:
    """An indexed triangle mesh: ``vertices: (V, 3) float64``, ``faces: (F, 3) int32`` (CCW out)."""

    vertices: np.ndarray
    faces: np.ndarray

    def __post_init__(self) -> None:
        vertices = np.asarray(self.vertices, dtype=np.float64)
        faces = np.asarray(self.faces, dtype=np.int32)
        if vertices.ndim != 2 or vertices.shape[1] != 3:
            raise ValueError(f"vertices must be (V, 3), got {vertices.shape}")
        if faces.ndim != 2 or faces.shape[1] != 3:
            raise ValueError(f"faces must be (F, 3), got {faces.shape}")
        if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
            raise ValueError("face index out of range of the vertices")
        object.__setattr__(self, "vertices", vertices)
        object.__setattr__(self, "faces", faces)

    def transformed(self, m: np.ndarray) -> TriMesh:
        """This mesh with ``m: (4, 4)`` applied to its vertices (faces unchanged).

        A mirroring ``m`` (negative determinant) turns the winding inside out, as in the course's
        engines; culling after the transform then shows the inside.
        """
        return TriMesh(apply(m, self.vertices), self.faces)

    def triangles(self) -> np.ndarray:
        """The faces expanded to ``tris: (F, 3, 3)`` (triangle, vertex, xyz)."""
        tris: np.ndarray = self.vertices[self.faces]
        return tris


# --- The registry: MDL keyword → geometry -------------------------------------------------------

Geometry = TypeVar("Geometry", bound=Callable[..., TriMesh])


@dataclass(frozen=True)
class SolidKind:
    """A registered solid: its function and how a flat list of numbers fills its parameters.

    ``params`` pairs each parameter with the letters of its numbers (one: a float, more: a
    tuple), in the order the script writes them; ``steps`` says whether the function takes
    ``steps``.
    """

    kind: str
    function: Callable[..., TriMesh]
    letters: tuple[tuple[str, str], ...]
    steps: bool

    @cached_property
    def params(self) -> tuple[tuple[str, int], ...]:
        """Each parameter and how many numbers it takes."""
        return tuple((name, len(letters.split())) for name, letters in self.letters)

    @property
    def numbers(self) -> str:
        """The letters of its numbers, in order, as a usage line writes them: ``x y z r``."""
        return " ".join(letters for _, letters in self.letters)

    @cached_property  # in the instance's __dict__: frozen does not stop it
    def sizes(self) -> tuple[int, ...]:
        """Where the sizes are among the numbers (the parameters that are not points)."""
        at, where = 0, list[int]()
        for name, n in self.params:
            if name not in _POINTS:
                where.extend(range(at, at + n))
            at += n
        return tuple(where)

    @property
    def count(self) -> int:
        """How many numbers the solid takes."""
        return sum(n for _, n in self.params)

    @cached_property
    def labels(self) -> tuple[tuple[str, str, bool], ...]:
        """Each number's parameter, its name in a message (``radius``, a box's ``width``,
        ``height``, ``depth``), and whether it is a point's coordinate."""
        out = []
        for name, n in self.params:
            point = name in _POINTS
            words = ("x", "y", "z") if point else ("width", "height", "depth") if n == 3 \
                else (name,)
            out += [(name, word, point) for word in words]
        return tuple(out)

    def suspicious(self, numbers: Sequence[float]) -> list[str]:
        """Sizes the script may not mean (negative or zero), each with what is drawn instead:
        the compiler's warnings. Points (``center``, ``corner``, ``base``) may be anything."""
        for at in self.sizes:
            if numbers[at] <= 0:
                break
        else:
            return []  # the usual case, first
        notes: list[str] = []
        for (name, label, point), v in zip(self.labels, numbers, strict=True):
            if point:
                continue
            if v == 0:
                notes.append(f"{self.kind} {label} is 0: the {self.kind} is flat or empty")
            elif v < 0:
                notes.append(f"negative {self.kind} {label} {v:g}: " + _negative(
                    self.kind, name, label, v))
        return notes

    def mesh(self, numbers: Sequence[float], steps: int) -> TriMesh:
        """The solid of ``numbers`` (``count`` of them), curved surfaces in ``steps`` steps."""
        if len(numbers) != self.count:
            raise ValueError(f"{self.kind} takes {self.count} numbers, got {len(numbers)}")
        args: list[Any] = []
        at = 0
        for _, n in self.params:
            args.append(numbers[at] if n == 1 else tuple(numbers[at:at + n]))
            at += n
        return self.function(*args, steps) if self.steps else self.function(*args)


_POINTS = ("center", "corner", "base")


def _negative(kind: str, name: str, label: str, v: float) -> str:
    """What a negative size draws (checked by tests/geometry/test_suspicious.py)."""
    if name == "size":
        return "the box extends the other way from its corner"
    if name == "height":
        return f"the {kind} extends down (-y) from its base"
    return f"drawn as {label} {-v:g}"


SOLIDS: dict[str, SolidKind] = {}


def solid(kind: str, **letters: str) -> Callable[[Geometry], Geometry]:
    """Register the decorated function as the geometry of the MDL solid ``kind``.

    ``letters`` names the function's parameters in order, each with the letters of its numbers
    as a usage line writes them: ``@solid("sphere", center="x y z", radius="r")`` (a parameter
    with one letter takes a number, one with more a tuple). A last parameter ``steps`` (the
    tessellation) is passed when the function has one.
    """
    pairs = tuple(letters.items())

    def register(function: Geometry) -> Geometry:
        names = list(inspect.signature(function).parameters)
        takes_steps = names[-1:] == ["steps"]
        if names[:len(names) - takes_steps] != list(letters) or kind in SOLIDS:
            raise TypeError(f"@solid({kind!r}, {letters!r}) does not fit {function.__name__}")
        SOLIDS[kind] = SolidKind(kind, function, pairs, takes_steps)
        return function

    return register


def _readonly(*arrays: np.ndarray) -> None:
    for arr in arrays:
        arr.flags.writeable = False


def _check_steps(steps: int, minimum: int = 3) -> int:
    if int(steps) != steps or steps < minimum:
        raise ValueError(f"steps must be an integer >= {minimum}, got {steps!r}")
    return int(steps)


def _place(
    unit_vertices: np.ndarray, unit_faces: np.ndarray,
    factors: Sequence[float], offset: Sequence[float],
) -> TriMesh:
    """Scale the unit shape by ``factors`` then move it by ``offset``, keeping it outward-wound.

    A negative size (e.g. ``sphere 0 0 0 -50``, ``box … -w …``) mirrors the shape; swapping two
    vertices of every face keeps the winding counter-clockwise seen from outside.
    """
    f = np.asarray(factors, dtype=np.float64)
    vertices = unit_vertices * f + np.asarray(offset, dtype=np.float64)
    faces = unit_faces
    if np.prod(np.sign(f)) < 0:
        faces = unit_faces[:, [0, 2, 1]]
        _readonly(faces)
    return TriMesh(vertices, faces)


def _grid_faces(idx: np.ndarray) -> np.ndarray:
    """Two triangles per cell of the vertex-index grid ``idx: (U + 1, W + 1)``.

    Cell (u, w) has corners a = idx[u, w], b = idx[u + 1, w], c = idx[u + 1, w + 1],
    d = idx[u, w + 1] and becomes (a, b, c), (a, c, d): counter-clockwise seen from the side that
    (∂/∂u) × (∂/∂w) points to. Triangles with a repeated vertex (at a pole) are dropped.
    """
    a, b = idx[:-1, :-1], idx[1:, :-1]
    c, d = idx[1:, 1:], idx[:-1, 1:]
    tris = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                           np.stack([a, c, d], -1).reshape(-1, 3)])
    keep = (tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2])
    return np.ascontiguousarray(tris[keep], dtype=np.int32)


# --- Sphere -------------------------------------------------------------------------------------


def _unit_sphere(steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit sphere: ``vertices: (2 + (steps − 1) · steps, 3)``, ``faces: (steps(2 steps − 2), 3)``.

    θ = π i / steps along the semicircle (i = 0: pole at +x, i = steps: pole at −x), swept by
    φ = 2π j / steps around the x axis; vertex 0 is the +x pole, the last one the −x pole.
    """
    theta = math.pi * np.arange(1, steps, dtype=np.float64) / steps  # rings, poles excluded
    phi = 2.0 * math.pi * np.arange(steps, dtype=np.float64) / steps
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    rings = np.stack(np.broadcast_arrays(ct, st * np.cos(phi), st * np.sin(phi)), -1)
    vertices = np.concatenate([[[1.0, 0.0, 0.0]], rings.reshape(-1, 3), [[-1.0, 0.0, 0.0]]])
    last = len(vertices) - 1
    idx = np.empty((steps + 1, steps + 1), dtype=np.int64)
    idx[0], idx[steps] = 0, last
    idx[1:steps, :steps] = 1 + np.arange((steps - 1) * steps).reshape(steps - 1, steps)
    idx[1:steps, steps] = idx[1:steps, 0]  # weld the seam φ = 2π onto φ = 0
    # (∂/∂θ) × (∂/∂φ) = sin θ · p points outward, so θ is the grid's u and φ its w.
    faces = _grid_faces(idx)
    _readonly(vertices, faces)
    return vertices, faces


@solid("sphere", center="x y z", radius="r")
def sphere(center: Sequence[float], radius: float, steps: int = DEFAULT_STEPS) -> TriMesh:
    """Sphere of ``radius`` about ``center``; poles at x ± radius; steps(2 steps − 2) triangles."""
    vertices, faces = _unit_sphere(_check_steps(steps))
    return _place(vertices, faces, (radius, radius, radius), center)


# --- Torus --------------------------------------------------------------------------------------


def _torus_tables(steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Angle table ``(steps · steps, 4)``: cos φ, sin φ, cos θ, sin θ per vertex; and the faces.

    Vertex k = steps · i + j sits at φ = 2π i / steps (around the ring), θ = 2π j / steps (around
    the tube); the shape depends on the two radii, which the caller applies.
    """
    angles = 2.0 * math.pi * np.arange(steps, dtype=np.float64) / steps
    phi, theta = np.meshgrid(angles, angles, indexing="ij")
    table = np.stack([np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)], -1).reshape(-1, 4)
    idx = np.arange(steps * steps).reshape(steps, steps)
    idx = np.pad(idx, ((0, 1), (0, 1)), mode="wrap")  # weld both seams
    # (∂/∂φ) × (∂/∂θ) points out of the tube for this parametrisation, so φ is u.
    faces = _grid_faces(idx)
    _readonly(table, faces)
    return table, faces


@solid("torus", center="x y z", tube="r0", ring="r1")
def torus(center: Sequence[float], tube: float, ring: float, steps: int = DEFAULT_STEPS) -> TriMesh:
    """Torus about ``center`` with tube radius ``tube`` (R0) and ring radius ``ring`` (R1).

    The ring lies in the x–z plane (axis y): x = cos φ (r cos θ + R), y = r sin θ,
    z = −sin φ (r cos θ + R). Extents x, z in ±(R + r), y in ±r; 2 · steps² triangles.
    """
    table, faces = _torus_tables(_check_steps(steps))
    cphi, sphi, ctheta, stheta = table.T
    # The point set depends only on |r| and |R|; using them keeps the winding outward.
    r, big_r = abs(tube), abs(ring)
    across = r * ctheta + big_r
    vertices = np.stack([cphi * across, r * stheta, -sphi * across], -1)
    vertices += np.asarray(center, dtype=np.float64)
    return TriMesh(vertices, faces)


# --- Box and pyramid (hard faces) ---------------------------------------------------------------


def _quads_to_mesh(quads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Separate quads ``(Q, 4, 3)`` (CCW from outside) → vertices ``(4Q, 3)``, faces ``(2Q, 3)``."""
    base = 4 * np.arange(len(quads))[:, None]
    faces = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]]).astype(np.int32)
    return quads.reshape(-1, 3).astype(np.float64), faces


def _unit_box() -> tuple[np.ndarray, np.ndarray]:
    """[0, 1] × [−1, 0] × [−1, 0]: corner (0, 0, 0) is left-top-front; 24 vertices, 12 faces."""
    cube = np.array([  # each face of [0, 1]³, counter-clockwise seen from outside
        [[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]],  # front  +z
        [[0, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 0]],  # back   −z
        [[1, 0, 1], [1, 0, 0], [1, 1, 0], [1, 1, 1]],  # right  +x
        [[0, 0, 0], [0, 0, 1], [0, 1, 1], [0, 1, 0]],  # left   −x
        [[0, 1, 1], [1, 1, 1], [1, 1, 0], [0, 1, 0]],  # top    +y
        [[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1]],  # bottom −y
    ], dtype=np.float64) - [0.0, 1.0, 1.0]
    vertices, faces = _quads_to_mesh(cube)
    _readonly(vertices, faces)
    return vertices, faces


@solid("box", corner="x y z", size="w h d")
def box(corner: Sequence[float], size: Sequence[float]) -> TriMesh:
    """Box with left-top-front ``corner`` (x, y, z), ``size`` (w, h, d): +x by w, −y by h, −z by d.

    12 triangles on 24 vertices (faces share none: hard edges).
    """
    vertices, faces = _unit_box()
    return _place(vertices, faces, size, corner)


def _unit_pyramid() -> tuple[np.ndarray, np.ndarray]:
    """Square base of side 1 centred at the origin in the x–z plane, apex (0, 1, 0); 16 vertices."""
    # Base corners counter-clockwise seen from +y (from +x towards −z, as the cylinder's rings).
    corners = 0.5 * np.array([[1, 0, -1], [-1, 0, -1], [-1, 0, 1], [1, 0, 1]], dtype=np.float64)
    apex = np.array([0.0, 1.0, 0.0])
    sides = np.stack([corners, np.roll(corners, -1, axis=0), np.broadcast_to(apex, (4, 3))], 1)
    bottom, bottom_faces = _quads_to_mesh(corners[None, ::-1])  # seen from below: reversed
    vertices = np.concatenate([sides.reshape(-1, 3), bottom])
    faces = np.concatenate([np.arange(12).reshape(4, 3), bottom_faces + 12]).astype(np.int32)
    _readonly(vertices, faces)
    return vertices, faces


@solid("pyramid", base="x y z", side="s", height="h")
def pyramid(base: Sequence[float], side: float, height: float) -> TriMesh:
    """Square pyramid: base of ``side`` centred at ``base`` in the x–z plane, apex +y by ``height``.

    6 triangles (4 sides, 2 for the base), no vertex shared between faces (hard edges).
    """
    vertices, faces = _unit_pyramid()
    return _place(vertices, faces, (side, height, side), base)


# --- Cylinder and cone (smooth sides, hard rims) ------------------------------------------------


def _ring(steps: int, y: float) -> np.ndarray:
    """``(steps, 3)`` unit circle at height y, counter-clockwise seen from +y: x = cos, z = −sin."""
    phi = 2.0 * math.pi * np.arange(steps, dtype=np.float64) / steps
    return np.stack([np.cos(phi), np.full(steps, y), -np.sin(phi)], -1)


def _cap_faces(centre: int, first: int, steps: int, up: bool) -> np.ndarray:
    """Fan ``(steps, 3)`` from vertex ``centre`` over the ring starting at vertex ``first``."""
    j = np.arange(steps)
    ring_j, ring_next = first + j, first + (j + 1) % steps
    cols = (ring_j, ring_next) if up else (ring_next, ring_j)
    return np.stack([np.full(steps, centre), *cols], -1)


def _unit_cylinder(steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Radius 1, y from 0 to 1: side rings (2 steps), then each cap's centre and own ring."""
    bottom, top = _ring(steps, 0.0), _ring(steps, 1.0)
    vertices = np.concatenate([bottom, top, [[0.0, 0.0, 0.0]], bottom, [[0.0, 1.0, 0.0]], top])
    j = np.arange(steps)
    a, b = j, (j + 1) % steps  # bottom ring j, j + 1
    c, d = b + steps, a + steps  # top ring j + 1, j
    sides = np.concatenate([np.stack([a, b, c], -1), np.stack([a, c, d], -1)])
    caps = [_cap_faces(2 * steps, 2 * steps + 1, steps, up=False),
            _cap_faces(3 * steps + 1, 3 * steps + 2, steps, up=True)]
    faces = np.concatenate([sides, *caps]).astype(np.int32)
    _readonly(vertices, faces)
    return vertices, faces


@solid("cylinder", base="x y z", radius="r", height="h")
def cylinder(base: Sequence[float], radius: float, height: float,
             steps: int = DEFAULT_STEPS) -> TriMesh:
    """Cylinder with base centre ``base``, axis +y by ``height``; 4 · steps triangles.

    The side shares its vertices (smooth); each cap has its own ring (a hard rim).
    """
    vertices, faces = _unit_cylinder(_check_steps(steps))
    return _place(vertices, faces, (radius, height, radius), base)


def _unit_cone(steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Radius 1 at y = 0, apex (0, 1, 0): side ring, apex, then the base's centre and own ring."""
    ring = _ring(steps, 0.0)
    vertices = np.concatenate([ring, [[0.0, 1.0, 0.0]], [[0.0, 0.0, 0.0]], ring])
    j = np.arange(steps)
    sides = np.stack([j, (j + 1) % steps, np.full(steps, steps)], -1)
    faces = np.concatenate([sides, _cap_faces(steps + 1, steps + 2, steps, up=False)])
    faces = faces.astype(np.int32)
    _readonly(vertices, faces)
    return vertices, faces


@solid("cone", base="x y z", radius="r", height="h")
def cone(base: Sequence[float], radius: float, height: float,
         steps: int = DEFAULT_STEPS) -> TriMesh:
    """Cone with base centre ``base``, apex +y by ``height``; 2 · steps triangles.

    The side shares its ring and its single apex vertex (smooth); the base has its own ring.
    """
    vertices, faces = _unit_cone(_check_steps(steps))
    return _place(vertices, faces, (radius, height, radius), base)
