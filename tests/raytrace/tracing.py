"""Building traced pictures from explicit triangles, and comparing outlines."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from moviola.program import ops
from moviola.raytrace import build as scenes
from moviola.raytrace.tracer import trace
from moviola.render import camera, lighting
from moviola.render.canvas import Canvas


def glow(name: str, rgb: Sequence[float], **finish: float) -> ops.Material:
    """A material lit by the ambient light only, in ``rgb`` (ka per channel)."""
    return ops.Material(name, (rgb[0], rgb[1], rgb[2]), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                        **finish)


def quad(corner: Sequence[float], u: Sequence[float], v: Sequence[float]
         ) -> tuple[np.ndarray, np.ndarray]:
    """A parallelogram ``corner``, ``corner + u``, ``corner + u + v``, ``corner + v``:
    vertices (4, 3), faces (2, 3), counter-clockwise seen from u x v."""
    c, a, b = (np.asarray(x, dtype=np.float64) for x in (corner, u, v))
    return np.array([c, c + a, c + a + b, c + b]), np.array([[0, 1, 2], [0, 2, 3]])


def render(meshes: Sequence[tuple[np.ndarray, np.ndarray, ops.Material]], size: int = 100,
           ambient: float = 255.0, lights: Sequence[tuple[Sequence[float], float]] = (),
           aa: int = 1, max_depth: int = 5, threads: int = 1,
           background: tuple[int, int, int] = (0, 0, 0)) -> tuple[np.ndarray, np.ndarray]:
    """Trace ``meshes`` (view space = world, the default view) on a ``size`` square canvas
    of ``background``; returns colour (H, W, 3) and zbuf (H, W)."""
    builder = scenes.SceneBuilder()
    for vertices, faces, material in meshes:
        builder.add(vertices, faces, material, smooth=False)
    dirs = [np.asarray(d, dtype=np.float64) / np.linalg.norm(d) for d, _ in lights]
    light_scene = lighting.scene_of([ambient] * 3, np.array(dirs).reshape(-1, 3),
                                    [[c, c, c] for _, c in lights])
    canvas = Canvas(size, size, background)
    trace(canvas, camera.orthographic(size, size), light_scene, builder.build(), aa,
          max_depth, threads)
    return canvas.color, canvas.zbuf


def outline(mask: np.ndarray) -> np.ndarray:
    """The pixels of ``mask`` with a 4-neighbour outside it (the image border counts as
    outside)."""
    padded = np.pad(mask, 1, constant_values=False)
    inner = (padded[:-2, 1:-1] & padded[2:, 1:-1] & padded[1:-1, :-2] & padded[1:-1, 2:])
    return mask & ~inner


def near(mask: np.ndarray, distance: int = 1) -> np.ndarray:
    """``mask`` grown by ``distance`` pixels (8-connected)."""
    grown = mask.copy()
    padded = np.pad(mask, distance, constant_values=False)
    h, w = mask.shape
    for dy in range(2 * distance + 1):
        for dx in range(2 * distance + 1):
            grown |= padded[dy:dy + h, dx:dx + w]
    return grown


def outlines_agree(a: np.ndarray, b: np.ndarray) -> float:
    """The fraction of the outline pixels of either mask with an outline pixel of the other
    within 1 px."""
    oa, ob = outline(a), outline(b)
    total = int(oa.sum() + ob.sum())
    if total == 0:
        return 1.0
    return float(((oa & near(ob)).sum() + (ob & near(oa)).sum()) / total)
