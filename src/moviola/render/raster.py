"""Public drawing calls: thin validating wrappers over the compiled kernels in ``_kernels``.

Input: a ``Canvas`` and whole batches of screen-space primitives (x = column, y up, z larger =
nearer, pixel centres at integer coordinates): ``edges_screen (n, 2, 3)``,
``tris_screen (n, 3, 3)``, with per-primitive or per-vertex colours / normals.
Knows: the shapes and dtypes each kernel expects; the drawing rules are documented in
``_kernels`` (Bresenham with z, half-open scanline fill, z-test ``z >= zbuf``).
Output: the canvas's ``color`` and ``zbuf`` written in place. One kernel call per batch.
"""

from __future__ import annotations

import numpy as np

from moviola.render import _kernels
from moviola.render.canvas import Canvas
from moviola.render.lighting import LightingScene


def _batch(name: str, array: np.ndarray, tail: tuple[int, ...]) -> np.ndarray:
    """``array`` as C-contiguous float64 of shape ``(n, *tail)``, or a ValueError."""
    out = np.ascontiguousarray(array, dtype=np.float64)
    if out.size == 0:
        return out.reshape((0, *tail))
    if out.ndim != len(tail) + 1 or out.shape[1:] != tail:
        raise ValueError(f"{name} must have shape (n, {', '.join(map(str, tail))}), "
                         f"got {out.shape}")
    return out


def _per_item(name: str, array: np.ndarray, n: int, tail: tuple[int, ...]) -> np.ndarray:
    """Per-primitive data of shape ``(n, *tail)`` (float64, C-contiguous), or a ValueError."""
    out = _batch(name, array, tail)
    if out.shape[0] != n:
        raise ValueError(f"{name} has {out.shape[0]} rows for {n} primitives")
    return out


def draw_segments(canvas: Canvas, edges_screen: np.ndarray, colors: np.ndarray) -> None:
    """Draw ``edges_screen (n, 2, 3) float64`` with ``colors (n, 3)`` or one ``(3,)`` colour.

    Colours are 0-255; non-uint8 input is clipped to that range and truncated.
    """
    edges = _batch("edges_screen", edges_screen, (2, 3))
    n = edges.shape[0]
    if n == 0:
        return
    rgb = np.asarray(colors)
    if rgb.dtype != np.uint8:
        rgb = np.clip(np.nan_to_num(rgb.astype(np.float64)), 0, 255).astype(np.uint8)
    if rgb.shape == (3,):
        rgb = np.broadcast_to(rgb, (n, 3))
    if rgb.shape != (n, 3):
        raise ValueError(f"colors must have shape (3,) or ({n}, 3), got {rgb.shape}")
    _kernels.segments_kernel(canvas.color, canvas.zbuf, edges, np.ascontiguousarray(rgb))


def fill_flat(canvas: Canvas, tris_screen: np.ndarray, colors: np.ndarray) -> None:
    """Fill ``tris_screen (n, 3, 3)`` with one colour each, ``colors (n, 3) float64`` 0-255."""
    tris = _batch("tris_screen", tris_screen, (3, 3))
    if tris.shape[0] == 0:
        return
    rgb = _per_item("colors", colors, tris.shape[0], (3,))
    _kernels.flat_kernel(canvas.color, canvas.zbuf, tris, rgb)


def fill_gouraud(canvas: Canvas, tris_screen: np.ndarray, vertex_colors: np.ndarray) -> None:
    """Fill ``tris_screen (n, 3, 3)`` interpolating ``vertex_colors (n, 3, 3)`` (0-255)."""
    tris = _batch("tris_screen", tris_screen, (3, 3))
    if tris.shape[0] == 0:
        return
    rgb = _per_item("vertex_colors", vertex_colors, tris.shape[0], (3, 3))
    _kernels.gouraud_kernel(canvas.color, canvas.zbuf, tris, rgb)


def fill_phong(canvas: Canvas, tris_screen: np.ndarray, vertex_normals: np.ndarray,
               scene: LightingScene, material: np.ndarray) -> None:
    """Fill ``tris_screen (n, 3, 3)``, lighting every pixel from the interpolated normal.

    ``vertex_normals (n, 3, 3)`` (screen-space directions, any length; V = (0, 0, 1)),
    ``material (3, 3)`` rows ka, kd, ks (see ``lighting.material_array``).
    """
    tris = _batch("tris_screen", tris_screen, (3, 3))
    if tris.shape[0] == 0:
        return
    normals = _per_item("vertex_normals", vertex_normals, tris.shape[0], (3, 3))
    _kernels.phong_kernel(canvas.color, canvas.zbuf, tris, normals, *_lights(scene, material))


# --- Indexed meshes: one pass over the faces, culling and lighting inside the kernel ----------


def _points(name: str, array: np.ndarray) -> np.ndarray:
    """``array`` as C-contiguous ``(V, 3) float64``, or a ValueError."""
    out = np.ascontiguousarray(array, dtype=np.float64)
    if out.ndim != 2 or out.shape[1] != 3:
        raise ValueError(f"{name} must have shape (V, 3), got {out.shape}")
    return out


def _faces(faces: np.ndarray) -> np.ndarray:
    out = np.ascontiguousarray(faces, dtype=np.int32)
    if out.ndim != 2 or out.shape[1] != 3:
        raise ValueError(f"faces must have shape (F, 3), got {out.shape}")
    return out


def _lights(scene: LightingScene, material: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The kernels' lighting arguments: ``ambient (3,)``, ``light_dirs (L, 3)``,
    ``light_colors (L, 3)``, ``material (3, 3)`` as float64, or a ValueError."""
    mat = np.ascontiguousarray(material, dtype=np.float64)
    if mat.shape != (3, 3):
        raise ValueError(f"material must have shape (3, 3), got {mat.shape}")
    ambient = np.ascontiguousarray(scene.ambient, dtype=np.float64).reshape(3)
    dirs = _batch("scene.light_dirs", scene.light_dirs, (3,))
    light_colors = _per_item("scene.light_colors", scene.light_colors, dirs.shape[0], (3,))
    return ambient, dirs, light_colors, mat


def mesh_flat(canvas: Canvas, screen: np.ndarray, view: np.ndarray, faces: np.ndarray,
              scene: LightingScene, material: np.ndarray) -> int:
    """Draw the front faces of a mesh, each lit by its face normal.

    ``screen (V, 3)`` and ``view (V, 3)`` are the vertices in screen space (where culling and
    filling happen) and view space (where the normal is taken; the same array for the
    orthographic view); ``faces (F, 3)`` index them (a face with a bad index is skipped).
    Returns the number of faces with a non-finite screen coordinate (not drawn).
    """
    pts = _points("screen", screen)
    v = pts if view is screen else _points("view", view)
    if v.shape != pts.shape:
        raise ValueError(f"view has {v.shape[0]} vertices, screen {pts.shape[0]}")
    ambient, dirs, light_colors, mat = _lights(scene, material)
    return int(_kernels.mesh_flat_kernel(canvas.color, canvas.zbuf, pts, v, _faces(faces),
                                         ambient, dirs, light_colors, mat))


def mesh_gouraud(canvas: Canvas, screen: np.ndarray, faces: np.ndarray,
                 vertex_colors: np.ndarray) -> int:
    """Draw the front faces interpolating ``vertex_colors (V, 3)`` (0-255); returns the count
    of faces with a non-finite screen coordinate."""
    pts = _points("screen", screen)
    colors = _points("vertex_colors", vertex_colors)
    if colors.shape != pts.shape:
        raise ValueError(f"vertex_colors has {colors.shape[0]} rows for {pts.shape[0]} vertices")
    return int(_kernels.mesh_gouraud_kernel(canvas.color, canvas.zbuf, pts, _faces(faces),
                                            colors))


def mesh_phong(canvas: Canvas, screen: np.ndarray, faces: np.ndarray,
               vertex_normals: np.ndarray, scene: LightingScene, material: np.ndarray) -> int:
    """Draw the front faces lighting every pixel from ``vertex_normals (V, 3)`` (view space);
    returns the count of faces with a non-finite screen coordinate."""
    pts = _points("screen", screen)
    normals = _points("vertex_normals", vertex_normals)
    if normals.shape != pts.shape:
        raise ValueError(f"vertex_normals has {normals.shape[0]} rows for {pts.shape[0]} "
                         "vertices")
    ambient, dirs, light_colors, mat = _lights(scene, material)
    return int(_kernels.mesh_phong_kernel(canvas.color, canvas.zbuf, pts, _faces(faces),
                                          normals, ambient, dirs, light_colors, mat))


def mesh_wireframe(canvas: Canvas, screen: np.ndarray, faces: np.ndarray,
                   rgb: np.ndarray) -> int:
    """Draw the edges of the front faces in one colour ``rgb (3,) uint8``; returns the count
    of faces with a non-finite screen coordinate."""
    pts = _points("screen", screen)
    r, g, b = (int(c) for c in np.asarray(rgb, dtype=np.uint8).reshape(3))
    return int(_kernels.mesh_wire_kernel(canvas.color, canvas.zbuf, pts, _faces(faces),
                                         r, g, b))
