"""The Phong reflection model of the course notes, vectorised over many normals.

Input: normals (per face or per vertex), the scene's lights and ambient colour, a material.
Knows: the lighting equation, per colour channel c,

    I_c = ambient_c ka_c + sum over lights [ C_c kd_c max(N.L, 0) + C_c ks_c max(R.V, 0)^E ]

with N, L, V unit vectors, R = 2 (N.L) N - L, the view vector V = (0, 0, 1) and E the
material's ``shine`` (4, the course's exponent, unless a ``finish`` says otherwise); the result is
clamped to [0, 255]. Choice for lights behind the surface (N.L <= 0): the diffuse term is 0 and
the specular term is taken as it falls out of the formula with R.V clamped at 0 (no extra cut).
A zero (or non-finite) normal is treated as (0, 0, 1).
``_kernels.triangles._phong`` evaluates the very same operations per pixel, in the same order, so
a Phong pixel equals ``shade`` of its interpolated normal bit for bit.
A textured surface reflects its texel t with ka = kd = t / 255 and the default ks:
``light_terms`` splits the equation into what t multiplies and what it does not.
Output: colours ``(n, 3) float64`` in [0, 255]; the scene packed for the kernels
(``LightingScene``: lights as one ``(L, 6)`` array); vertex normals (the sums run in
``_kernels.vertex_normals_kernel``: one pass, no ``np.add.at``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from moviola.geometry.textures import Skin, Texture
from moviola.program import ops
from moviola.record import IdentityRecord, record
from moviola.render import _kernels


@record
class LightingScene(IdentityRecord):
    """``ambient (3,)`` and ``lights (L, 6)``: per light the unit vector towards it, then its
    colour; float64 and C-contiguous, so they go straight into the kernels."""

    ambient: np.ndarray
    lights: np.ndarray

    @property
    def light_dirs(self) -> np.ndarray:
        """``(L, 3)`` unit vectors towards the lights."""
        return self.lights[:, :3]

    @property
    def light_colors(self) -> np.ndarray:
        """``(L, 3)`` the lights' colours."""
        return self.lights[:, 3:]


def scene_of(ambient: Sequence[float] | np.ndarray, light_dirs: Sequence[Sequence[float]] |
             np.ndarray, light_colors: Sequence[Sequence[float]] | np.ndarray) -> LightingScene:
    """A scene from ``ambient (3,)``, unit ``light_dirs (L, 3)`` and ``light_colors (L, 3)``
    as they are (no normalising), or a ValueError."""
    dirs = np.asarray(light_dirs, dtype=np.float64).reshape(-1, 3)
    colors = np.asarray(light_colors, dtype=np.float64).reshape(-1, 3)
    if dirs.shape != colors.shape:
        raise ValueError(f"{len(dirs)} light directions for {len(colors)} colours")
    return LightingScene(np.ascontiguousarray(np.asarray(ambient, dtype=np.float64).reshape(3)),
                         np.ascontiguousarray(np.concatenate([dirs, colors], axis=1)))


def material_array(material: ops.Material) -> np.ndarray:
    """``(3, 3) float64``: rows ka, kd, ks; columns r, g, b."""
    return np.array([material.ka, material.kd, material.ks], dtype=np.float64)


def kernel_material(material: ops.Material) -> np.ndarray:
    """What the fills take: ``material_array``, and a fourth row ``(shine, 0, 0)`` when a
    finish sets an exponent other than the course's 4."""
    rows = material_array(material)
    if material.shine == ops.DEFAULT_SHINE:
        return rows
    return np.vstack([rows, [material.shine, 0.0, 0.0]])


def painted(faces: int, material: ops.Material, skin: Skin | None
            ) -> list[tuple[np.ndarray, ops.Material, Texture | None]]:
    """The faces of a mesh of ``faces`` faces drawn in ``material`` with ``skin``, by what
    colours them: (face indices ``(k,) int64``, material, texture or None). A paint's colour
    Kd is ka and kd, its ks and exponent ``material``'s (MDL.md, Textures); a texture's
    faces take ka = kd = the texel there; faces of no paint (-1) are in ``material``."""
    if skin is None:
        return [(np.arange(faces), material, None)]
    out: list[tuple[np.ndarray, ops.Material, Texture | None]] = []
    for index in range(-1, len(skin.groups)):
        picked = np.flatnonzero(skin.face_group == index)
        if len(picked) == 0:
            continue
        if index < 0:
            out.append((picked, material, None))
            continue
        paint = skin.groups[index]
        own = ops.Material(paint.name, paint.color, paint.color, material.ks,
                           shine=material.shine)
        out.append((picked, own, paint.texture))
    return out


def specular(material: ops.Material) -> np.ndarray:
    """``(4,)``: ks (r, g, b) and the exponent, what a textured fill takes of ``material``."""
    return np.array([*material.ks, material.shine], dtype=np.float64)


def scene_from(lights: Sequence[ops.Light], ambient: Sequence[float]) -> LightingScene:
    """Pack lights into arrays, normalising directions (a zero direction is dropped)."""
    dirs = np.array([light.direction for light in lights], dtype=np.float64).reshape(-1, 3)
    colors = np.array([light.color for light in lights], dtype=np.float64).reshape(-1, 3)
    lengths = np.sqrt((dirs * dirs).sum(axis=1))
    keep = lengths > 0
    return scene_of(ambient, dirs[keep] / lengths[keep, None], colors[keep])


def _unit(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Components of the normalised normals (zero/NaN -> (0, 0, 1)), the kernel's operations."""
    nx, ny, nz = normals[:, 0], normals[:, 1], normals[:, 2]
    length = np.sqrt(nx * nx + ny * ny + nz * nz)
    ok = length > 0.0
    safe = np.where(ok, length, 1.0)
    return (np.where(ok, nx / safe, 0.0), np.where(ok, ny / safe, 0.0),
            np.where(ok, nz / safe, 1.0))


def shade(normals: np.ndarray, scene: LightingScene, material: np.ndarray,
          shine: float = ops.DEFAULT_SHINE) -> np.ndarray:
    """Colours ``(n, 3) float64`` in [0, 255] for ``normals (n, 3)`` (any length).

    ``material (3, 3)`` rows ka, kd, ks; ``shine`` the specular exponent (a finish's). The loop
    is over lights (few); each line is the same IEEE operation as in ``_kernels._phong`` so
    both give identical numbers (for the course's exponent 4, the only one the kernels know).
    """
    normals = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    nx, ny, nz = _unit(normals)
    ka, kd, ks = material[0], material[1], material[2]
    out = np.empty((normals.shape[0], 3), dtype=np.float64)
    out[:] = scene.ambient * ka
    for lx, ly, lz, *lc in scene.lights:
        ndl = nx * lx + ny * ly + nz * lz
        rv = 2.0 * ndl * nz - lz  # R.V with R = 2(N.L)N - L, V = (0, 0, 1)
        diffuse = np.where(ndl > 0.0, ndl, 0.0)
        t = np.where(rv > 0.0, rv, 0.0)
        t2 = t * t
        spec = t2 * t2 if shine == ops.DEFAULT_SHINE else t ** shine
        for c in range(3):
            out[:, c] = out[:, c] + lc[c] * kd[c] * diffuse
            out[:, c] = out[:, c] + lc[c] * ks[c] * spec
    return np.clip(out, 0.0, 255.0)


def light_terms(normals: np.ndarray, scene: LightingScene, ks: np.ndarray,
                shine: float = ops.DEFAULT_SHINE) -> np.ndarray:
    """``(n, 6) float64`` per normal: A (3), the light a texel's colour reflects,
    ``ambient + sum of C max(N.L, 0)``, and S (3), the specular ``sum of C ks max(R.V, 0)^E``:
    a textured pixel is ``t / 255 * A + S`` (ka = kd = t / 255; not clamped here). The
    operations of ``_kernels.triangles._light_terms``, in its order."""
    normals = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    nx, ny, nz = _unit(normals)
    out = np.zeros((normals.shape[0], 6), dtype=np.float64)
    out[:, :3] = scene.ambient
    for lx, ly, lz, *lc in scene.lights:
        ndl = nx * lx + ny * ly + nz * lz
        rv = 2.0 * ndl * nz - lz
        diffuse = np.where(ndl > 0.0, ndl, 0.0)
        t = np.where(rv > 0.0, rv, 0.0)
        t2 = t * t
        spec = t2 * t2 if shine == ops.DEFAULT_SHINE else t ** shine
        for c in range(3):
            out[:, c] = out[:, c] + lc[c] * diffuse
            out[:, 3 + c] = out[:, 3 + c] + lc[c] * ks[c] * spec
    return out


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """``vertices (V, 3) float64``, ``faces (F, 3) int32`` -> ``(V, 3)`` unit normals.

    Each vertex gets the normalised sum of the un-normalised normals of its faces (so larger
    faces weigh more); a vertex with no faces or a zero sum gets (0, 0, 1).
    """
    vertices = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3)
    faces = np.ascontiguousarray(faces, dtype=np.int32).reshape(-1, 3)
    if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
        raise IndexError("face index out of range of the vertices")
    normals: np.ndarray = _kernels.vertex_normals_kernel(vertices, faces)
    return normals
