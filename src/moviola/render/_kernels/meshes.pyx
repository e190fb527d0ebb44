# cython: language_level=3
"""The faces of an indexed mesh, ``(V, 3)`` points + ``faces (F, 3) int32``: gathered and
culled one at a time (no ``(F, 3, 3)`` arrays; the helpers are in ``meshes.pxd``, shared with
the fills), drawn as a wireframe, or summed into per-vertex normals. A face with an index
outside 0..V-1 is skipped (no out-of-bounds read)."""

import numpy as np

from libc.math cimport sqrt
from libc.stdint cimport int32_t, int64_t, uint8_t

from moviola.render._kernels.lines cimport _segment


def wireframe_kernel(uint8_t[:, :, ::1] color, double[:, ::1] zbuf,
                     const double[:, ::1] screen, const int32_t[:, ::1] faces,
                     const uint8_t[::1] rgb, int64_t[::1] counts=None) -> int:
    """Draw the edges 0-1, 1-2, 2-0 of each front face in ``rgb (3,) uint8``; returns the
    count of faces with a non-finite screen coordinate (their non-finite edges are skipped).
    Given ``counts (5,) int64``, adds to counts[0:4] the faces drawn, culled, non-finite and
    the pixels written (the layout of ``triangles``' counts)."""
    cdef double tri[9]
    cdef int64_t f, written
    cdef int64_t n[4]
    cdef int e, p, q
    if color.shape[0] != zbuf.shape[0] or color.shape[1] != zbuf.shape[1] or color.shape[2] != 3:
        raise ValueError("color must be (H, W, 3) for a zbuf (H, W)")
    if screen.shape[1] != 3 or faces.shape[1] != 3 or rgb.shape[0] != 3:
        raise ValueError("screen must be (V, 3), faces (F, 3) and rgb (3,)")
    if counts is not None and counts.shape[0] < 5:
        raise ValueError("counts must be (5,) int64")
    cdef uint8_t r = rgb[0], g = rgb[1], b = rgb[2]
    n[0] = n[1] = n[2] = n[3] = 0
    with nogil:
        for f in range(faces.shape[0]):
            if _face(screen, faces, f, tri, n):
                for e in range(3):
                    p = e
                    q = (e + 1) % 3
                    written = _segment(color, zbuf, tri[3 * p], tri[3 * p + 1], tri[3 * p + 2],
                                       tri[3 * q], tri[3 * q + 1], tri[3 * q + 2], r, g, b)
                    if written > 0:
                        n[3] += written
    if counts is not None:
        for e in range(4):
            counts[e] += n[e]
    return n[2]


cdef void _normals(const double[:, ::1] vertices, const int32_t[:, ::1] faces,
                   double[:, ::1] per_face, uint8_t[::1] ok, double[:, ::1] sums,
                   double[:, ::1] out) noexcept nogil:
    """The loops of ``vertex_normals_kernel``, into the zeroed arrays it made."""
    cdef int64_t nv = vertices.shape[0], nf = faces.shape[0], f, k
    cdef int corner
    cdef double t[9]
    cdef Vec3 c
    cdef double x, y, z, length
    for f in range(nf):
        if _gather(vertices, faces, f, t):
            ok[f] = 1
            c = _cross(t)
            per_face[f, 0] = c.x
            per_face[f, 1] = c.y
            per_face[f, 2] = c.z
    for corner in range(3):
        for f in range(nf):
            if ok[f]:
                k = faces[f, corner]
                sums[k, 0] += per_face[f, 0]
                sums[k, 1] += per_face[f, 1]
                sums[k, 2] += per_face[f, 2]
    for k in range(nv):
        x, y, z = sums[k, 0], sums[k, 1], sums[k, 2]
        length = sqrt(x * x + y * y + z * z)
        if length > 0.0:
            out[k, 0] = x / length
            out[k, 1] = y / length
            out[k, 2] = z / length
        else:
            out[k, 2] = 1.0


def vertex_normals_kernel(const double[:, ::1] vertices,
                          const int32_t[:, ::1] faces) -> np.ndarray:
    """``(V, 3)`` unit normals: each vertex's normalised sum of its faces' (p1 - p0) x (p2 - p0)
    ((0, 0, 1) for none, a zero or a non-finite sum). Sums run corner by corner, face by face
    (the order of ``np.add.at`` per corner), so the bits match the NumPy formulation."""
    if vertices.shape[1] != 3 or faces.shape[1] != 3:
        raise ValueError("vertices must be (V, 3) and faces (F, 3)")
    nv, nf = vertices.shape[0], faces.shape[0]
    per_face = np.zeros((nf, 3))
    ok = np.zeros(nf, dtype=np.uint8)
    sums = np.zeros((nv, 3))
    out = np.zeros((nv, 3))
    cdef double[:, ::1] per_face_v = per_face, sums_v = sums, out_v = out
    cdef uint8_t[::1] ok_v = ok
    with nogil:
        _normals(vertices, faces, per_face_v, ok_v, sums_v, out_v)
    return out
