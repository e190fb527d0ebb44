"""The rasterizing renderer: world-space geometry in, pixels on a canvas out.

Input: meshes ``vertices (V, 3) float64`` + ``faces (F, 3) int32`` and edges ``(n, 2, 3)`` in world
space, a material and a shading mode per call, and a mesh's ``Skin`` where its faces have
materials or a texture of their own.
Knows: the view (world → view → screen), near-plane clipping, which normals each shading model
needs and how to light them, and which fill draws each model (the ``FILLS`` table); a skinned
mesh is drawn material by material with the normals of the whole mesh, its textured faces by
the textured fill (``_textured``).
Output: pixels and depths written into the ``Canvas``, one batched kernel call per shape;
what was drawn (``counts``, ``primitives.COUNTS``) and the time spent in the fills.

Every mesh takes the same path: to view space; in a perspective view, clipped at the near plane
(crossing faces become new faces with new vertices, ``camera.clip_near``); to screen space; then
the one indexed fill of its shading model (back faces are culled inside the kernels).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from typing import Protocol

import numpy as np

from moviola.geometry.textures import Skin, Texture
from moviola.program.ops import Material, ShadingMode
from moviola.record import IdentityRecord, record
from moviola.render import camera, lighting, primitives
from moviola.render.canvas import Canvas

WHITE = np.array([255, 255, 255], dtype=np.uint8)
NEAR = 1.0  # view-space depth of the near plane for perspective views


class Renderer(Protocol):
    """What the interpreter draws with; a ray tracer could implement it as well."""

    def draw_mesh(self, vertices_world: np.ndarray, faces: np.ndarray, material: Material,
                  shading: ShadingMode, skin: Skin | None = None) -> None: ...

    def draw_edges(self, edges_world: np.ndarray, rgb: np.ndarray) -> None: ...

    def snapshot(self) -> np.ndarray:
        """The image drawn so far: ``(H, W, 3) uint8``, row 0 the top row (a copy)."""
        ...

    def clear(self) -> None:
        """Back to a black image and an empty z-buffer (MDL's ``clear``)."""
        ...

    def finish(self) -> None:
        """Complete the picture on the canvas (a renderer that defers its work does it now)."""
        ...


def _count_non_finite(items: np.ndarray) -> int:
    """How many of ``items (n, k, 3)`` have a NaN or infinite coordinate (they are not drawn)."""
    return int(len(items) - np.isfinite(items).all(axis=(1, 2)).sum())


@record
class ViewMesh(IdentityRecord):
    """A mesh ready to fill: ``screen (V', 3)`` and ``view (V', 3)`` (the same vertices in both
    spaces; one array for the orthographic view) and ``faces (F', 3) int32``, all in front of
    the near plane. ``source_view (V, 3)`` + ``source_faces (F, 3)`` are the mesh before
    clipping (its normals are taken there); ``clip`` made the first from the second, if any."""

    screen: np.ndarray
    view: np.ndarray
    faces: np.ndarray
    source_view: np.ndarray
    source_faces: np.ndarray
    clip: camera.NearClip | None

    def vertex_normals(self) -> np.ndarray:
        """``(V', 3)`` view-space vertex normals; new vertices on the near plane interpolate
        those of the edge they cut."""
        normals = lighting.vertex_normals(self.source_view, self.source_faces)
        return normals if self.clip is None else self.clip.extend(normals)


# A fill draws the mesh and adds to the counts (``primitives.COUNTS``) given last.
Fill = Callable[[Canvas, ViewMesh, lighting.LightingScene, Material, np.ndarray], int]


def _wireframe(canvas: Canvas, mesh: ViewMesh, scene: lighting.LightingScene,
               material: Material, counts: np.ndarray) -> int:
    return primitives.draw_wireframe(canvas, mesh.screen, mesh.faces, WHITE, counts)


def _flat(canvas: Canvas, mesh: ViewMesh, scene: lighting.LightingScene,
          material: Material, counts: np.ndarray) -> int:
    return primitives.fill_flat(canvas, mesh.screen, mesh.view, mesh.faces, scene,
                            lighting.kernel_material(material), counts)


def _gouraud(canvas: Canvas, mesh: ViewMesh, scene: lighting.LightingScene,
             material: Material, counts: np.ndarray) -> int:
    colors = lighting.shade(mesh.vertex_normals(), scene, lighting.material_array(material),
                            material.shine)
    return primitives.fill_gouraud(canvas, mesh.screen, mesh.faces, colors, counts)


def _phong(canvas: Canvas, mesh: ViewMesh, scene: lighting.LightingScene,
           material: Material, counts: np.ndarray) -> int:
    return primitives.fill_phong(canvas, mesh.screen, mesh.faces, mesh.vertex_normals(), scene,
                             lighting.kernel_material(material), counts)


# The one place a shading mode is looked at: each fill returns the faces it dropped. A solid
# drawn in raytrace mode reaches a rasterizer only where no ray tracer is asked for (a
# ``Scene``'s preview); it is filled as Phong, the normals the ray tracer uses.
FILLS: dict[ShadingMode, Fill] = {"wireframe": _wireframe, "flat": _flat,
                                  "gouraud": _gouraud, "phong": _phong, "raytrace": _phong}


class Rasterizer:
    """Draws each call at once (the course's immediate mode) on ``canvas``; ``fills`` draws
    each shading mode (a pipeline view, ``moviola.render.views``, brings its own)."""

    def __init__(self, canvas: Canvas, view: camera.View, scene: lighting.LightingScene,
                 samples: int = 1, fills: Mapping[ShadingMode, Fill] = FILLS) -> None:
        self.canvas = canvas
        self.fills = fills
        self.view = view
        self.scene = scene
        # Sub-pixels per pixel side: the canvas is that much larger, screen x and y are
        # stretched so that sub-pixel centres sit at integer coordinates (``--aa``).
        self.samples = samples
        self.dropped = 0  # triangles/segments dropped for non-finite coordinates
        self.counts = primitives.new_counts()  # what the kernels drew (``primitives.COUNTS``)
        self.fill_seconds = 0.0  # spent filling and drawing (the rest is the interpreter's)

    def draw_mesh(self, vertices_world: np.ndarray, faces: np.ndarray, material: Material,
                  shading: ShadingMode, skin: Skin | None = None) -> None:
        if len(faces) == 0:
            return
        started = time.perf_counter()
        vertices_view = self._to_view(vertices_world)
        if skin is None or shading == "wireframe":
            self._fill(self._to_screen(vertices_view, faces, faces), material, shading)
        else:
            self._painted(vertices_view, faces, material, shading, skin)
        self.fill_seconds += time.perf_counter() - started

    def _fill(self, mesh: ViewMesh, material: Material, shading: ShadingMode) -> None:
        if self.samples > 1:
            mesh = ViewMesh(self._stretch(mesh.screen), mesh.view, mesh.faces, mesh.source_view,
                            mesh.source_faces, mesh.clip)
        self.dropped += self.fills[shading](self.canvas, mesh, self.scene, material,
                                            self.counts)

    def _painted(self, vertices_view: np.ndarray, faces: np.ndarray, material: Material,
                 shading: ShadingMode, skin: Skin) -> None:
        """A mesh whose faces have materials or a texture of their own, group by group;
        smooth normals are the whole mesh's, so no seam shows where materials meet."""
        normals = None
        if shading != "flat":
            normals = lighting.vertex_normals(vertices_view, faces)
        for picked, own, texture in lighting.painted(len(faces), material, skin):
            if texture is None:
                self._fill(self._to_screen(vertices_view, faces[picked], faces), own, shading)
            else:
                self._textured(vertices_view, faces[picked], skin.uv[picked], normals, own,
                               shading, texture)

    def _textured(self, vertices_view: np.ndarray, faces: np.ndarray, uv: np.ndarray,
                  vertex_normals: np.ndarray | None, material: Material, shading: ShadingMode,
                  texture: Texture) -> None:
        """Faces ``(n, 3)`` with the coordinates ``uv (n, 3, 2)`` of their corners, each
        corner its own vertex (a corner's uv is its face's): clipped, projected, filled."""
        corners = vertices_view[faces].reshape(-1, 3)
        tris = np.arange(len(corners), dtype=np.int32).reshape(-1, 3)
        if vertex_normals is None:  # flat: each corner its face's normal (view space)
            c = corners.reshape(-1, 3, 3)
            normals = np.repeat(np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0]), 3, axis=0)
        else:
            normals = vertex_normals[faces].reshape(-1, 3)
        per_corner = np.concatenate([uv.reshape(-1, 2), normals], axis=1)
        if self.view.perspective and not np.all(-corners[:, 2] >= NEAR):
            clip = camera.clip_near(corners, tris, NEAR)
            corners, tris, per_corner = clip.vertices_view, clip.faces, clip.extend(per_corner)
        screen = camera.view_to_screen(self.view, corners)
        q = screen[:, 2] if self.view.perspective else np.ones(len(screen))
        uvq = np.stack([per_corner[:, 0] * q, per_corner[:, 1] * q, q], axis=1)
        normals = per_corner[:, 2:]
        shade = normals if shading in ("phong", "raytrace") else lighting.light_terms(
            normals, self.scene, np.asarray(material.ks), material.shine)
        if self.samples > 1:
            screen = self._stretch(screen)
        self.dropped += primitives.fill_textured(
            self.canvas, screen, tris, uvq, shade, self.scene, lighting.specular(material),
            texture, self.counts)

    def _stretch(self, screen: np.ndarray) -> np.ndarray:
        """Screen x, y -> sub-pixel x, y: pixel i's sub-pixel k (of n) has its centre at
        i + (k + 0.5) / n - 0.5."""
        n = self.samples
        out = np.array(screen, dtype=np.float64)
        out[:, :2] = n * (out[:, :2] + 0.5) - 0.5
        return out

    def _to_view(self, vertices_world: np.ndarray) -> np.ndarray:
        """World -> view space (world space itself in the orthographic view: no copy)."""
        if not self.view.perspective:
            return np.ascontiguousarray(vertices_world, dtype=np.float64)
        return camera.to_view(self.view, vertices_world)

    def _to_screen(self, vertices_view: np.ndarray, faces: np.ndarray,
                   normal_faces: np.ndarray) -> ViewMesh:
        """The faces of a mesh in view and screen space, clipped at the near plane where
        they reach it; vertex normals come from ``normal_faces`` (the whole mesh's)."""
        if self.view.identity:
            # Orthographic at the script's size: view and screen space are world space.
            return ViewMesh(vertices_view, vertices_view, faces, vertices_view, normal_faces,
                            None)
        if not self.view.perspective:
            return ViewMesh(camera.view_to_screen(self.view, vertices_view), vertices_view,
                            faces, vertices_view, normal_faces, None)
        clip = None
        view, clipped_faces = vertices_view, faces
        if not np.all(-vertices_view[:, 2] >= NEAR):  # also NaN depths
            clip = camera.clip_near(vertices_view, faces, NEAR)
            view, clipped_faces = clip.vertices_view, clip.faces
        screen = camera.view_to_screen(self.view, view)
        return ViewMesh(screen, view, clipped_faces, vertices_view, normal_faces, clip)

    def snapshot(self) -> np.ndarray:
        return self.canvas.image().copy()

    def clear(self) -> None:
        self.canvas.clear()

    def finish(self) -> None:
        """Nothing to do: every call was drawn at once."""

    def draw_edges(self, edges_world: np.ndarray, rgb: np.ndarray) -> None:
        if len(edges_world) == 0:
            return
        edges_view = camera.to_view(self.view, edges_world)
        if self.view.perspective:
            edges_view = camera.clip_segments_near(edges_view, NEAR)
        edges_screen = camera.view_to_screen(self.view, edges_view)
        self.dropped += _count_non_finite(edges_screen)  # the kernel skips these
        started = time.perf_counter()
        primitives.draw_segments(self.canvas, edges_screen, np.asarray(rgb, dtype=np.uint8),
                             self.counts)
        self.fill_seconds += time.perf_counter() - started
