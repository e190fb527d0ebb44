"""What is drawn over a finished picture: lines, curves and wireframe solids, kept in order.

Input: ``draw_edges`` and wireframe ``draw_mesh`` calls (world space), while a picture is made
at another resolution (``--aa``) or by another renderer (the ray tracer).
Knows: the calls, in order; nothing about how they are drawn.
Output: the calls made again on a rasterizer whose canvas holds the finished picture and its
depths, so they pass its z-buffer test as they would have.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from moviola.program.ops import Material, ShadingMode


class Target(Protocol):
    def draw_mesh(self, vertices_world: np.ndarray, faces: np.ndarray, material: Material,
                  shading: ShadingMode) -> None: ...

    def draw_edges(self, edges_world: np.ndarray, rgb: np.ndarray) -> None: ...


@dataclass
class Overlay:
    """The edge and wireframe calls of a frame, in order, to be made again on its picture."""

    calls: list[tuple[np.ndarray, np.ndarray, Material | None, ShadingMode | None]] = field(
        default_factory=list)

    def mesh(self, vertices_world: np.ndarray, faces: np.ndarray, material: Material,
             shading: ShadingMode) -> None:
        self.calls.append((vertices_world, faces, material, shading))

    def edges(self, edges_world: np.ndarray, rgb: np.ndarray) -> None:
        self.calls.append((edges_world, rgb, None, None))

    def draw_on(self, target: Target) -> None:
        for a, b, material, shading in self.calls:
            if material is None or shading is None:
                target.draw_edges(a, b)
            else:
                target.draw_mesh(a, b, material, shading)
