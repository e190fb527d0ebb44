"""Pipeline views: a frame drawn to show one stage of the pipeline instead of its picture.

Input: the interpreter's calls (meshes and edges in world space, as the rasterizer gets them),
the op about to run and the frame's state (``at``, called by the interpreter before each op),
the canvas, the view and the lights.
Knows: what each view (``settings.VIEWS``) shows —

- ``depth``: the z-buffer as grey, the nearest drawn pixel 255 and the farthest ``FAR_GREY``,
  linear in z (in a perspective view, in the distance from the eye); the background black;
- ``normals``: the normal each pixel was shaded with, in view space (x right, y up, z towards
  the viewer), as RGB = (n + 1) / 2 · 255: a flat face its face normal, Gouraud and Phong the
  vertex normals interpolated across the face;
- ``culling``: the picture, with the back faces that culling skips drawn in ``CULLED_RGB``
  (through the z-buffer, so only where nothing nearer covers them);
- ``edges``: the picture with the edges of its front faces over it in ``EDGE_RGB``, where they
  are visible (within a small depth of the surface shown);
- ``lines``: each pixel in the colour of the source line whose command drew it, with a legend.

Each view draws with the rasterizer's own fills (normals are colours through the Gouraud
fill, a command's pixels one colour: fills of their own; back faces re-wound and filled in one
colour before a mesh is drawn, edges drawn with the wireframe fill once the picture is done:
around the rasterizer's own drawing), at one sample a pixel: ``--aa`` is not applied, and a
ray traced frame shows the triangles the tracer would trace.
Output: the view's picture on the canvas at ``finish`` (a copy at ``snapshot``); the lines
view also keeps which command drew each pixel (``ids``: ``drawing[id - 1]``, 0 none).
"""

from __future__ import annotations

import colorsys
import functools
from typing import Protocol

import numpy as np

from moviola.geometry.textures import Skin
from moviola.program import ops
from moviola.program.ops import Material, ShadingMode
from moviola.render import camera, lighting, primitives
from moviola.render.canvas import Canvas
from moviola.render.lettering import draw_legend
from moviola.render.rasterizer import FILLS, Rasterizer, ViewMesh
from moviola.source_map import SourceMap

FAR_GREY = 48  # the farthest drawn pixel of the depth view: darker than all else, not black
CULLED_RGB = np.array([255, 0, 255], dtype=np.uint8)  # magenta: no lit surface has it
EDGE_RGB = np.array([255, 255, 0], dtype=np.uint8)
# An edge shows where it lies this close to the surface drawn at its pixel: the line's z and
# the fill's z at a pixel differ by up to half a pixel's rise of the face.
EDGE_DEPTH = 4.0  # screen z units (world units times the framing's scale), orthographic
EDGE_DEPTH_SHARE = 0.02  # of the distance from the eye, in a perspective view
DRAWING = ops.DRAWING


class Stack(Protocol):
    @property
    def top(self) -> np.ndarray: ...


class Listing(Protocol):
    """A legacy script's list and its global matrix (``moviola.picture.Picture``)."""

    @property
    def transform(self) -> np.ndarray: ...


class FrameState(Protocol):
    """What a view (or a pick) reads of the interpreter's state of the frame."""

    @property
    def picture(self) -> Listing | None: ...  # a legacy script's list (drawn at save)

    @property
    def shading(self) -> ShadingMode: ...

    @property
    def coord_systems(self) -> dict[str, np.ndarray]: ...

    @property
    def stack(self) -> Stack: ...


def command_of(op: ops.Op) -> str:
    """The MDL keyword of a drawing ``op``: ``sphere``, ``mesh``, ``line``, ``bezier`` …"""
    return op.kind if isinstance(op, ops.Solid) else type(op).__name__.lower()


def encode_normals(normals: np.ndarray) -> np.ndarray:
    """Unit ``normals (n, 3)`` as colours ``(n, 3) float64``, (n + 1) / 2 · 255, offset by
    half a level so that the fills' truncation rounds."""
    return (np.asarray(normals, dtype=np.float64) + 1.0) * 127.5 + 0.5


def decode_normals(rgb: np.ndarray) -> np.ndarray:
    """Colours of the normals view ``(..., 3) uint8`` -> the normals ``(..., 3)`` (to 1/255)."""
    return rgb.astype(np.float64) / 127.5 - 1.0


def face_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """``(F, 3)`` unit normals (p1 − p0) × (p2 − p0) of ``faces`` over ``vertices (V, 3)``,
    the normal flat shading lights; a degenerate face gets (0, 0, 1)."""
    tri = vertices[faces]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.sqrt((n * n).sum(axis=1))
    ok = length > 0
    n[ok] /= length[ok, None]
    n[~ok] = (0.0, 0.0, 1.0)
    return n


def valid_faces(mesh: ViewMesh) -> np.ndarray:
    """The faces of ``mesh`` whose indices are in range (the kernels skip the others)."""
    faces = mesh.faces
    return faces[((faces >= 0) & (faces < len(mesh.screen))).all(axis=1)]


def encode_ids(ids: np.ndarray) -> np.ndarray:
    """Command ids (1 to 2**24 − 1) as colours ``(..., 3) uint8``: red the low byte."""
    ids = np.asarray(ids, dtype=np.int64)
    return np.stack([ids & 255, (ids >> 8) & 255, (ids >> 16) & 255], axis=-1).astype(np.uint8)


def decode_ids(rgb: np.ndarray) -> np.ndarray:
    """Colours drawn by ``encode_ids`` -> the ids ``(...,) int64``."""
    c = rgb.astype(np.int64)
    return c[..., 0] | (c[..., 1] << 8) | (c[..., 2] << 16)


@functools.lru_cache(maxsize=4096)
def line_color(k: int) -> tuple[int, int, int]:
    """The colour of the ``k``-th source line that draws (0, 1, …): hues a golden angle
    apart, so neighbouring lines differ most; lightness alternates in fours."""
    hue = (k * 0.381966011250105) % 1.0
    value = (1.0, 0.8, 0.9, 0.7)[(k // 4) % 4]
    r, g, b = colorsys.hsv_to_rgb(hue, 0.7, value)
    return (int(r * 255), int(g * 255), int(b * 255))


class View(Rasterizer):
    """A rasterizer drawing a view: its fills are ``fill``'s, its picture ``shown``'s."""

    def __init__(self, canvas: Canvas, view: camera.View, lights: lighting.LightingScene,
                 source: SourceMap | None) -> None:
        fills = {mode: functools.partial(self.fill, mode) for mode in ops.SHADING_MODES}
        super().__init__(canvas, view, lights, fills=fills)
        self.source = source  # where the ops' positions are (None: a program built in Python)

    def at(self, op: ops.Op, state: FrameState) -> None:
        """Called before each op of the frame runs."""

    def fill(self, mode: ShadingMode, canvas: Canvas, mesh: ViewMesh,
             scene: lighting.LightingScene, material: Material, counts: np.ndarray) -> int:
        return FILLS[mode](canvas, mesh, scene, material, counts)

    def shown(self, color: np.ndarray) -> np.ndarray:
        """The view's picture made from ``color`` (the canvas's, or a copy) and the z-buffer."""
        return color

    def _screen_mesh(self, vertices_world: np.ndarray, faces: np.ndarray) -> ViewMesh:
        """The mesh as the rasterizer fills it: in screen space, clipped at the near plane."""
        return self._to_screen(self._to_view(vertices_world), faces, faces)

    def snapshot(self) -> np.ndarray:
        return self.shown(self.canvas.color.copy())

    def finish(self) -> None:
        self.canvas.color[...] = self.shown(self.canvas.color)


class DepthView(View):
    def shown(self, color: np.ndarray) -> np.ndarray:
        zbuf = self.canvas.zbuf
        drawn = np.isfinite(zbuf)
        out = np.zeros_like(color)
        if not drawn.any():
            return out
        near = -1.0 / zbuf[drawn] if self.view.perspective else zbuf[drawn]  # larger: nearer
        lo, hi = float(near.min()), float(near.max())
        share = (near - lo) / (hi - lo) if hi > lo else np.ones_like(near)
        out[drawn] = (FAR_GREY + share * (255 - FAR_GREY)).astype(np.uint8)[:, None]
        return out


class NormalsView(View):
    def draw_mesh(self, vertices_world: np.ndarray, faces: np.ndarray, material: Material,
                  shading: ShadingMode, skin: Skin | None = None) -> None:
        # Without its skin: every face through this view's fill, textured or not.
        super().draw_mesh(vertices_world, faces, material, shading)

    def fill(self, mode: ShadingMode, canvas: Canvas, mesh: ViewMesh,
             scene: lighting.LightingScene, material: Material, counts: np.ndarray) -> int:
        if mode == "wireframe":
            return FILLS[mode](canvas, mesh, scene, material, counts)
        if mode == "flat":  # each face its own three vertices, all in its normal's colour
            faces = valid_faces(mesh)
            colors = np.repeat(encode_normals(face_normals(mesh.view, faces)), 3, axis=0)
            flat = np.arange(3 * len(faces), dtype=np.int32).reshape(-1, 3)
            return primitives.fill_gouraud(canvas, mesh.screen[faces].reshape(-1, 3), flat,
                                           colors, counts)
        return primitives.fill_gouraud(canvas, mesh.screen, mesh.faces,
                                       encode_normals(mesh.vertex_normals()), counts)


class CullingView(View):
    def draw_mesh(self, vertices_world: np.ndarray, faces: np.ndarray, material: Material,
                  shading: ShadingMode, skin: Skin | None = None) -> None:
        if len(faces):
            mesh = self._screen_mesh(vertices_world, faces)
            back = np.ascontiguousarray(mesh.faces[:, ::-1])  # re-wound: back faces face front
            uncounted = primitives.new_counts()  # the statistics stay the picture's
            if shading == "wireframe":
                primitives.draw_wireframe(self.canvas, mesh.screen, back, CULLED_RGB, uncounted)
            else:
                colors = np.broadcast_to(CULLED_RGB.astype(np.float64), mesh.screen.shape)
                primitives.fill_gouraud(self.canvas, mesh.screen, back, colors, uncounted)
        # The picture's faces after: at a shared edge the tie goes to them.
        super().draw_mesh(vertices_world, faces, material, shading, skin)


class EdgesView(View):
    def __init__(self, canvas: Canvas, view: camera.View, lights: lighting.LightingScene,
                 source: SourceMap | None) -> None:
        super().__init__(canvas, view, lights, source)
        self.meshes: list[tuple[np.ndarray, np.ndarray]] = []  # screen points, faces

    def draw_mesh(self, vertices_world: np.ndarray, faces: np.ndarray, material: Material,
                  shading: ShadingMode, skin: Skin | None = None) -> None:
        super().draw_mesh(vertices_world, faces, material, shading, skin)
        if shading != "wireframe" and len(faces):
            mesh = self._screen_mesh(vertices_world, faces)
            self.meshes.append((mesh.screen, mesh.faces))

    def clear(self) -> None:
        super().clear()
        self.meshes.clear()

    def shown(self, color: np.ndarray) -> np.ndarray:
        """The front faces' edges drawn over ``color`` through a z-buffer set back by the
        edge depth, so an edge shows on the surface it bounds and not through a nearer one."""
        zbuf = self.canvas.zbuf
        over = Canvas(self.canvas.width, self.canvas.height)
        over.color = color
        if self.view.perspective:  # z is 1 / distance
            over.zbuf = zbuf / (1.0 + EDGE_DEPTH_SHARE)
        else:
            over.zbuf = zbuf - EDGE_DEPTH * self.view.scale
        for screen, faces in self.meshes:
            primitives.draw_wireframe(over, screen, faces, EDGE_RGB)
        return color


class LinesView(View):
    """Draws each command's pixels in the colour of its id (its place among the frame's
    drawing ops, from 1), then shows each id in the colour of its source line."""

    def __init__(self, canvas: Canvas, view: camera.View, lights: lighting.LightingScene,
                 source: SourceMap | None) -> None:
        super().__init__(canvas, view, lights, source)
        self.drawing: list[ops.Op] = []  # the frame's drawing ops in order: op id k is [k - 1]
        self.ids: np.ndarray | None = None  # (H, W) int64, set by ``shown``
        self._now = 0  # the id of the op drawing now
        self._rgb = encode_ids(np.array(0))  # its colour
        self._legacy = False
        self._listed: list[int] = []  # a legacy script's list: the ids of its shapes in order
        self._next = 0  # the place in that list of the next shape drawn

    def at(self, op: ops.Op, state: FrameState) -> None:
        self._legacy = state.picture is not None
        if isinstance(op, ops.Clear) and self._legacy:
            self._listed.clear()
        if not isinstance(op, DRAWING):
            return
        self.drawing.append(op)
        if self._legacy:  # it is listed now, drawn at save, display and the frame's end
            self._listed.append(len(self.drawing))
        else:
            self._now = len(self.drawing)

    def clear(self) -> None:  # MDL's clear, or a legacy list about to be drawn again
        super().clear()
        self._next = 0

    def _color(self) -> np.ndarray:
        """The colour of the id of the shape drawn now (a legacy list's next)."""
        now = self._now
        if self._legacy:
            now = self._listed[self._next] if self._next < len(self._listed) else 0
            self._next += 1
        return encode_ids(np.array(now))

    def draw_mesh(self, vertices_world: np.ndarray, faces: np.ndarray, material: Material,
                  shading: ShadingMode, skin: Skin | None = None) -> None:
        self._rgb = self._color()
        # Without its skin: every face through this view's fill, textured or not.
        super().draw_mesh(vertices_world, faces, material, shading)

    def draw_edges(self, edges_world: np.ndarray, rgb: np.ndarray) -> None:
        super().draw_edges(edges_world, self._color())

    def fill(self, mode: ShadingMode, canvas: Canvas, mesh: ViewMesh,
             scene: lighting.LightingScene, material: Material, counts: np.ndarray) -> int:
        if mode == "wireframe":
            return primitives.draw_wireframe(canvas, mesh.screen, mesh.faces, self._rgb,
                                             counts)
        colors = np.broadcast_to(self._rgb.astype(np.float64), mesh.screen.shape)
        return primitives.fill_gouraud(canvas, mesh.screen, mesh.faces, colors, counts)

    def finished_ids(self) -> np.ndarray:
        """``finish``, then which command drew each pixel: ``(H, W) int64``."""
        self.finish()
        return self.ids if self.ids is not None else np.zeros(self.canvas.zbuf.shape, np.int64)

    def line_keys(self) -> list[int]:
        """Per id (from 1), the source line of its op (a negative number for an op with no
        place in a source)."""
        source = self.source
        return [source.line(op.span) if source is not None and op.span is not None else -k
                for k, op in enumerate(self.drawing, 1)]

    def shown(self, color: np.ndarray) -> np.ndarray:
        ids = decode_ids(color)
        ids[~np.isfinite(self.canvas.zbuf)] = 0  # the background, whatever its colour
        self.ids = ids
        keys = self.line_keys()
        order = {key: k for k, key in enumerate(dict.fromkeys(keys))}  # first drawn first
        table = np.array([self.canvas.background, *(line_color(order[key]) for key in keys)],
                         dtype=np.uint8)
        out = table[np.clip(ids, 0, len(keys))]
        commands: dict[int, dict[str, None]] = {}
        for key, op in zip(keys, self.drawing, strict=True):
            commands.setdefault(key, {})[command_of(op)] = None
        present = sorted({keys[i - 1] for i in np.unique(ids) if 0 < i <= len(keys)},
                         key=order.__getitem__)
        draw_legend(out, [(line_color(order[key]), _label(key, commands[key]))
                          for key in present], self.canvas.background)
        return out


def _label(key: int, commands: dict[str, None]) -> str:
    """``line 7: sphere`` (the commands of that line), ``#3: box`` for an op with no line."""
    where = f"line {key}" if key > 0 else f"#{-key}"
    return f"{where}: {', '.join(commands)}"


# Keyed by ``settings.VIEWS`` (tests/render/test_views.py checks they are the same names).
VIEW_CLASSES: dict[str, type[View]] = {"depth": DepthView, "normals": NormalsView,
                                       "culling": CullingView, "edges": EdgesView,
                                       "lines": LinesView}


def view_renderer(name: str, canvas: Canvas, view: camera.View,
                  lights: lighting.LightingScene, source: SourceMap | None) -> View:
    """The renderer of the view ``name`` (one of ``settings.VIEWS``) on ``canvas``; ``source``:
    where the ops' positions are (the lines view colours by line)."""
    return VIEW_CLASSES[name](canvas, view, lights, source)
