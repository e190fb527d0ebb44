"""Public drawing calls: thin validating wrappers over the compiled kernels in ``_kernels``.

Input: a ``Canvas`` and whole batches of screen-space primitives (x = column, y up, z larger =
nearer, pixel centres at integer coordinates): ``edges_screen (n, 2, 3)`` with colours, or
indexed meshes ``screen (V, 3)`` + ``faces (F, 3)`` with per-vertex colours or normals, already
clipped to the near plane (a perspective screen position is only meaningful in front of it).
Knows: the shapes and dtypes each kernel expects; the drawing rules are documented in
``_kernels`` (Bresenham with z, half-open scanline fill, z-test ``z >= zbuf``, back faces
culled: a face is drawn when counter-clockwise seen from +z).
Output: the canvas's ``color`` and ``zbuf`` written in place, one kernel call per batch; the
mesh calls return how many faces had a non-finite screen coordinate (not drawn). Given
``counts`` (``new_counts()``), every call adds what it did to it, by the ``COUNTS`` names.
"""

from __future__ import annotations

import numpy as np

from moviola.geometry.textures import Texture
from moviola.render import _kernels
from moviola.render.canvas import Canvas
from moviola.render.lighting import LightingScene

# What ``counts`` holds, in order: faces drawn (finite, front), culled (finite back faces),
# with a non-finite coordinate; pixels written (the z-test passed; overdraw counts each
# time); segments drawn (finite; a wireframe's edges are its faces').
COUNTS = ("faces_drawn", "faces_culled", "faces_non_finite", "pixels", "segments")


def new_counts() -> np.ndarray:
    """Zeroed ``counts (5,) int64`` for the drawing calls to add to."""
    return np.zeros(len(COUNTS), dtype=np.int64)


def _counts(counts: np.ndarray | None) -> np.ndarray | None:
    """``counts`` if the kernels can add to it in place, or a ValueError."""
    if counts is not None and (counts.dtype != np.int64 or counts.shape != (len(COUNTS),)
                               or not counts.flags.c_contiguous or not counts.flags.writeable):
        raise ValueError(f"counts must be a writable ({len(COUNTS)},) int64 array")
    return counts


def _batch(name: str, array: np.ndarray, tail: tuple[int, ...]) -> np.ndarray:
    """``array`` as C-contiguous float64 of shape ``(n, *tail)``, or a ValueError."""
    out = np.ascontiguousarray(array, dtype=np.float64)
    if out.size == 0:
        return out.reshape((0, *tail))
    if out.ndim != len(tail) + 1 or out.shape[1:] != tail:
        raise ValueError(f"{name} must have shape (n, {', '.join(map(str, tail))}), "
                         f"got {out.shape}")
    return out


def _target(canvas: Canvas) -> tuple[np.ndarray, np.ndarray]:
    """The canvas's ``color (H, W, 3) uint8`` and ``zbuf (H, W) float64``, checked to be what
    the kernels write through (C-contiguous, matching shapes), or a ValueError."""
    color, zbuf = canvas.color, canvas.zbuf
    if (color.dtype != np.uint8 or zbuf.dtype != np.float64 or zbuf.ndim != 2
            or color.shape != (*zbuf.shape, 3) or not color.flags.c_contiguous
            or not zbuf.flags.c_contiguous or not color.flags.writeable
            or not zbuf.flags.writeable):
        raise ValueError("the canvas needs writable C-contiguous color (H, W, 3) uint8 and "
                         "zbuf (H, W) float64 arrays")
    return color, zbuf


def draw_segments(canvas: Canvas, edges_screen: np.ndarray, colors: np.ndarray,
                  counts: np.ndarray | None = None) -> None:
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
    _kernels.segments_kernel(*_target(canvas), edges, np.ascontiguousarray(rgb),
                             _counts(counts))


def _points(name: str, array: np.ndarray, n: int | None = None) -> np.ndarray:
    """``array`` as C-contiguous ``(V, 3) float64`` (V = ``n`` if given), or a ValueError."""
    out = _batch(name, array, (3,))
    if n is not None and out.shape[0] != n:
        raise ValueError(f"{name} has {out.shape[0]} rows for {n} vertices")
    return out


def _faces(faces: np.ndarray) -> np.ndarray:
    """``faces`` as C-contiguous ``(F, 3) int32``, or a ValueError (indices are the kernels'
    to check: a face with one outside the vertices is skipped)."""
    out = np.ascontiguousarray(faces, dtype=np.int32)
    if out.size == 0:
        return out.reshape(0, 3)
    if out.ndim != 2 or out.shape[1] != 3:
        raise ValueError(f"faces must have shape (F, 3), got {out.shape}")
    return out


def _lights(scene: LightingScene, material: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The kernels' lighting arguments ``ambient (3,)``, ``lights (L, 6)``, ``material (3, 3)``
    (or ``(4, 3)``: a fourth row ``(shine, 0, 0)``, a finish's specular exponent) as float64,
    or a ValueError."""
    mat = np.ascontiguousarray(material, dtype=np.float64)
    if mat.shape not in ((3, 3), (4, 3)):
        raise ValueError(f"material must have shape (3, 3) or (4, 3), got {mat.shape}")
    ambient = np.ascontiguousarray(scene.ambient, dtype=np.float64).reshape(3)
    lights = _batch("scene.lights", scene.lights, (6,))
    return ambient, lights, mat


def fill_flat(canvas: Canvas, screen: np.ndarray, view: np.ndarray, faces: np.ndarray,
              scene: LightingScene, material: np.ndarray,
              counts: np.ndarray | None = None) -> int:
    """Fill the front faces of a mesh, each in one colour: lit by its face normal.

    ``screen (V, 3)`` and ``view (V, 3)`` are the vertices in screen space (where culling and
    filling happen) and view space (where the normal is taken; the same array for the
    orthographic view); ``faces (F, 3)`` index them (a face with a bad index is skipped);
    ``material (3, 3)`` rows ka, kd, ks (see ``lighting.material_array``).
    """
    pts = _points("screen", screen)
    v = pts if view is screen else _points("view", view, len(pts))
    return int(_kernels.flat_kernel(*_target(canvas), pts, v, _faces(faces),
                                    *_lights(scene, material), _counts(counts)))


def fill_gouraud(canvas: Canvas, screen: np.ndarray, faces: np.ndarray,
                 vertex_colors: np.ndarray, counts: np.ndarray | None = None) -> int:
    """Fill the front faces interpolating ``vertex_colors (V, 3)`` (0-255; the fill truncates
    and clamps each pixel's colour)."""
    pts = _points("screen", screen)
    colors = _points("vertex_colors", vertex_colors, len(pts))
    return int(_kernels.gouraud_kernel(*_target(canvas), pts, _faces(faces), colors,
                                       _counts(counts)))


def fill_phong(canvas: Canvas, screen: np.ndarray, faces: np.ndarray,
               vertex_normals: np.ndarray, scene: LightingScene, material: np.ndarray,
               counts: np.ndarray | None = None) -> int:
    """Fill the front faces lighting every pixel from its interpolated, renormalised normal,
    ``vertex_normals (V, 3)`` (view-space directions, any length; V = (0, 0, 1))."""
    pts = _points("screen", screen)
    normals = _points("vertex_normals", vertex_normals, len(pts))
    return int(_kernels.phong_kernel(*_target(canvas), pts, _faces(faces), normals,
                                     *_lights(scene, material), _counts(counts)))


def fill_textured(canvas: Canvas, screen: np.ndarray, faces: np.ndarray, uvq: np.ndarray,
                  shading: np.ndarray, scene: LightingScene, specular: np.ndarray,
                  texture: Texture, counts: np.ndarray | None = None) -> int:
    """Fill the front faces with ``texture``: ``uvq (V, 3)`` each vertex's (u q, v q, q),
    q = 1 / depth in a perspective view (its screen z), else 1 (so u and v are interpolated
    perspective-correct); lit by ``shading (V, 6)`` (``lighting.light_terms`` per vertex,
    interpolated) or ``shading (V, 3)`` (vertex normals, lit per pixel with ``specular (4,)``:
    ks r, g, b and the exponent)."""
    pts = _points("screen", screen)
    coords = _points("uvq", uvq, len(pts))
    shades = np.ascontiguousarray(shading, dtype=np.float64)
    if shades.ndim != 2 or shades.shape[0] != len(pts) or shades.shape[1] not in (3, 6):
        raise ValueError(f"shading must be ({len(pts)}, 3) or ({len(pts)}, 6), "
                         f"got {shades.shape}")
    ambient, lights, _ = _lights(scene, np.zeros((3, 3)))
    spec = np.ascontiguousarray(specular, dtype=np.float64).reshape(4)
    texels = np.ascontiguousarray(texture.texels, dtype=np.uint8).reshape(-1)
    levels = np.ascontiguousarray(texture.levels, dtype=np.int64)
    return int(_kernels.textured_kernel(*_target(canvas), pts, _faces(faces), coords, shades,
                                        ambient, lights, spec, texels, levels,
                                        _counts(counts)))


def draw_wireframe(canvas: Canvas, screen: np.ndarray, faces: np.ndarray,
                   rgb: np.ndarray, counts: np.ndarray | None = None) -> int:
    """Draw the edges of the front faces in one colour ``rgb (3,)`` (0-255)."""
    pts = _points("screen", screen)
    color = np.ascontiguousarray(np.asarray(rgb, dtype=np.uint8).reshape(3))
    return int(_kernels.wireframe_kernel(*_target(canvas), pts, _faces(faces), color,
                                         _counts(counts)))
