"""The rasterizing renderer: world-space geometry in, pixels on a canvas out.

Input: meshes ``vertices (V, 3) float64`` + ``faces (F, 3) int32`` and edges ``(n, 2, 3)`` in world
space, a material and a shading mode per call.
Knows: the view (world → view → screen), near-plane clipping, backface culling, which normals each
shading model needs and how to light them, and which kernel fills what.
Output: pixels and depths written into the ``Canvas``, one batched kernel call per shape.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from moviola.program.ops import Material, ShadingMode
from moviola.render import camera, lighting, raster
from moviola.render.canvas import Canvas

WHITE = np.array([255, 255, 255], dtype=np.uint8)
NEAR = 1.0  # view-space depth of the near plane for perspective views


class Renderer(Protocol):
    """What the interpreter draws with; a ray tracer could implement it as well."""

    def draw_mesh(self, vertices_world: np.ndarray, faces: np.ndarray, material: Material,
                  shading: ShadingMode) -> None: ...

    def draw_edges(self, edges_world: np.ndarray, rgb: np.ndarray) -> None: ...

    def snapshot(self) -> np.ndarray:
        """The image drawn so far: ``(H, W, 3) uint8``, row 0 the top row (a copy)."""
        ...

    def clear(self) -> None:
        """Back to a black image and an empty z-buffer (MDL's ``clear``)."""
        ...


def _front_facing(tris_screen: np.ndarray) -> np.ndarray:
    """(n, 3, 3) → (n,) bool: z of (p1 − p0) × (p2 − p0) > 0, counter-clockwise seen from +z."""
    a = tris_screen[:, 1] - tris_screen[:, 0]
    b = tris_screen[:, 2] - tris_screen[:, 0]
    cross_z = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    with np.errstate(invalid="ignore"):
        return cross_z > 0


def _count_non_finite(items: np.ndarray) -> int:
    """How many of ``items (n, k, 3)`` have a NaN or infinite coordinate (they are not drawn)."""
    return int(len(items) - np.isfinite(items).all(axis=(1, 2)).sum())


class Rasterizer:
    """Draws each call at once (the course's immediate mode) on ``canvas``."""

    def __init__(self, canvas: Canvas, view: camera.View, scene: lighting.LightingScene) -> None:
        self.canvas = canvas
        self.view = view
        self.scene = scene
        self.dropped = 0  # triangles/segments dropped for non-finite coordinates

    def draw_mesh(self, vertices_world: np.ndarray, faces: np.ndarray, material: Material,
                  shading: ShadingMode) -> None:
        if len(faces) == 0:
            return
        if self.view.perspective:
            vertices_view = camera.to_view(self.view, vertices_world)
            if not np.all(-vertices_view[:, 2] >= NEAR):  # also NaN depths
                self._draw_clipped(vertices_view, faces, material, shading)
                return
            screen = camera.view_to_screen(self.view, vertices_view)
        else:
            # Orthographic: view space and screen space are world space; no copies needed.
            vertices_view = screen = np.ascontiguousarray(vertices_world, dtype=np.float64)
        self.dropped += self._draw_indexed(screen, vertices_view, faces, material, shading)

    def _draw_indexed(self, screen: np.ndarray, vertices_view: np.ndarray, faces: np.ndarray,
                      material: Material, shading: ShadingMode) -> int:
        """One kernel pass over the faces (cull, light, fill) with per-vertex arrays;
        returns the faces dropped for non-finite coordinates."""
        mat = lighting.material_array(material)
        if shading == "wireframe":
            return raster.mesh_wireframe(self.canvas, screen, faces, WHITE)
        if shading == "flat":
            return raster.mesh_flat(self.canvas, screen, vertices_view, faces, self.scene, mat)
        normals = lighting.vertex_normals(vertices_view, faces)
        if shading == "gouraud":
            colors = lighting.shade(normals, self.scene, mat)
            return raster.mesh_gouraud(self.canvas, screen, faces, colors)
        return raster.mesh_phong(self.canvas, screen, faces, normals, self.scene, mat)

    def _draw_clipped(self, vertices_view: np.ndarray, faces: np.ndarray, material: Material,
                      shading: ShadingMode) -> None:
        """A perspective mesh reaching behind the near plane: clip per triangle, then draw."""
        tris_view = vertices_view[faces]
        if shading in ("gouraud", "phong"):
            normals_view = lighting.vertex_normals(vertices_view, faces)[faces]
        else:
            normals_view = None
        tris_view, normals_view = self._clip_near(tris_view, normals_view)
        tris_screen = camera.view_to_screen(self.view, tris_view)
        self.dropped += _count_non_finite(tris_screen)
        keep = _front_facing(tris_screen)  # False for non-finite triangles
        tris_screen = tris_screen[keep]
        if len(tris_screen) == 0:
            return
        mat = lighting.material_array(material)
        if shading == "wireframe":
            edges = tris_screen[:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2, 3)
            raster.draw_segments(self.canvas, edges, WHITE)
        elif shading == "flat":
            normals = lighting.face_normals(tris_view[keep])
            raster.fill_flat(self.canvas, tris_screen, lighting.shade(normals, self.scene, mat))
        elif shading == "gouraud":
            assert normals_view is not None
            n = normals_view[keep]
            colors = lighting.shade(n.reshape(-1, 3), self.scene, mat).reshape(n.shape)
            raster.fill_gouraud(self.canvas, tris_screen, colors)
        else:
            assert normals_view is not None
            raster.fill_phong(self.canvas, tris_screen, normals_view[keep], self.scene, mat)

    def _clip_near(self, tris_view: np.ndarray, normals_view: np.ndarray | None
                   ) -> tuple[np.ndarray, np.ndarray | None]:
        """Drop what lies behind the near plane; split triangles that cross it."""
        depth = -tris_view[..., 2]
        inside = np.all(depth >= NEAR, axis=1)
        if inside.all():
            return tris_view, normals_view
        crossing = ~inside & np.any(depth >= NEAR, axis=1)
        parts = [tris_view[inside]]
        if crossing.any():
            parts.append(camera.clip_near(tris_view[crossing], NEAR))
        clipped = np.concatenate(parts, axis=0)
        if normals_view is None:
            return clipped, None
        # Clipped pieces take the face normal: their vertices are new points on the plane.
        extra = clipped[len(parts[0]):]
        face_n = lighting.face_normals(extra)[:, None, :].repeat(3, axis=1)
        return clipped, np.concatenate([normals_view[inside], face_n], axis=0)

    def snapshot(self) -> np.ndarray:
        return self.canvas.image().copy()

    def clear(self) -> None:
        self.canvas.clear()

    def draw_edges(self, edges_world: np.ndarray, rgb: np.ndarray) -> None:
        if len(edges_world) == 0:
            return
        edges_view = camera.to_view(self.view, edges_world)
        if self.view.perspective:
            edges_view = camera.clip_segments_near(edges_view, NEAR)
        edges_screen = camera.view_to_screen(self.view, edges_view)
        self.dropped += _count_non_finite(edges_screen)  # the kernel skips these
        raster.draw_segments(self.canvas, edges_screen, np.asarray(rgb, dtype=np.uint8))
