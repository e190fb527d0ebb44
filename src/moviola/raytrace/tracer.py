"""The ray-tracing renderer: collects a frame's calls, traces them when the picture is asked for.

Input: the interpreter's calls (``draw_mesh`` and ``draw_edges`` in world space, as the
rasterizer gets them), the canvas, the view, the packed lights, the samples per pixel side and
the ray depth.
Knows: which calls join the traced scene (solids, in every mode but wireframe) and which are
drawn over the traced picture through its depth by the rasterizer (lines, curves, wireframe
solids: ``render.overlay``); when to trace again (only after new calls).
Output: the canvas's colour and z-buffer (the rasterizer's conventions: z, or 1 / depth in
perspective), like the rasterizer's.
"""

from __future__ import annotations

import time

import numpy as np

from moviola.geometry.textures import Skin
from moviola.program.ops import Material, ShadingMode
from moviola.raytrace import build as scenes
from moviola.raytrace._kernels.trace import trace_kernel
from moviola.render import camera, lighting, primitives
from moviola.render.canvas import Canvas
from moviola.render.overlay import Overlay
from moviola.render.rasterizer import Rasterizer


def traced_space(view: camera.View, vertices_world: np.ndarray) -> np.ndarray:
    """World -> the space rays are traced in: view space in perspective; screen space for the
    orthographic view (its framing's uniform scale and offset applied, so rays go straight
    down -z through pixel centres and depths are the rasterizer's screen z)."""
    vertices_view = camera.to_view(view, vertices_world)
    return vertices_view if view.perspective else camera.view_to_screen(view, vertices_view)


def trace(canvas: Canvas, view: camera.View, lights: lighting.LightingScene,
          scene: scenes.TraceScene, aa: int = 1, max_depth: int = 5, threads: int = 1) -> None:
    """Trace ``scene`` into ``canvas`` (every pixel written), ``aa`` x ``aa`` samples each; a
    ray that hits nothing sees the canvas's background."""
    if aa < 1 or max_depth < 0:
        raise ValueError(f"aa must be >= 1 and max_depth >= 0, got {aa}, {max_depth}")
    trace_kernel(canvas.color, canvas.zbuf, scene.tris, scene.normals, scene.mat,
                 scene.materials, scene.bounds, scene.links, scene.uvs, scene.tex,
                 scene.texels, scene.levels,
                 np.ascontiguousarray(lights.lights, dtype=np.float64).reshape(-1, 6),
                 np.ascontiguousarray(lights.ambient, dtype=np.float64),
                 np.asarray(canvas.background, dtype=np.float64), scene.eps, max_depth, aa,
                 int(view.perspective), float(view.focal),
                 scene.z_max + 1.0 + 1e-3 * abs(scene.z_max), max(1, threads))


class RayTracer:
    """The ``Renderer`` of a frame drawn with ``shading raytrace``."""

    def __init__(self, canvas: Canvas, view: camera.View, lights: lighting.LightingScene,
                 aa: int = 1, max_depth: int = 5, threads: int = 1) -> None:
        self.canvas = canvas
        self.view = view
        self.lights = lights
        self.aa, self.max_depth, self.threads = aa, max_depth, threads
        self.raster = Rasterizer(canvas, view, lights)  # draws the overlay
        self.overlay = Overlay()
        self.builder = scenes.SceneBuilder()
        self.traced = False
        self.scene_dropped = 0
        self.scene_counts = primitives.new_counts()  # the traced triangles and pixels
        self.trace_seconds = 0.0

    @property
    def dropped(self) -> int:
        return self.raster.dropped + self.scene_dropped

    @property
    def counts(self) -> np.ndarray:
        """What was drawn (``primitives.COUNTS``): the triangles traced as drawn (none culled),
        every pixel of the canvas written once, and the overlay's."""
        return self.scene_counts + self.raster.counts

    @property
    def fill_seconds(self) -> float:
        return self.trace_seconds + self.raster.fill_seconds

    def draw_mesh(self, vertices_world: np.ndarray, faces: np.ndarray, material: Material,
                  shading: ShadingMode, skin: Skin | None = None) -> None:
        if shading == "wireframe":
            self.overlay.mesh(vertices_world, faces, material, shading)
        elif len(faces):
            self.builder.add(traced_space(self.view, vertices_world), faces, material,
                             smooth=shading != "flat", skin=skin)
        self.traced = False

    def draw_edges(self, edges_world: np.ndarray, rgb: np.ndarray) -> None:
        self.overlay.edges(edges_world, rgb)
        self.traced = False

    def finish(self) -> None:
        """Trace the solids so far, then draw the overlay over them (once per change)."""
        if self.traced:
            return
        scene = self.builder.build()
        self.scene_dropped = scene.dropped
        started = time.perf_counter()
        trace(self.canvas, self.view, self.lights, scene, self.aa, self.max_depth, self.threads)
        self.trace_seconds += time.perf_counter() - started
        self.scene_counts[:] = 0
        self.scene_counts[0], self.scene_counts[2] = len(scene.tris), scene.dropped
        self.scene_counts[3] = self.canvas.width * self.canvas.height
        self.raster.dropped = 0
        self.raster.counts[:] = 0
        self.overlay.draw_on(self.raster)
        self.traced = True

    def snapshot(self) -> np.ndarray:
        self.finish()
        return self.canvas.image().copy()

    def clear(self) -> None:
        self.builder = scenes.SceneBuilder()
        self.overlay = Overlay()
        self.canvas.clear()
        self.traced = False
