"""The earlier assignments' picture: one global matrix and an edge/polygon list (notes §5.1).

Input: world-space edges ``(n, 2, 3)`` and meshes ``vertices (V, 3)`` + ``faces (F, 3)``, as the
interpreter makes them, ``(4, 4)`` matrices, and a renderer to draw the list on.
Knows: MDL.md's rules for scripts that use ``ident`` or ``apply``: ``move``, ``scale`` and
``rotate`` left-multiply the global matrix T (T ← M·T, so they act in the order written, and
``apply`` after translate, scale, rotate is the notes' E₃ = R·S·T·E₀); ``apply`` transforms
everything in the list by T (T stays); ``clear`` empties the list; ``display`` and ``save`` draw
the list on a fresh canvas, in the order it was added.
Output: the list drawn on the renderer (``draw_on``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from moviola.geometry import transforms
from moviola.geometry.textures import Skin
from moviola.program.ops import Material, ShadingMode
from moviola.render.rasterizer import Renderer


@dataclass
class _Edges:
    """Edges of one colour, in world space."""

    edges_world: np.ndarray  # (n, 2, 3)
    rgb: np.ndarray  # (3,) uint8


@dataclass
class _Mesh:
    """Triangles of one material, in world space."""

    vertices_world: np.ndarray  # (V, 3)
    faces: np.ndarray  # (F, 3) int32
    material: Material
    shading: ShadingMode  # the mode in force when the shape was added
    skin: Skin | None = None  # its faces' own materials or texture


class Picture:
    """T and the edge/polygon list of one frame of a legacy script.

    It takes the interpreter's ``draw_mesh``/``draw_edges`` calls in place of a renderer: a shape
    is listed, not drawn, until ``draw_on``.
    """

    def __init__(self) -> None:
        self.transform = transforms.identity()
        self._items: list[_Edges | _Mesh] = []

    def ident(self) -> None:
        self.transform = transforms.identity()

    def compose(self, matrix: np.ndarray) -> None:
        """T ← M·T: ``matrix (4, 4)`` acts after the transforms already in T."""
        self.transform = np.asarray(matrix, dtype=np.float64) @ self.transform

    def draw_mesh(self, vertices_world: np.ndarray, faces: np.ndarray, material: Material,
                  shading: ShadingMode, skin: Skin | None = None) -> None:
        self._items.append(_Mesh(np.array(vertices_world, dtype=np.float64), faces, material,
                                 shading, skin))

    def draw_edges(self, edges_world: np.ndarray, rgb: np.ndarray) -> None:
        self._items.append(_Edges(np.array(edges_world, dtype=np.float64), rgb))

    def apply(self) -> None:
        """Transform every listed point by T."""
        for item in self._items:
            if isinstance(item, _Edges):
                item.edges_world = transforms.apply(self.transform, item.edges_world)
            else:
                item.vertices_world = transforms.apply(self.transform, item.vertices_world)

    def clear(self) -> None:
        self._items.clear()

    def draw_on(self, renderer: Renderer) -> None:
        """Wipe the renderer's canvas, then draw the list on it."""
        renderer.clear()
        for item in self._items:
            if isinstance(item, _Edges):
                renderer.draw_edges(item.edges_world, item.rgb)
            else:
                renderer.draw_mesh(item.vertices_world, item.faces, item.material,
                                   item.shading, item.skin)
