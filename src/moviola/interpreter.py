"""The interpreter: runs a program's operations for one frame.

Input: a ``Program``, the frame's knob values, a ``Renderer``, the tessellation step count
and the render's ``Assets`` (the mesh and image files, loaded by their contents).
Knows: the coordinate stack, saved coordinate systems, the current shading mode, how each op
becomes world-space geometry (generate in object space, multiply by the stack top; a
``texture`` is its four corners as two triangles with the image's ``Skin``; a mesh takes its
file's skin unless a constants name was given). A legacy
program (the earlier assignments' one global matrix) sends transforms and shapes to a
``Picture`` instead, which draws its list at ``save``/``display`` and at the end.
Output: calls on the renderer, and the list of outputs (save/display) the frame asked for;
given ``on_op``, it is called with each op and the frame's state before the op runs (what a
pipeline view or a pick needs to know of the op that draws: ``moviola.teach``).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np

from moviola.assets import Asset
from moviola.geometry import curves, solids, textures, transforms
from moviola.picture import Picture
from moviola.program import ops
from moviola.record import Record, record
from moviola.render.rasterizer import Renderer

WHITE = np.array([255, 255, 255], dtype=np.uint8)


@record
class OutputRequest(Record):
    """A ``save`` or a ``display``, with the image as it was when the op ran."""

    op: ops.Save | ops.Display
    image: np.ndarray


@dataclass
class FrameState:
    """Everything that changes while one frame's ops run; fresh for every frame."""

    knobs: dict[str, float]
    stack: transforms.CoordinateStack = field(default_factory=transforms.CoordinateStack)
    coord_systems: dict[str, np.ndarray] = field(default_factory=dict)
    shading: ops.ShadingMode = "flat"
    outputs: list[OutputRequest] = field(default_factory=list)
    picture: Picture | None = None  # a legacy program's matrix and list


class Interpreter:
    """Executes ops against a renderer. One instance may run many frames (state is per call)."""

    def __init__(self, renderer: Renderer, steps: int, assets: Mapping[str, Asset] | None = None,
                 on_op: Callable[[ops.Op, FrameState], None] | None = None) -> None:
        self.renderer = renderer
        self.on_op = on_op
        self.steps = steps
        self.assets = {} if assets is None else assets
        self._dispatch: dict[type, Callable[[Any, FrameState], None]] = {
            ops.Push: lambda op, st: st.stack.push(),
            ops.Pop: lambda op, st: st.stack.pop(),
            ops.Move: self._move,
            ops.Scale: self._scale,
            ops.Rotate: self._rotate,
            ops.SaveCoordSystem: self._save_coords,
            ops.SetShading: self._set_shading,
            ops.Save: self._output,
            ops.Display: self._output,
            ops.Ident: self._ident,
            ops.Apply: self._apply,
            ops.Clear: self._clear,
            ops.Line: self._line,
            ops.Circle: self._curve,
            ops.Hermite: self._curve,
            ops.Bezier: self._curve,
            ops.QBezier: self._curve,
            ops.Texture: self._texture,
        }
        for solid in ops.SOLIDS:
            self._dispatch[solid] = self._solid

    def run(self, program: ops.Program, knobs: dict[str, float]) -> list[OutputRequest]:
        state = FrameState(knobs=knobs, picture=Picture() if program.legacy else None)
        on_op = self.on_op
        if on_op is None:  # the loop of every render: nothing more in it
            for op in program.ops:
                self._dispatch[type(op)](op, state)
        else:
            for op in program.ops:
                on_op(op, state)
                self._dispatch[type(op)](op, state)
        if state.picture is not None:  # the frame's image is the list as it ends
            state.picture.draw_on(self.renderer)
        return state.outputs

    # --- transforms ---------------------------------------------------------------------------

    @staticmethod
    def _factor(knob: str | None, state: FrameState) -> float:
        return 1.0 if knob is None else state.knobs.get(knob, 0.0)

    @staticmethod
    def _transform(matrix: np.ndarray, state: FrameState) -> None:
        if state.picture is not None:
            state.picture.compose(matrix)  # T ← M·T
        else:
            state.stack.apply(matrix)  # top ← top·M

    def _move(self, op: ops.Move, state: FrameState) -> None:
        k = self._factor(op.knob, state)
        self._transform(transforms.translate(*(k * v for v in op.offset)), state)

    def _scale(self, op: ops.Scale, state: FrameState) -> None:
        k = self._factor(op.knob, state)
        self._transform(transforms.scale(*(k * v for v in op.factors)), state)

    def _rotate(self, op: ops.Rotate, state: FrameState) -> None:
        k = self._factor(op.knob, state)
        self._transform(transforms.rotate(op.axis, k * op.degrees), state)

    # Ident and Apply only occur in legacy programs (the analyzer's rule); elsewhere no-ops.
    @staticmethod
    def _ident(op: ops.Ident, state: FrameState) -> None:
        if state.picture is not None:
            state.picture.ident()

    @staticmethod
    def _apply(op: ops.Apply, state: FrameState) -> None:
        if state.picture is not None:
            state.picture.apply()

    def _clear(self, op: ops.Clear, state: FrameState) -> None:
        if state.picture is not None:
            state.picture.clear()
        else:
            self.renderer.clear()

    def _save_coords(self, op: ops.SaveCoordSystem, state: FrameState) -> None:
        state.coord_systems[op.name] = state.stack.top.copy()

    def _output(self, op: ops.Save | ops.Display, state: FrameState) -> None:
        if state.picture is not None:
            state.picture.draw_on(self.renderer)
        state.outputs.append(OutputRequest(op, self.renderer.snapshot()))

    def _set_shading(self, op: ops.SetShading, state: FrameState) -> None:
        state.shading = op.mode

    def _matrix(self, coords: str | None, state: FrameState) -> np.ndarray:
        if coords is None:
            return state.stack.top
        return state.coord_systems[coords]

    # --- drawing ------------------------------------------------------------------------------

    def _target(self, state: FrameState) -> Renderer | Picture:
        """Where shapes go: drawn at once, or listed by a legacy program (its stack top stays
        the identity, so they are listed in world coordinates as written)."""
        return self.renderer if state.picture is None else state.picture

    def _solid(self, op: ops.Solid | ops.Mesh, state: FrameState) -> None:
        mesh = self._object_mesh(op)
        matrix = self._matrix(op.coords, state)
        vertices_world = transforms.apply(matrix, mesh.vertices)
        skin = None
        if isinstance(op, ops.Mesh) and op.file_materials:
            skin = self.assets[op.path].skin
        self._target(state).draw_mesh(vertices_world, mesh.faces, op.material, state.shading,
                                      skin)

    def _texture(self, op: ops.Texture, state: FrameState) -> None:
        texture = cast(textures.Texture, self.assets[op.path].texture)  # preflight loaded it
        corners_world = transforms.apply(state.stack.top, np.array(op.corners))
        self._target(state).draw_mesh(corners_world, textures.QUAD_FACES, ops.DEFAULT_MATERIAL,
                                      state.shading, textures.quad_skin(texture))

    def _line(self, op: ops.Line, state: FrameState) -> None:
        start = transforms.apply(self._matrix(op.start_coords, state), np.array([op.start]))
        end = transforms.apply(self._matrix(op.end_coords, state), np.array([op.end]))
        self._target(state).draw_edges(np.stack([start, end], axis=1), WHITE)

    def _curve(self, op: ops.Circle | ops.Hermite | ops.Bezier | ops.QBezier,
               state: FrameState) -> None:
        edges_object = _curve_edges(op, self.steps)
        self._target(state).draw_edges(transforms.apply(state.stack.top, edges_object), WHITE)

    def _object_mesh(self, op: ops.Solid | ops.Mesh) -> solids.TriMesh:
        """The solid of ``op`` in object space (before the stack top is applied)."""
        if isinstance(op, ops.Mesh):
            return cast(solids.TriMesh, self.assets[op.path].mesh)  # preflight loaded it
        return solid_mesh(op, self.steps)


@functools.lru_cache(maxsize=64)
def solid_mesh(op: ops.Solid, steps: int) -> solids.TriMesh:
    """The solid of ``op`` in object space, made once per process, not once per frame (an
    animation draws the same solids every frame; only the matrices change: the "solids
    tessellated once" device of ``benchmarks/README.md``). The mesh is shared, so its arrays
    are read-only."""
    mesh = solids.SOLIDS[op.kind].mesh(op.numbers, steps)
    mesh.vertices.flags.writeable = False
    return mesh


def _curve_edges(op: ops.Circle | ops.Hermite | ops.Bezier | ops.QBezier, steps: int
                 ) -> np.ndarray:
    """(n, 2, 3) segments of a curve in object space."""
    if isinstance(op, ops.Circle):
        return curves.circle(op.center, op.radius, steps)
    if isinstance(op, ops.Hermite):
        return curves.hermite(op.p0, op.p1, op.r0, op.r1, steps)
    if isinstance(op, ops.Bezier):
        return curves.bezier(op.p0, op.p1, op.p2, op.p3, steps)
    return curves.qbezier(op.p0, op.p1, op.p2, steps)
