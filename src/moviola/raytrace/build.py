"""Scene building: every solid of a frame, as view-space triangles with materials and normals,
and one bounding volume hierarchy over them.

Input: indexed meshes in view space (``vertices_view (V, 3) float64``, ``faces (F, 3) int32``),
each with its ``ops.Material`` and whether it is smooth (Gouraud, Phong, raytrace: vertex
normals) or flat (face normals).
Knows: the kernels' layout (``_kernels/trace.pyx``): triangles and normals as ``(T, 9)`` rows
in the BVH's order, materials as ``(M, 13)`` rows (ka, kd, ks, reflect, transmit, ior, shine);
which triangles cannot be traced (a non-finite or astronomically far vertex: dropped and
counted, as the rasterizer does); the offset secondary rays start from, relative to the scene.
Output: ``TraceScene``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from moviola.program import ops
from moviola.raytrace._kernels.bvh import build_bvh
from moviola.render import lighting

FAR = 1e100  # beyond this a coordinate is not traced (products of two would overflow)
EPS = 1e-7  # ray offsets, as a fraction of the scene's largest coordinate


def material_row(material: ops.Material) -> list[float]:
    """The 13 numbers of a material in the kernel's order."""
    return [*material.ka, *material.kd, *material.ks, material.reflect, material.transmit,
            material.ior, material.shine]


@dataclass(frozen=True, eq=False)
class TraceScene:
    """``tris (T, 9)``, ``normals (T, 9)`` (per vertex, unit or zero), ``mat (T,) int32`` into
    ``materials (M, 13)``, the BVH ``bounds (N, 6)`` + ``links (N, 2) int32``, all in view
    space and C-contiguous; ``eps`` the ray offset; ``dropped`` triangles left out."""

    tris: np.ndarray
    normals: np.ndarray
    mat: np.ndarray
    materials: np.ndarray
    bounds: np.ndarray
    links: np.ndarray
    eps: float
    dropped: int
    smooth: np.ndarray  # (T,) bool: vertex normals (else the face normal at every vertex)

    @property
    def z_max(self) -> float:
        """The largest z of any triangle (orthographic rays start above it)."""
        return float(self.bounds[0, 5]) if len(self.tris) else 0.0


@dataclass
class SceneBuilder:
    """Collects the solids of one frame; ``build`` makes the scene."""

    tris: list[np.ndarray] = field(default_factory=list)
    normals: list[np.ndarray] = field(default_factory=list)
    mat: list[np.ndarray] = field(default_factory=list)
    smooth: list[np.ndarray] = field(default_factory=list)
    materials: dict[ops.Material, int] = field(default_factory=dict)
    dropped: int = 0

    def add(self, vertices_view: np.ndarray, faces: np.ndarray, material: ops.Material,
            smooth: bool) -> None:
        """One solid: ``vertices_view (V, 3)``, ``faces (F, 3)`` (bad indices are errors)."""
        vertices_view = np.ascontiguousarray(vertices_view, dtype=np.float64).reshape(-1, 3)
        faces = np.ascontiguousarray(faces, dtype=np.int32).reshape(-1, 3)
        tris = vertices_view[faces]  # (F, 3, 3)
        if smooth:
            normals = lighting.vertex_normals(vertices_view, faces)[faces]
        else:
            face = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
            normals = np.repeat(face[:, None, :], 3, axis=1)
        ok = (np.abs(tris) < FAR).all(axis=(1, 2))  # also drops NaN
        self.dropped += int(len(tris) - ok.sum())
        index = self.materials.setdefault(material, len(self.materials))
        self.tris.append(tris[ok].reshape(-1, 9))
        self.normals.append(np.nan_to_num(normals[ok]).reshape(-1, 9))
        self.mat.append(np.full(int(ok.sum()), index, dtype=np.int32))
        self.smooth.append(np.full(int(ok.sum()), smooth, dtype=bool))

    def build(self) -> TraceScene:
        """The frame's scene: the triangles in the BVH's order."""
        tris = np.concatenate([np.zeros((0, 9)), *self.tris])
        normals = np.concatenate([np.zeros((0, 9)), *self.normals])
        mat = np.concatenate([np.zeros(0, dtype=np.int32), *self.mat])
        smooth = np.concatenate([np.zeros(0, dtype=bool), *self.smooth])
        bounds, links, order = build_bvh(tris.reshape(-1, 3, 3))
        rows = [material_row(m) for m in self.materials] or [[0.0] * 13]
        size = float(np.abs(bounds[0]).max()) if len(tris) else 1.0
        return TraceScene(np.ascontiguousarray(tris[order]),
                          np.ascontiguousarray(normals[order]),
                          np.ascontiguousarray(mat[order]),
                          np.ascontiguousarray(rows, dtype=np.float64), bounds, links,
                          EPS * max(1.0, size), self.dropped, smooth[order])
