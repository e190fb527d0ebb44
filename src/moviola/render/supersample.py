"""Anti-aliasing for the rasterizer (``--aa N``): solids drawn on an N× larger canvas, each
pixel the mean of its N×N sub-pixels, lines and curves drawn over it at the final size.

Input: the interpreter's calls, the canvas, the view, the packed lights, N.
Knows: the stratified pattern (sub-pixel k of n of pixel i has its centre at
i + (k + 0.5) / n - 0.5 — the ray tracer's samples too); the box filter (the sum of the
sub-pixels' bytes, floor-divided by N², per channel); the depth of a pixel (its nearest
sub-pixel's, so lines pass the z-test where any sub-pixel of a solid stood in front).
Output: the canvas's colour and z-buffer, deterministic (integer arithmetic).
"""

from __future__ import annotations

import numpy as np

from moviola.geometry.textures import Skin
from moviola.program.ops import Material, ShadingMode
from moviola.render import camera, lighting
from moviola.render.canvas import Canvas
from moviola.render.overlay import Overlay
from moviola.render.rasterizer import Rasterizer


def box_filter(color: np.ndarray, zbuf: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``color (nH, nW, 3) uint8``, ``zbuf (nH, nW)`` -> ``(H, W, 3) uint8``, ``(H, W)``."""
    h, w = color.shape[0] // n, color.shape[1] // n
    # Summed as uint32 (at most 255 * 16 * 16) as it is read: no copy of the samples.
    blocks = color.reshape(h, n, w, n, 3).sum(axis=(1, 3), dtype=np.uint32)
    depth = zbuf.reshape(h, n, w, n).max(axis=(1, 3))
    return (blocks // (n * n)).astype(np.uint8), depth


class Supersampled:
    """A ``Renderer``: the rasterizer at N×N samples per pixel."""

    def __init__(self, canvas: Canvas, view: camera.View, lights: lighting.LightingScene,
                 samples: int) -> None:
        self.canvas = canvas
        self.fine = Rasterizer(Canvas(canvas.width * samples, canvas.height * samples,
                                      canvas.background), view,
                               lights, samples)
        self.coarse = Rasterizer(canvas, view, lights)
        self.samples = samples
        self.overlay = Overlay()
        self.done = False

    @property
    def dropped(self) -> int:
        return self.fine.dropped + self.coarse.dropped

    @property
    def counts(self) -> np.ndarray:
        """What was drawn (``primitives.COUNTS``): solids' pixels are samples."""
        return self.fine.counts + self.coarse.counts

    @property
    def fill_seconds(self) -> float:
        return self.fine.fill_seconds + self.coarse.fill_seconds

    def draw_mesh(self, vertices_world: np.ndarray, faces: np.ndarray, material: Material,
                  shading: ShadingMode, skin: Skin | None = None) -> None:
        if shading == "wireframe":
            self.overlay.mesh(vertices_world, faces, material, shading)
        else:
            self.fine.draw_mesh(vertices_world, faces, material, shading, skin)
        self.done = False

    def draw_edges(self, edges_world: np.ndarray, rgb: np.ndarray) -> None:
        self.overlay.edges(edges_world, rgb)
        self.done = False

    def finish(self) -> None:
        if self.done:
            return
        color, depth = box_filter(self.fine.canvas.color, self.fine.canvas.zbuf, self.samples)
        self.canvas.color[...] = color
        self.canvas.zbuf[...] = depth
        self.coarse.dropped = 0
        self.coarse.counts[:] = 0
        self.overlay.draw_on(self.coarse)
        self.done = True

    def snapshot(self) -> np.ndarray:
        self.finish()
        return self.canvas.image().copy()

    def clear(self) -> None:
        self.fine.clear()
        self.canvas.clear()
        self.overlay = Overlay()
        self.done = False
