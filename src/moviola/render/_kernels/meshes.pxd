"""The face helpers every mesh kernel shares, inline so that the fills inline them: gather
face ``f`` of ``faces (F, 3) int32`` from ``points (V, 3)`` into a scratch ``out[9]`` (corner
v, coordinate c at ``3 v + c``; no (F, 3, 3) arrays), its cross product, and gather-and-cull
(counting faces drawn, culled, non-finite)."""

from libc.math cimport isfinite
from libc.stdint cimport int32_t, int64_t


cdef struct Vec3:
    double x
    double y
    double z


cdef inline bint _gather(const double[:, ::1] points, const int32_t[:, ::1] faces, int64_t f,
                         double* out) noexcept nogil:
    """Copy the three points of face ``f`` into ``out``; False for an index outside 0..V-1
    (the face is skipped: no out-of-bounds read)."""
    cdef int64_t n = points.shape[0], k
    cdef int v
    for v in range(3):
        k = faces[f, v]
        if k < 0 or k >= n:
            return False
        out[3 * v] = points[k, 0]
        out[3 * v + 1] = points[k, 1]
        out[3 * v + 2] = points[k, 2]
    return True


cdef inline Vec3 _cross(const double* t) noexcept nogil:
    """(p1 - p0) x (p2 - p0) of the gathered ``t``, in ``np.cross``'s order of operations."""
    cdef double a0 = t[3] - t[0], a1 = t[4] - t[1], a2 = t[5] - t[2]
    cdef double b0 = t[6] - t[0], b1 = t[7] - t[1], b2 = t[8] - t[2]
    cdef Vec3 c
    c.x = a1 * b2 - a2 * b1
    c.y = a2 * b0 - a0 * b2
    c.z = a0 * b1 - a1 * b0
    return c


cdef inline bint _face(const double[:, ::1] screen, const int32_t[:, ::1] faces, int64_t f,
                       double* tri, int64_t* n) noexcept nogil:
    """Gather face ``f`` into ``tri``: drawn? Counts it in ``n``: ``n[0]`` drawn (finite and
    front), ``n[1]`` culled (finite, a back face), ``n[2]`` with a non-finite coordinate (a
    face with a bad index is in none).

    Drawn: its indices are good and it is counter-clockwise seen from +z (z of
    (p1 - p0) x (p2 - p0) > 0, False for NaN); a non-finite face may pass (the fills reject
    it, the wireframe draws its finite edges).
    """
    cdef int c
    cdef bint front
    if not _gather(screen, faces, f, tri):
        return False
    front = _cross(tri).z > 0.0
    for c in range(9):
        if not isfinite(tri[c]):
            n[2] += 1
            return front
    n[0 if front else 1] += 1
    return front
