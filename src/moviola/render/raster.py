"""Public drawing calls: thin validating wrappers over the compiled kernels in ``_kernels.py``.

Input: a ``Canvas`` and whole batches of screen-space primitives (x = column, y up, z larger =
nearer, pixel centres at integer coordinates): ``edges_screen (n, 2, 3)``,
``tris_screen (n, 3, 3)``, with per-primitive or per-vertex colours / normals.
Knows: the shapes and dtypes each kernel expects; the drawing rules are documented in
``_kernels.py`` (Bresenham with z, half-open scanline fill, z-test ``z >= zbuf``).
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
    mat = np.ascontiguousarray(material, dtype=np.float64)
    if mat.shape != (3, 3):
        raise ValueError(f"material must have shape (3, 3), got {mat.shape}")
    ambient = np.ascontiguousarray(scene.ambient, dtype=np.float64).reshape(3)
    dirs = _batch("scene.light_dirs", scene.light_dirs, (3,))
    light_colors = _per_item("scene.light_colors", scene.light_colors, dirs.shape[0], (3,))
    _kernels.phong_kernel(canvas.color, canvas.zbuf, tris, normals, ambient, dirs,
                          light_colors, mat)
