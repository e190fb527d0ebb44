"""Scene building: every solid of a frame, as view-space triangles with materials and normals,
and one bounding volume hierarchy over them.

Input: indexed meshes in view space (``vertices_view (V, 3) float64``, ``faces (F, 3) int32``),
each with its ``ops.Material``, its ``Skin`` if its faces have materials or a texture of
their own, and whether it is smooth (Gouraud, Phong, raytrace: vertex normals) or flat (face
normals).
Knows: the kernels' layout (``_kernels/trace.pyx``): triangles and normals as ``(T, 9)`` rows
in the BVH's order, materials as ``(M, 13)`` rows (ka, kd, ks, reflect, transmit, ior, shine),
texture coordinates as ``(T, 6)`` rows and each triangle's texture as (first level, levels)
into the frame's textures' pyramids laid end to end;
which triangles cannot be traced (a non-finite or astronomically far vertex: dropped and
counted, as the rasterizer does); the offset secondary rays start from, relative to the scene.
Output: ``TraceScene``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from moviola.geometry.textures import Skin, Texture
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
    space and C-contiguous; ``eps`` the ray offset; ``dropped`` triangles left out.
    Textures: ``uvs (T, 6)`` the corners' (u, v); ``texture (T,) int32`` into ``textures``
    (-1: none); ``tex (T, 2) int32`` the same as (first level, levels) into ``levels (L, 3)``
    over ``texels`` (every texture's pyramid, end to end: ``pack``)."""

    tris: np.ndarray
    normals: np.ndarray
    mat: np.ndarray
    materials: np.ndarray
    bounds: np.ndarray
    links: np.ndarray
    eps: float
    dropped: int
    smooth: np.ndarray  # (T,) bool: vertex normals (else the face normal at every vertex)
    uvs: np.ndarray
    texture: np.ndarray
    textures: tuple[Texture, ...]
    tex: np.ndarray
    texels: np.ndarray
    levels: np.ndarray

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
    uvs: list[np.ndarray] = field(default_factory=list)
    texture: list[np.ndarray] = field(default_factory=list)
    materials: dict[ops.Material, int] = field(default_factory=dict)
    textures: dict[int, tuple[int, Texture]] = field(default_factory=dict)  # by id: index
    dropped: int = 0

    def add(self, vertices_view: np.ndarray, faces: np.ndarray, material: ops.Material,
            smooth: bool, skin: Skin | None = None) -> None:
        """One solid: ``vertices_view (V, 3)``, ``faces (F, 3)`` (bad indices are errors),
        its faces coloured by ``skin`` where it has one."""
        vertices_view = np.ascontiguousarray(vertices_view, dtype=np.float64).reshape(-1, 3)
        faces = np.ascontiguousarray(faces, dtype=np.int32).reshape(-1, 3)
        tris = vertices_view[faces]  # (F, 3, 3)
        if smooth:
            normals = lighting.vertex_normals(vertices_view, faces)[faces]
        else:
            face = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
            normals = np.repeat(face[:, None, :], 3, axis=1)
        uvs = skin.uv if skin is not None else np.zeros((len(faces), 3, 2))
        ok = np.all(np.abs(tris) < FAR, axis=(1, 2))  # also drops NaN
        self.dropped += int(len(tris) - ok.sum())
        for picked, own, texture in lighting.painted(len(faces), material, skin):
            picked = picked[ok[picked]]
            index = self.materials.setdefault(own, len(self.materials))
            slot = -1
            if texture is not None:
                slot = self.textures.setdefault(id(texture), (len(self.textures), texture))[0]
            self.tris.append(tris[picked].reshape(-1, 9))
            self.normals.append(np.nan_to_num(normals[picked]).reshape(-1, 9))
            self.uvs.append(np.asarray(uvs[picked], dtype=np.float64).reshape(-1, 6))
            self.mat.append(np.full(len(picked), index, dtype=np.int32))
            self.texture.append(np.full(len(picked), slot, dtype=np.int32))
            self.smooth.append(np.full(len(picked), smooth, dtype=bool))

    def build(self) -> TraceScene:
        """The frame's scene: the triangles in the BVH's order."""
        tris = np.concatenate([np.zeros((0, 9)), *self.tris])
        normals = np.concatenate([np.zeros((0, 9)), *self.normals])
        mat = np.concatenate([np.zeros(0, dtype=np.int32), *self.mat])
        smooth = np.concatenate([np.zeros(0, dtype=bool), *self.smooth])
        uvs = np.concatenate([np.zeros((0, 6)), *self.uvs])
        texture = np.concatenate([np.zeros(0, dtype=np.int32), *self.texture])
        bounds, links, order = build_bvh(tris.reshape(-1, 3, 3))
        rows = [material_row(m) for m in self.materials] or [[0.0] * 13]
        size = float(np.abs(bounds[0]).max()) if len(tris) else 1.0
        textures = tuple(t for _, t in sorted(self.textures.values(), key=lambda e: e[0]))
        texels, levels, spans = pack(textures)
        tex = np.where(texture[:, None] >= 0, spans[np.maximum(texture, 0)], [-1, 0])
        return TraceScene(np.ascontiguousarray(tris[order]),
                          np.ascontiguousarray(normals[order]),
                          np.ascontiguousarray(mat[order]),
                          np.ascontiguousarray(rows, dtype=np.float64), bounds, links,
                          EPS * max(1.0, size), self.dropped, smooth[order],
                          np.ascontiguousarray(uvs[order]), np.ascontiguousarray(texture[order]),
                          textures, np.ascontiguousarray(tex[order], dtype=np.int32),
                          texels, levels)


def pack(textures: tuple[Texture, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every texture's pyramid end to end: ``texels (N,) uint8``, ``levels (L, 3) int64``
    (offsets into the whole), and each texture's ``(first level, levels) (K, 2) int32``; with
    no texture, one black texel (the kernel reads none)."""
    if not textures:
        return (np.zeros(3, dtype=np.uint8), np.array([[0, 1, 1]], dtype=np.int64),
                np.zeros((1, 2), dtype=np.int32))
    texels = np.concatenate([t.texels for t in textures])
    offsets = np.cumsum([0] + [len(t.texels) for t in textures[:-1]])
    levels = np.concatenate([t.levels + [o, 0, 0] for t, o in zip(textures, offsets,
                                                                  strict=True)])
    counts = np.array([len(t.levels) for t in textures])
    spans = np.stack([np.cumsum(counts) - counts, counts], axis=1).astype(np.int32)
    return texels, np.ascontiguousarray(levels, dtype=np.int64), spans
