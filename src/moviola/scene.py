"""An immediate-mode scene API: draw from Python with the same engine that runs MDL scripts.

Input: method calls in MDL's order and vocabulary (``push``, ``move``, ``sphere``, …), with the
numbers of each MDL command as positional arguments.
Knows: how each call becomes one op of a ``moviola.program.ops.Program`` (the compiler's output
format), the argument checks the MDL analyzer would make, and the coordinate stack as a
``with`` block. It draws nothing itself: ``image()`` renders the program with
``moviola.api.render_program``, so a ``Scene`` and the equivalent MDL script give the same bytes.
Output: the ``Program`` (``program()``), the image as ``(H, W, 3) uint8`` (row 0 the top row),
a file (``save``), or a PNG for a notebook (``_repr_png_``).

    >>> scene = Scene(200, 200, shading="phong", steps=40)
    >>> with scene.push():
    ...     scene.move(100, 100, 0)
    ...     scene.sphere(0, 0, 0, 60)
    >>> scene.image().shape
    (200, 200, 3)
"""

from __future__ import annotations

import math
from numbers import Real
from pathlib import Path
from types import TracebackType

import numpy as np

from moviola.geometry import transforms
from moviola.geometry.solids import SOLIDS
from moviola.program import ops
from moviola.settings import (
    DEFAULT_HEIGHT,
    DEFAULT_STEPS,
    DEFAULT_STILL_SUFFIX,
    DEFAULT_WIDTH,
    MESH_FORMATS,
    MIN_STEPS,
    TEXTURE_FORMATS,
    Limits,
)

AXES = ("x", "y", "z")
MaterialRef = ops.Material | str | None


def _number(value: object, what: str) -> float:
    """``value`` as a finite float, or a ValueError naming the argument."""
    if isinstance(value, bool) or not isinstance(value, Real | np.number):
        raise ValueError(f"{what} must be a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"{what} must be finite, got {number}")
    return number


def _positive(value: object, what: str) -> float:
    number = _number(value, what)
    if number <= 0:
        raise ValueError(f"{what} must be positive, got {number:g}")
    return number


def _triple(values: object, what: str, low: float | None = None,
            high: float | None = None) -> ops.Vec3:
    """Three finite numbers, each within [low, high] when those are given."""
    if isinstance(values, str) or not hasattr(values, "__len__") or len(values) != 3:
        raise ValueError(f"{what} must be three numbers, got {values!r}")
    x, y, z = (_number(v, what) for v in values)  # type: ignore[attr-defined]
    for v in (x, y, z):
        if (low is not None and v < low) or (high is not None and v > high):
            raise ValueError(f"{what} values must lie in [{low:g}, {high:g}], got {values!r}")
    return (x, y, z)


def _integer(value: object, what: str, low: int, high: int) -> int:
    number = _number(value, what)
    if not number.is_integer() or not low <= number <= high:
        raise ValueError(f"{what} must be a whole number from {low} to {high}, got {value!r}")
    return int(number)


class Scene:
    """A still scene built call by call; every call appends one op (see ``docs/api.md``).

    ``width`` × ``height`` is the canvas (MDL ``screen``), ``shading`` the starting shading mode
    (MDL ``shading``), ``steps`` the tessellation of spheres, tori and curves (``--steps``).
    """

    def __init__(self, width: int = DEFAULT_WIDTH, height: int = DEFAULT_HEIGHT, *,
                 shading: str = "flat", steps: int = DEFAULT_STEPS) -> None:
        limits = Limits()
        self.width = _integer(width, "width", 1, limits.max_pixels)
        self.height = _integer(height, "height", 1, limits.max_pixels)
        if self.width * self.height > limits.max_pixels:
            raise ValueError(f"canvas {self.width}x{self.height} is larger than the limit of "
                             f"{limits.max_pixels} pixels")
        self.steps = _integer(steps, "steps", MIN_STEPS, limits.max_steps)
        self._ops: list[ops.Op] = []
        self._materials: dict[str, ops.Material] = {}
        self._lights: dict[str, ops.Light] = {}
        self._ambient: ops.Vec3 = ops.DEFAULT_AMBIENT
        self._camera: ops.Camera | None = None
        self._stack = transforms.CoordinateStack()
        self._coord_systems: set[str] = set()
        self._cached: tuple[int, np.ndarray] | None = None
        if shading != "flat":
            self.shading(shading)

    # --- materials, lights, view --------------------------------------------------------------

    def material(self, name: str, ka: object = (0.2, 0.2, 0.2), kd: object = (0.5, 0.5, 0.5),
                 ks: object = (0.5, 0.5, 0.5)) -> ops.Material:
        """Define reflection coefficients (r, g, b) for ambient, diffuse and specular light.

        MDL: ``constants NAME kar kdr ksr kag kdg ksg kab kdb ksb`` (grouped by channel there).
        Returns the material; pass it (or its name) as ``material=`` to a solid.
        """
        if not isinstance(name, str) or not name:
            raise ValueError(f"a material needs a name, got {name!r}")
        found = ops.Material(name, _triple(ka, "ka", 0), _triple(kd, "kd", 0),
                             _triple(ks, "ks", 0))
        self._materials[name] = found
        return found

    def light(self, name: str, direction: object = (0.5, 0.75, 1),
              color: object = (255, 255, 255)) -> ops.Light:
        """A directional light towards ``direction`` (normalised) with colour 0–255.

        MDL: ``light NAME X Y Z R G B``. A light of the same name replaces the earlier one; with no
        light at all the scene has MDL's default white light from (0.5, 0.75, 1).
        """
        if not isinstance(name, str) or not name:
            raise ValueError(f"a light needs a name, got {name!r}")
        d = _triple(direction, "light direction")
        unit = ops.unit_direction(d)
        if unit is None:
            raise ValueError("light direction is (0, 0, 0); a light needs a direction")
        found = ops.Light(name, unit, _triple(color, "light color", 0, 255))
        self._lights.pop(name, None)  # a replaced light moves to the end, as in MDL
        self._lights[name] = found
        self._changed()
        return found

    def ambient(self, r: float, g: float, b: float) -> None:
        """Ambient light colour (MDL ``ambient R G B``; default 50 50 50)."""
        self._ambient = _triple((r, g, b), "ambient", 0, 255)
        self._changed()

    def shading(self, mode: str) -> None:
        """Shading from here on: wireframe, flat, gouraud, phong or raytrace (MDL ``shading``;
        raytrace ray traces the whole picture)."""
        key = mode.lower() if isinstance(mode, str) else mode
        known = next((m for m in ops.SHADING_MODES if m == key), None)
        if known is None:
            raise ValueError(f"unknown shading mode {mode!r}; use wireframe, flat, gouraud, "
                             "phong or raytrace")
        self._append(ops.SetShading(known))

    def camera(self, eye: object, aim: object, focal: float | None = None) -> None:
        """Perspective view from ``eye`` towards ``aim`` (MDL ``camera`` and ``focal``)."""
        e, a = _triple(eye, "camera eye"), _triple(aim, "camera aim")
        if e == a:
            raise ValueError("camera eye and aim are the same point; the view has no direction")
        length = math.dist(e, a) if focal is None else _positive(focal, "focal")
        self._camera = ops.Camera(e, a, length)
        self._changed()

    # --- the coordinate stack -----------------------------------------------------------------

    def push(self) -> _Pushed:
        """Push a copy of the stack top (MDL ``push``), now.

        Use it as ``with scene.push():`` and the block pops it on the way out; a bare
        ``scene.push()`` needs a ``scene.pop()`` later, as in MDL.
        """
        self._stack.push()
        self._append(ops.Push())
        return _Pushed(self, self._stack.depth)

    def pop(self) -> None:
        """Remove the stack top (MDL ``pop``); the last matrix cannot be popped."""
        if self._stack.depth == 1:
            raise ValueError("pop on the last matrix: the stack has nothing to pop")
        self._stack.pop()
        self._append(ops.Pop())

    def move(self, x: float, y: float, z: float) -> None:
        """Translate later geometry by (x, y, z) (MDL ``move``)."""
        offset = _triple((x, y, z), "move")
        self._stack.apply(transforms.translate(*offset))
        self._append(ops.Move(offset))

    def scale(self, x: float, y: float, z: float) -> None:
        """Scale later geometry by (x, y, z) (MDL ``scale``)."""
        factors = _triple((x, y, z), "scale")
        self._stack.apply(transforms.scale(*factors))
        self._append(ops.Scale(factors))

    def rotate(self, axis: str, degrees: float) -> None:
        """Rotate later geometry about the x, y or z axis (MDL ``rotate``)."""
        key = axis.lower() if isinstance(axis, str) else axis
        if key not in AXES:
            raise ValueError(f"rotate axis must be 'x', 'y' or 'z', got {axis!r}")
        angle = _number(degrees, "rotate degrees")
        name: ops.Axis = "x" if key == "x" else "y" if key == "y" else "z"
        self._stack.apply(transforms.rotate(name, angle))
        self._append(ops.Rotate(name, angle))

    def save_coord_system(self, name: str) -> None:
        """Remember the stack top as ``name``; solids can then use ``coords=name``."""
        if not isinstance(name, str) or not name:
            raise ValueError(f"a coordinate system needs a name, got {name!r}")
        self._coord_systems.add(name)
        self._append(ops.SaveCoordSystem(name))

    @property
    def depth(self) -> int:
        """How many matrices are on the coordinate stack (1 when fresh)."""
        return self._stack.depth

    @property
    def transform(self) -> np.ndarray:
        """The stack top, a read-only ``(4, 4)`` matrix acting on column vectors."""
        return self._stack.top

    # --- solids -------------------------------------------------------------------------------

    def solid(self, kind: str, *numbers: float, material: MaterialRef = None,
              coords: str | None = None) -> None:
        """The MDL solid ``kind`` (``sphere``, ``box``, … any of ``geometry.solids.SOLIDS``)
        with its numbers in MDL's order; its sizes must be positive."""
        found = SOLIDS.get(kind)
        if found is None:
            raise ValueError(f"unknown solid {kind!r}; the solids are {', '.join(SOLIDS)}")
        if len(numbers) != found.count:
            raise TypeError(f"{kind} takes {found.count} numbers ({found.numbers}), "
                            f"got {len(numbers)}")
        checked = tuple(
            _number(v, f"{kind} {name}") if point else _positive(v, f"{kind} {label}")
            for (name, label, point), v in zip(found.labels, numbers, strict=True))
        self._append(ops.Solid(kind, self._material(material), checked, self._coords(coords)))

    # The solids by name, as MDL writes them (any other: ``solid``).

    def sphere(self, x: float, y: float, z: float, r: float, *, material: MaterialRef = None,
               coords: str | None = None) -> None:
        """A sphere of radius ``r`` centred at (x, y, z) (MDL ``sphere``)."""
        self.solid("sphere", x, y, z, r, material=material, coords=coords)

    def torus(self, x: float, y: float, z: float, r0: float, r1: float, *,
              material: MaterialRef = None, coords: str | None = None) -> None:
        """A torus: ``r0`` the tube radius, ``r1`` the ring radius, ring in the x–z plane."""
        self.solid("torus", x, y, z, r0, r1, material=material, coords=coords)

    def box(self, x: float, y: float, z: float, w: float, h: float, d: float, *,
            material: MaterialRef = None, coords: str | None = None) -> None:
        """A box from its left-top-front corner (x, y, z): +x by w, −y by h, −z by d."""
        self.solid("box", x, y, z, w, h, d, material=material, coords=coords)

    def cylinder(self, x: float, y: float, z: float, r: float, h: float, *,
                 material: MaterialRef = None, coords: str | None = None) -> None:
        """A cylinder: base centred at (x, y, z), axis +y by ``h``."""
        self.solid("cylinder", x, y, z, r, h, material=material, coords=coords)

    def cone(self, x: float, y: float, z: float, r: float, h: float, *,
             material: MaterialRef = None, coords: str | None = None) -> None:
        """A cone: base centred at (x, y, z), apex +y by ``h``."""
        self.solid("cone", x, y, z, r, h, material=material, coords=coords)

    def pyramid(self, x: float, y: float, z: float, s: float, h: float, *,
                material: MaterialRef = None, coords: str | None = None) -> None:
        """A pyramid: square base of side ``s`` centred at (x, y, z), apex +y by ``h``."""
        self.solid("pyramid", x, y, z, s, h, material=material, coords=coords)

    def mesh(self, path: str | Path, *, material: MaterialRef = None,
             coords: str | None = None) -> None:
        """A triangle mesh file (OBJ, STL, PLY, OFF; no extension means ``.obj``)."""
        file = Path(path)
        if not file.suffix:
            file = file.with_name(file.name + ".obj")
        if file.suffix.lower() not in MESH_FORMATS:
            raise ValueError(f"unsupported mesh file type {file.suffix!r}; use one of "
                             + ", ".join(MESH_FORMATS))
        if not file.is_file():
            raise ValueError(f"mesh file {str(file)!r} not found")
        self._append(ops.Mesh(self._material(material), str(file.resolve()),
                              self._coords(coords)))

    def texture(self, path: str | Path, p0: object, p1: object, p2: object, p3: object
                ) -> None:
        """The image ``path`` on the quadrilateral of four corners (x, y, z): its bottom-left
        at ``p0``, bottom-right at ``p1``, top-right at ``p2``, top-left at ``p3`` (MDL
        ``texture FILE x0 y0 z0 … x3 y3 z3``); lit with ka = kd = the image's colour."""
        file = Path(path)
        if file.suffix.lower() not in TEXTURE_FORMATS:
            raise ValueError(f"unsupported image file type {file.suffix!r}; use one of "
                             + ", ".join(TEXTURE_FORMATS))
        if not file.is_file():
            raise ValueError(f"image file {str(file)!r} not found")
        p = tuple(_triple(c, f"texture corner {i}") for i, c in enumerate((p0, p1, p2, p3)))
        self._append(ops.Texture(str(file.resolve()), (p[0], p[1], p[2], p[3])))

    # --- lines and curves (white) -------------------------------------------------------------

    def line(self, x0: float, y0: float, z0: float, x1: float, y1: float, z1: float, *,
             start_coords: str | None = None, end_coords: str | None = None) -> None:
        """A line from (x0, y0, z0) to (x1, y1, z1); each end may use its own coordinates."""
        self._append(ops.Line(_triple((x0, y0, z0), "line start"),
                              _triple((x1, y1, z1), "line end"),
                              self._coords(start_coords), self._coords(end_coords)))

    def circle(self, x: float, y: float, z: float, r: float) -> None:
        """A circle of radius ``r`` around (x, y, z) in the x–y plane."""
        self._append(ops.Circle(_triple((x, y, z), "circle centre"),
                                _positive(r, "circle radius")))

    def hermite(self, x0: float, y0: float, x1: float, y1: float,
                rx0: float, ry0: float, rx1: float, ry1: float) -> None:
        """A Hermite curve: endpoints, then the rates at the endpoints."""
        p = self._points("hermite", x0, y0, x1, y1, rx0, ry0, rx1, ry1)
        self._append(ops.Hermite(p[0], p[1], p[2], p[3]))

    def bezier(self, x0: float, y0: float, x1: float, y1: float,
               x2: float, y2: float, x3: float, y3: float) -> None:
        """A cubic Bézier curve: ends (x0, y0), (x3, y3), control points between."""
        p = self._points("bezier", x0, y0, x1, y1, x2, y2, x3, y3)
        self._append(ops.Bezier(p[0], p[1], p[2], p[3]))

    def qbezier(self, x0: float, y0: float, x1: float, y1: float, x2: float, y2: float
                ) -> None:
        """A quadratic Bézier curve: ends (x0, y0), (x2, y2), control point (x1, y1)."""
        p = self._points("qbezier", x0, y0, x1, y1, x2, y2)
        self._append(ops.QBezier(p[0], p[1], p[2]))

    # --- output -------------------------------------------------------------------------------

    def program(self) -> ops.Program:
        """The scene as a compiled program, exactly what the MDL compiler would produce."""
        return ops.Program(ops=tuple(self._ops), width=self.width, height=self.height,
                           lights=tuple(self._lights.values()) or (ops.DEFAULT_LIGHT,),
                           ambient=self._ambient, camera=self._camera)

    def image(self) -> np.ndarray:
        """Render everything drawn so far: ``(H, W, 3) uint8``, row 0 the top row."""
        if self._cached is None or self._cached[0] != len(self._ops):
            from moviola.api import render_program

            rendering = render_program(self.program(), steps=self.steps, workers=1)
            self._cached = (len(self._ops), rendering.image)
        return self._cached[1].copy()

    def save(self, path: str | Path) -> Path:
        """Write the image; the format follows the extension (``.png`` when there is none)."""
        from moviola.output.images import write_image

        return write_image(self.image(), path)

    def _repr_png_(self) -> bytes:
        from moviola.output.images import encode_still

        return encode_still(self.image(), DEFAULT_STILL_SUFFIX)

    # --- helpers ------------------------------------------------------------------------------

    def _append(self, op: ops.Op) -> None:
        self._ops.append(op)

    def _changed(self) -> None:
        """Lights, ambient and camera are not ops, so they must drop the cached image."""
        self._cached = None

    def _material(self, ref: MaterialRef) -> ops.Material:
        if ref is None:
            return ops.DEFAULT_MATERIAL
        if isinstance(ref, ops.Material):
            return ref
        if isinstance(ref, str) and ref in self._materials:
            return self._materials[ref]
        known = ", ".join(self._materials) or "none yet"
        raise ValueError(f"undefined material {ref!r} (defined: {known})")

    def _coords(self, name: str | None) -> str | None:
        if name is not None and name not in self._coord_systems:
            known = ", ".join(sorted(self._coord_systems)) or "none yet"
            raise ValueError(f"undefined coordinate system {name!r} (saved: {known})")
        return name

    @staticmethod
    def _points(what: str, *numbers: float) -> list[tuple[float, float]]:
        n = [_number(v, f"{what} argument {i + 1}") for i, v in enumerate(numbers)]
        return [(n[i], n[i + 1]) for i in range(0, len(n), 2)]


class _Pushed:
    """What ``Scene.push`` returns: leaving its ``with`` block pops the matrix it pushed."""

    def __init__(self, scene: Scene, depth: int) -> None:
        self.scene = scene
        self.depth = depth

    def __enter__(self) -> Scene:
        return self.scene

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 trace: TracebackType | None) -> None:
        now = self.scene.depth
        if now == self.depth:
            self.scene.pop()
        elif kind is None:  # do not hide the exception that is already on its way out
            raise ValueError(f"unbalanced stack in 'with scene.push()': depth {self.depth} "
                             f"at the start of the block, {now} at the end")
