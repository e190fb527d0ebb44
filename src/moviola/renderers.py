"""Which renderer draws a frame: the rasterizer, the rasterizer anti-aliased, or the ray tracer.

Input: the program, the frame's canvas, view and packed lights, the render settings.
Knows: that a frame with ``shading raytrace`` anywhere is ray traced whole (MDL.md); that
``--aa N`` > 1 samples N×N per pixel; how many threads a traced frame may use (all cores for
a still or a serial animation, one when frames already run on worker threads).
Output: a ``Renderer`` with a ``dropped`` count.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

from moviola.program import ops
from moviola.render import camera, lighting
from moviola.render.canvas import Canvas
from moviola.render.rasterizer import Rasterizer
from moviola.settings import RenderSettings

if TYPE_CHECKING:
    from moviola.raytrace.tracer import RayTracer
    from moviola.render.supersample import Supersampled


def ray_traced(program: ops.Program) -> bool:
    return any(isinstance(op, ops.SetShading) and op.mode == "raytrace" for op in program.ops)


def renderer_for(program: ops.Program, canvas: Canvas, view: camera.View,
                 lights: lighting.LightingScene, settings: RenderSettings
                 ) -> Rasterizer | Supersampled | RayTracer:
    if ray_traced(program):
        from moviola.raytrace.tracer import RayTracer  # a rasterized still never loads it

        serial = program.frames == 1 or settings.workers == 1
        threads = (os.cpu_count() or 1) if serial else 1
        return RayTracer(canvas, view, lights, settings.aa, settings.max_depth, threads)
    if settings.aa > 1:
        from moviola.render.supersample import Supersampled  # and its overlay: --aa only

        return Supersampled(canvas, view, lights, settings.aa)
    return Rasterizer(canvas, view, lights)
