"""The faces of an indexed mesh, ``(V, 3)`` points + ``faces (F, 3) int32``: gathered and
culled one at a time (no ``(F, 3, 3)`` arrays), drawn as a wireframe, or summed into
per-vertex normals."""

from __future__ import annotations

import math

import numpy as np

from moviola.render._kernels.jit import _jit, _jit_inline, _kernel
from moviola.render._kernels.lines import _segment

# --- Indexed meshes ------------------------------------------------------------------------
# One pass over ``faces (F, 3) int32`` into per-vertex arrays ``(V, 3)``: each face's corners
# are gathered into a small scratch array, culled, lit and filled, so no (F, 3, 3) arrays are
# built. A face with an index outside 0..V-1 is skipped (no out-of-bounds read).


@_jit
def _gather(points: np.ndarray, faces: np.ndarray, f: int, out: np.ndarray) -> bool:
    """Copy the three points of face ``f`` into ``out (3, 3)``; False for a bad index."""
    n = points.shape[0]
    for v in range(3):
        k = faces[f, v]
        if k < 0 or k >= n:
            return False
        out[v, 0] = points[k, 0]
        out[v, 1] = points[k, 1]
        out[v, 2] = points[k, 2]
    return True


@_jit
def _cross(t: np.ndarray) -> tuple[float, float, float]:
    """(p1 - p0) x (p2 - p0) of ``t (3, 3)``, in ``np.cross``'s order of operations."""
    a0, a1, a2 = t[1, 0] - t[0, 0], t[1, 1] - t[0, 1], t[1, 2] - t[0, 2]
    b0, b1, b2 = t[2, 0] - t[0, 0], t[2, 1] - t[0, 1], t[2, 2] - t[0, 2]
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@_jit_inline
def _face(screen: np.ndarray, faces: np.ndarray, f: int, tri: np.ndarray) -> tuple[bool, int]:
    """Gather face ``f`` into ``tri``: (drawn?, 1 if it has a non-finite coordinate else 0).

    Drawn: its indices are good and it is counter-clockwise seen from +z (z of
    (p1 - p0) x (p2 - p0) > 0, False for NaN).
    """
    if not _gather(screen, faces, f, tri):
        return False, 0
    for v in range(3):
        for c in range(3):
            if not math.isfinite(tri[v, c]):
                return _cross(tri)[2] > 0.0, 1
    return _cross(tri)[2] > 0.0, 0


@_kernel
def wireframe_kernel(color: np.ndarray, zbuf: np.ndarray, screen: np.ndarray,
                     faces: np.ndarray, rgb: np.ndarray) -> int:
    """Draw the edges 0-1, 1-2, 2-0 of each front face in ``rgb (3,) uint8``; returns the
    count of faces with a non-finite screen coordinate (their non-finite edges are skipped)."""
    tri = np.empty((3, 3))
    r, g, b = rgb[0], rgb[1], rgb[2]
    dropped = 0
    for f in range(faces.shape[0]):
        drawn, bad = _face(screen, faces, f, tri)
        dropped += bad
        if drawn:
            for e in range(3):
                p, q = e, (e + 1) % 3
                _segment(color, zbuf, tri[p, 0], tri[p, 1], tri[p, 2],
                         tri[q, 0], tri[q, 1], tri[q, 2], r, g, b)
    return dropped


@_kernel
def vertex_normals_kernel(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """``(V, 3)`` unit normals: each vertex's normalised sum of its faces' (p1 - p0) x (p2 - p0)
    ((0, 0, 1) for none, a zero or a non-finite sum). Sums run corner by corner, face by face
    (the order of ``np.add.at`` per corner), so the bits match the NumPy formulation."""
    nv = vertices.shape[0]
    nf = faces.shape[0]
    per_face = np.zeros((nf, 3))
    ok = np.zeros(nf, dtype=np.bool_)
    t = np.empty((3, 3))
    for f in range(nf):
        if _gather(vertices, faces, f, t):
            ok[f] = True
            per_face[f, 0], per_face[f, 1], per_face[f, 2] = _cross(t)
    sums = np.zeros((nv, 3))
    for corner in range(3):
        for f in range(nf):
            if ok[f]:
                k = faces[f, corner]
                sums[k, 0] += per_face[f, 0]
                sums[k, 1] += per_face[f, 1]
                sums[k, 2] += per_face[f, 2]
    out = np.zeros((nv, 3))
    for k in range(nv):
        x, y, z = sums[k, 0], sums[k, 1], sums[k, 2]
        length = math.sqrt(x * x + y * y + z * z)
        if length > 0.0:
            out[k, 0], out[k, 1], out[k, 2] = x / length, y / length, z / length
        else:
            out[k, 2] = 1.0
    return out

