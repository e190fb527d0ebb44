"""Picking: what drew a pixel — the command, its source line, the depth, the normal, the colour
and the coordinate system in force.

Input: a compiled ``Program``, the ``RenderSettings`` and ``Assets`` of its render, a frame
number, the frame's picture and a pixel (``x`` the column from the left, ``y`` the row from the
top: ``image[y, x]``).
Knows: how to draw the frame again in the lines view (``views.LinesView``: the id of the
command at every pixel, beside the z-buffer), recording as each command draws its mesh in
screen and view space, its shading mode and the coordinate system in force (the one the
command names, else the stack top; a legacy script's global matrix). From those, the
triangle under the pixel's centre and the normal the pixel was shaded with: the face normal
in flat shading, the vertex normals interpolated in Gouraud and Phong (view space: x right,
y up, z towards the viewer). Nothing of this is made until a pixel is picked; a frame is
drawn once for all the picks in it (``Picker`` keeps it).
Output: ``Pick``, or None for a pixel that no command drew.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from moviola import engine
from moviola.assets import Assets
from moviola.interpreter import Interpreter
from moviola.program import ops
from moviola.program.ops import Material, ShadingMode
from moviola.render import camera, lighting, views
from moviola.render.canvas import Canvas
from moviola.render.rasterizer import ViewMesh
from moviola.settings import RenderSettings
from moviola.source_map import SourceMap
from moviola.teach.excerpts import excerpts


@dataclass(frozen=True, eq=False)
class Pick:
    """What drew pixel (``x``, ``y``) of frame ``frame``.

    ``line``/``column``: where the command is in ``file`` (None for a program made without a
    source); ``text``: the command as written, when the source is known; ``command``: its
    keyword;
    ``depth``: the pixel's z-buffer value (world z in the default view, larger is nearer;
    1 / distance from the eye with a camera); ``normal``: the unit normal it was shaded with,
    in view space (None for lines, curves and wireframes); ``color``: the pixel's colour in
    the picture; ``coords``: the coordinate system the command was drawn in (its name, or
    ``"stack top"``, or ``"global matrix"`` in a legacy script) and ``matrix`` (4, 4) its value;
    ``shading``: the shading mode in force.
    """

    x: int
    y: int
    frame: int
    command: str
    line: int | None
    column: int | None
    file: str | None
    text: str | None
    depth: float
    normal: tuple[float, float, float] | None
    color: tuple[int, int, int]
    coords: str
    matrix: np.ndarray
    shading: ShadingMode

    def as_dict(self) -> dict[str, object]:
        """Plain values (lists for the matrix), for JSON."""
        return {"x": self.x, "y": self.y, "frame": self.frame, "command": self.command,
                "line": self.line, "column": self.column, "file": self.file,
                "text": self.text, "depth": self.depth,
                "normal": list(self.normal) if self.normal is not None else None,
                "color": list(self.color), "coords": self.coords,
                "matrix": self.matrix.tolist(), "shading": self.shading}


@dataclass
class Drawn:
    """One drawing command as it drew: its mesh (None for edges), shading, coordinates."""

    coords: str
    matrix: np.ndarray
    shading: ShadingMode
    mesh: ViewMesh | None = None


class Recorder(views.LinesView):
    """The lines view, keeping for each command id what ``Drawn`` holds."""

    def __init__(self, canvas: Canvas, view: camera.View, lights: lighting.LightingScene,
                 source: SourceMap | None) -> None:
        super().__init__(canvas, view, lights, source)
        self.drawn: dict[int, Drawn] = {}

    def at(self, op: ops.Op, state: views.FrameState) -> None:
        super().at(op, state)
        if isinstance(op, views.DRAWING):
            self.drawn[len(self.drawing)] = Drawn(*_coords(op, state), state.shading)

    def fill(self, mode: ShadingMode, canvas: Canvas, mesh: ViewMesh,
             scene: lighting.LightingScene, material: Material, counts: np.ndarray) -> int:
        drawn = self.drawn.get(int(views.decode_ids(self._rgb)))
        if drawn is not None and mode != "wireframe":
            drawn.mesh = mesh
        return super().fill(mode, canvas, mesh, scene, material, counts)


def _coords(op: ops.Op, state: views.FrameState) -> tuple[str, np.ndarray]:
    """The coordinate system ``op`` is drawn in: its name and matrix."""
    picture = state.picture
    if picture is not None:
        return "global matrix", np.array(picture.transform)
    name = op.start_coords if isinstance(op, ops.Line) else getattr(op, "coords", None)
    if name is not None and name in state.coord_systems:
        return name, state.coord_systems[name].copy()
    return "stack top", state.stack.top.copy()


@dataclass(frozen=True, eq=False)
class PickFrame:
    """A frame drawn for picking: ``ids (H, W)`` (0: nothing), ``zbuf (H, W)``, the drawing
    ops (id k is ``drawing[k - 1]``), what each drew and its text (if the source is known)."""

    index: int
    ids: np.ndarray
    zbuf: np.ndarray
    drawing: list[ops.Op]
    drawn: dict[int, Drawn]
    texts: dict[int, str] = field(default_factory=dict)  # by id
    source: SourceMap | None = None  # where the ops' positions are


def draw_for_picking(program: ops.Program, index: int, settings: RenderSettings,
                     assets: Assets, source: str | None = None) -> PickFrame:
    """Frame ``index`` drawn in the lines view, as ``engine.draw`` draws it; ``source``: the
    script's text, for the commands' texts."""
    width, height = settings.canvas(program)
    canvas = Canvas(width, height, settings.background)
    recorder = Recorder(canvas, engine.view_of(program, width, height),
                        engine.lights_of(program), program.source)
    interpreter = Interpreter(recorder, settings.steps, assets, on_op=recorder.at)
    with np.errstate(all="ignore"):
        interpreter.run(program, program.knobs.at(index))
        ids = recorder.finished_ids()
    texts: dict[int, str] = {}
    if source is not None:
        by_op = excerpts(source, program)
        place = {id(op): k for k, op in enumerate(program.ops)}
        texts = {k: by_op[place[id(op)]] for k, op in enumerate(recorder.drawing, 1)
                 if place.get(id(op)) in by_op}
    return PickFrame(index, ids, canvas.zbuf, recorder.drawing, recorder.drawn, texts,
                     program.source)


def _triangle(mesh: ViewMesh, px: float, py: float, z: float
              ) -> tuple[np.ndarray, np.ndarray]:
    """The front face of ``mesh`` (its three vertex indices) under screen point (px, py)
    whose depth there is nearest ``z``, and its barycentric weights there; where none
    contains the point (a pixel at an edge), the one it is least outside."""
    faces = views.valid_faces(mesh)
    tri = mesh.screen[faces]
    a, b, c = tri[:, 0, :2], tri[:, 1, :2], tri[:, 2, :2]

    def cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]

    p = np.array([px, py])
    area = cross(b - a, c - a)
    front = area > 0
    safe = np.where(front, area, 1.0)
    w0, w1 = cross(b - p, c - p) / safe, cross(c - p, a - p) / safe
    w = np.stack([w0, w1, 1.0 - w0 - w1], axis=1)
    depth = (w * tri[:, :, 2]).sum(axis=1)
    outside = np.maximum(-w.min(axis=1), 0.0)
    score = np.where(front, outside * 1e6 + np.abs(depth - z), np.inf)
    k = int(np.argmin(score))
    return faces[k], w[k]


def _normal(drawn: Drawn, px: float, py: float, z: float) -> tuple[float, float, float] | None:
    mesh = drawn.mesh
    if mesh is None:
        return None
    if not views.valid_faces(mesh).size:
        return None
    face, weights = _triangle(mesh, px, py, z)
    if drawn.shading == "flat":
        n = views.face_normals(mesh.view, face[None, :])[0]
    else:
        n = weights @ mesh.vertex_normals()[face]
        length = float(np.sqrt(n @ n))
        n = n / length if length > 0 else np.array([0.0, 0.0, 1.0])
    return (float(n[0]), float(n[1]), float(n[2]))


def pick(frame: PickFrame, image: np.ndarray, x: int, y: int) -> Pick | None:
    """What drew pixel (``x``, ``y``) (``image[y, x]``) of ``frame``; ``image`` is the
    frame's picture (its colours)."""
    height, width = frame.ids.shape
    if not (0 <= x < width and 0 <= y < height):
        raise ValueError(f"pixel ({x}, {y}) is outside the {width}x{height} picture")
    k = int(frame.ids[y, x])
    if not 0 < k <= len(frame.drawing):
        return None
    op, drawn = frame.drawing[k - 1], frame.drawn[k]
    z = float(frame.zbuf[y, x])
    span = None if frame.source is None or op.span is None else frame.source.span(op.span)
    text = frame.texts.get(k)
    rgb = image[y, x]
    return Pick(x, y, frame.index, views.command_of(op),
                span.line if span else None, span.col if span else None,
                span.file if span else None, text, z,
                _normal(drawn, float(x), float(height - 1 - y), z),
                (int(rgb[0]), int(rgb[1]), int(rgb[2])), drawn.coords, drawn.matrix,
                drawn.shading)


@dataclass
class Picker:
    """Picks in the frames of one render: each frame is drawn for picking when first asked."""

    program: ops.Program
    settings: RenderSettings
    assets: Assets
    source: str | None = None
    frames: dict[int, PickFrame] = field(default_factory=dict)

    def pick(self, index: int, image: np.ndarray, x: int, y: int) -> Pick | None:
        if self.source is None and self.program.source_path is not None:
            try:  # the script as it is now: a pick quotes its line (the spans say which)
                self.source = Path(self.program.source_path).read_text("utf-8", "replace")
            except OSError:
                self.source = ""
        if index not in self.frames:
            self.frames.clear()  # one frame held at a time: an animation's are many
            settings = replace(self.settings, view="lines", write_files=False)
            self.frames[index] = draw_for_picking(self.program, index, settings,
                                                  self.assets, self.source)
        return pick(self.frames[index], image, x, y)
