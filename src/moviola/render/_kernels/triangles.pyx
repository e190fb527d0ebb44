# cython: language_level=3
"""Triangles (the notes' scanline conversion, sampled at pixel centres, half-open):
  * vertices sorted by y (stable) into B, M, T; rows j with ceil(yB) <= j <= ceil(yT) - 1;
    rows j < yM use edge B->M, the others M->T, the other span end is on B->T;
  * an edge's x at row j is ``x_lo + (j - y_lo) * ((x_hi - x_lo) / (y_hi - y_lo))`` (lo/hi:
    its endpoints by y) — the same float in every triangle sharing the edge, so triangles that
    share an edge cover each pixel exactly once; columns ceil(xl) <= i <= ceil(xr) - 1;
  * degenerate triangles — ``(M - B) x (T - B) == 0`` in float64 — draw nothing;
  * z, colours and normals are linear in screen space: ``a = a_B + da/dy (y - yB) + da/dx
    (x - xB)``, gradients per triangle, evaluated per pixel (no accumulated drift).

One fill per kind of pixel, for one gathered triangle ``tri[9]``: ``_fill_flat`` (one colour),
``_fill_interpolated`` (colours interpolated, or normals interpolated and lit per pixel) and
``_fill_textured`` (an image sampled per pixel, perspective-correct, and lit); the kernels at
the end loop over a mesh's faces and call them.

Textured pixels: each vertex carries (u q, v q, q) with q = 1 / depth in a perspective view
(its screen z) and 1 in the orthographic one; those are linear in screen space, so
u = (u q) / q is the perspective-correct coordinate, and its derivatives along x and y
(d u = (d(u q) - u d q) / q) give the sample's footprint for the mip level (``texels.pxd``).
The texel t (0-255) is the surface's colour: ka = kd = t / 255, so a pixel is
``t A (1 / 255) + S`` per channel (1 / 255 the double nearest it), with A = ambient + sum of C max(N.L, 0) and
S = sum of C ks max(R.V, 0)^E (``lighting.light_terms``), A and S interpolated from the
vertices (flat, Gouraud) or taken per pixel from the interpolated normal (Phong).
"""

import numpy as np

from libc.math cimport fabs, frexp, ldexp, pow, sqrt
from libc.stdint cimport int32_t, int64_t, uint8_t

from moviola.render._kernels.meshes cimport Vec3, _cross, _face, _gather
from moviola.render._kernels.scalars cimport MAX_COORD, SCALE_FROM, _byte, _ceil_clamped
from moviola.render._kernels.texels cimport _check_image, _footprint, _sample


cdef struct Setup:
    # On-canvas rows row_lo..row_hi inside the triangle (row_hi < row_lo: nothing to draw).
    int64_t row_lo, row_hi
    # The vertices sorted by y: indices 0..2 of B, M, T.
    int b, m, t
    # For _span: B and M, and dx/dy of B->T, B->M, M->T (0 for a horizontal edge, never used).
    double xb, yb, xm, ym, s_bt, s_bm, s_mt
    # For _gradient: e1 = M - B and e2 = T - B scaled by an exact power of two (1 unless the
    # triangle is huge, so that products cannot overflow), det that of the scaled edges / sc.
    double ex1, ey1, ex2, ey2, det
    # z at B and its gradient.
    double zb, dzdx, dzdy


cdef inline void _gradient(const Setup* s, double a_b, double a_m, double a_t, double* ddx,
                           double* ddy) noexcept nogil:
    """(d/dx, d/dy) of the attribute that is a_b, a_m, a_t at B, M, T (plane through them).

    Cramer's rule on e1 . grad = a_m - a_b, e2 . grad = a_t - a_b. A division, not a
    multiplication by 1/det, so that a constant attribute has gradient exactly 0 even for
    a sliver whose 1/det overflows.
    """
    cdef double da1 = a_m - a_b, da2 = a_t - a_b
    ddx[0] = (da1 * s.ey2 - da2 * s.ey1) / s.det
    ddy[0] = (da2 * s.ex1 - da1 * s.ex2) / s.det


cdef inline bint _setup(const double* tri, int64_t h, Setup* s) noexcept nogil:
    """Per-triangle setup into ``s``; False: nothing to draw (non-finite, huge or degenerate).

    B, M, T: the vertices sorted by y (a stable 3-sort, on values in registers).
    """
    cdef double xb = tri[0], yb = tri[1], zb = tri[2]
    cdef double xm = tri[3], ym = tri[4], zm = tri[5]
    cdef double xt = tri[6], yt = tri[7], zt = tri[8]
    cdef int b = 0, m = 1, t = 2
    cdef int exponent
    cdef double ex1, ey1, ex2, ey2, big, sc, det, hf, dy_bt, dy_bm, dy_mt
    if ym < yb:
        xb, yb, zb, b, xm, ym, zm, m = xm, ym, zm, m, xb, yb, zb, b
    if yt < ym:
        xm, ym, zm, m, xt, yt, zt, t = xt, yt, zt, t, xm, ym, zm, m
    if ym < yb:
        xb, yb, zb, b, xm, ym, zm, m = xm, ym, zm, m, xb, yb, zb, b
    if not (fabs(xb) <= MAX_COORD and fabs(yb) <= MAX_COORD and fabs(zb) <= MAX_COORD
            and fabs(xm) <= MAX_COORD and fabs(ym) <= MAX_COORD and fabs(zm) <= MAX_COORD
            and fabs(xt) <= MAX_COORD and fabs(yt) <= MAX_COORD and fabs(zt) <= MAX_COORD):
        return False  # also NaN
    ex1, ey1, ex2, ey2 = xm - xb, ym - yb, xt - xb, yt - yb
    big = max(fabs(ex1), fabs(ey1), fabs(ex2), fabs(ey2))
    # Only huge triangles are rescaled (by an exact power of two, so the zero test below is
    # unchanged); products of edges below 2**500 cannot overflow.
    if big < SCALE_FROM:
        sc = 1.0
    else:
        frexp(big, &exponent)
        sc = ldexp(1.0, -exponent)
    ex1 *= sc
    ey1 *= sc
    ex2 *= sc
    ey2 *= sc
    det = ex1 * ey2 - ex2 * ey1
    if det == 0.0:
        return False
    hf = <double>h
    s.row_lo = max(_ceil_clamped(yb, -1.0, hf + 1.0), 0)
    s.row_hi = min(_ceil_clamped(yt, -1.0, hf + 1.0) - 1, h - 1)
    dy_bt, dy_bm, dy_mt = yt - yb, ym - yb, yt - ym
    s.b, s.m, s.t = b, m, t
    s.xb, s.yb, s.xm, s.ym = xb, yb, xm, ym
    s.s_bt = (xt - xb) / dy_bt if dy_bt > 0.0 else 0.0
    s.s_bm = (xm - xb) / dy_bm if dy_bm > 0.0 else 0.0
    s.s_mt = (xt - xm) / dy_mt if dy_mt > 0.0 else 0.0
    s.ex1, s.ey1, s.ex2, s.ey2, s.det = ex1, ey1, ex2, ey2, det / sc
    s.zb = zb
    _gradient(s, zb, zm, zt, &s.dzdx, &s.dzdy)
    return s.row_lo <= s.row_hi


cdef inline bint _span(const Setup* s, double y, int64_t w, int64_t* lo,
                       int64_t* hi) noexcept nogil:
    """On-canvas columns lo..hi of the span at row y; False: empty."""
    cdef double xa = s.xb + (y - s.yb) * s.s_bt
    # Rows below M end on B->M, the rest on M->T.
    cdef double xe = s.xb + (y - s.yb) * s.s_bm if y < s.ym else s.xm + (y - s.ym) * s.s_mt
    cdef double wf = <double>w
    if xa > xe:
        xa, xe = xe, xa
    if not xa <= xe:  # NaN from a huge slope
        return False
    lo[0] = max(_ceil_clamped(xa, -1.0, wf + 1.0), 0)
    hi[0] = min(_ceil_clamped(xe, -1.0, wf + 1.0) - 1, w - 1)
    return lo[0] <= hi[0]


cdef inline int64_t _fill_flat(uint8_t[:, :, ::1] color, double[:, ::1] zbuf, const double* tri,
                               uint8_t r, uint8_t g, uint8_t bl) noexcept nogil:
    """One triangle ``tri`` in one colour; returns the pixels written (z-test passed)."""
    cdef int64_t h = zbuf.shape[0], w = zbuf.shape[1], j, i, lo, hi, row, written = 0
    cdef double y, z_row, z
    cdef Setup s
    if not _setup(tri, h, &s):
        return 0
    for j in range(s.row_lo, s.row_hi + 1):
        y = <double>j
        if not _span(&s, y, w, &lo, &hi):
            continue
        z_row = s.zb + s.dzdy * (y - s.yb)
        row = h - 1 - j
        for i in range(lo, hi + 1):
            z = z_row + s.dzdx * (<double>i - s.xb)
            if z >= zbuf[row, i]:
                zbuf[row, i] = z
                color[row, i, 0] = r
                color[row, i, 1] = g
                color[row, i, 2] = bl
                written += 1
    return written


cdef inline Vec3 _phong(double nx, double ny, double nz, const double[::1] ambient,
                        const double[:, ::1] lights, const double[:, ::1] material) noexcept nogil:
    """The lighting equation of ``lighting.shade`` for one normal, operation for operation.

    ``lights (L, 6)``: per light the unit direction towards it, then its colour; a fourth row
    of ``material`` holds a finish's specular exponent (else the course's 4)."""
    cdef double length = sqrt(nx * nx + ny * ny + nz * nz)
    cdef double lx, ly, lz, ndl, rv, diffuse, t, t2, spec
    cdef double shine = material[3, 0] if material.shape[0] > 3 else 4.0
    cdef Py_ssize_t k
    cdef Vec3 c
    if length > 0.0:
        nx, ny, nz = nx / length, ny / length, nz / length
    else:
        nx, ny, nz = 0.0, 0.0, 1.0
    c.x = ambient[0] * material[0, 0]
    c.y = ambient[1] * material[0, 1]
    c.z = ambient[2] * material[0, 2]
    for k in range(lights.shape[0]):
        lx, ly, lz = lights[k, 0], lights[k, 1], lights[k, 2]
        ndl = nx * lx + ny * ly + nz * lz
        rv = 2.0 * ndl * nz - lz  # R.V with R = 2(N.L)N - L and V = (0, 0, 1)
        diffuse = ndl if ndl > 0.0 else 0.0
        t = rv if rv > 0.0 else 0.0
        t2 = t * t
        spec = t2 * t2 if shine == 4.0 else pow(t, shine)
        c.x = c.x + lights[k, 3] * material[1, 0] * diffuse
        c.x = c.x + lights[k, 3] * material[2, 0] * spec
        c.y = c.y + lights[k, 4] * material[1, 1] * diffuse
        c.y = c.y + lights[k, 4] * material[2, 1] * spec
        c.z = c.z + lights[k, 5] * material[1, 2] * diffuse
        c.z = c.z + lights[k, 5] * material[2, 2] * spec
    return c


cdef inline int64_t _fill_interpolated(uint8_t[:, :, ::1] color, double[:, ::1] zbuf,
                                       const double* tri, const double* va, bint lit,
                                       const double[::1] ambient, const double[:, ::1] lights,
                                       const double[:, ::1] material) noexcept nogil:
    """One triangle ``tri`` interpolating three values per vertex ``va`` (as gathered): the
    colour (0-255) itself, or (``lit``) a normal lit per pixel by ``_phong``. Inlined, so each
    caller's constant ``lit`` leaves one branch in its pixel loop. Returns the pixels
    written."""
    cdef int64_t h = zbuf.shape[0], w = zbuf.shape[1], j, i, lo, hi, row, written = 0
    cdef double y, dy, dx, z_row, z, a0, a1, a2, c0, c1, c2
    cdef double d0dx, d0dy, d1dx, d1dy, d2dx, d2dy
    cdef Setup s
    cdef Vec3 lc
    if not _setup(tri, h, &s):
        return 0
    cdef int b = 3 * s.b, m = 3 * s.m, t = 3 * s.t
    _gradient(&s, va[b], va[m], va[t], &d0dx, &d0dy)
    _gradient(&s, va[b + 1], va[m + 1], va[t + 1], &d1dx, &d1dy)
    _gradient(&s, va[b + 2], va[m + 2], va[t + 2], &d2dx, &d2dy)
    for j in range(s.row_lo, s.row_hi + 1):
        y = <double>j
        if not _span(&s, y, w, &lo, &hi):
            continue
        dy = y - s.yb
        z_row = s.zb + s.dzdy * dy
        a0, a1, a2 = va[b] + d0dy * dy, va[b + 1] + d1dy * dy, va[b + 2] + d2dy * dy
        row = h - 1 - j
        for i in range(lo, hi + 1):
            dx = <double>i - s.xb
            z = z_row + s.dzdx * dx
            if z >= zbuf[row, i]:
                zbuf[row, i] = z
                c0, c1, c2 = a0 + d0dx * dx, a1 + d1dx * dx, a2 + d2dx * dx
                if lit:
                    lc = _phong(c0, c1, c2, ambient, lights, material)
                    c0, c1, c2 = lc.x, lc.y, lc.z
                color[row, i, 0] = _byte(c0)
                color[row, i, 1] = _byte(c1)
                color[row, i, 2] = _byte(c2)
                written += 1
    return written


cdef inline void _light_terms(double nx, double ny, double nz, const double[::1] ambient,
                              const double[:, ::1] lights, const double* specular,
                              double* out) noexcept nogil:
    """A and S of ``lighting.light_terms`` for one normal into ``out[0:6]``, operation for
    operation; ``specular``: ks (r, g, b) and the exponent."""
    cdef double length = sqrt(nx * nx + ny * ny + nz * nz)
    cdef double lx, ly, lz, ndl, rv, diffuse, t, t2, spec
    cdef Py_ssize_t k
    cdef int c
    if length > 0.0:
        nx, ny, nz = nx / length, ny / length, nz / length
    else:
        nx, ny, nz = 0.0, 0.0, 1.0
    for c in range(3):
        out[c] = ambient[c]
        out[3 + c] = 0.0
    for k in range(lights.shape[0]):
        lx, ly, lz = lights[k, 0], lights[k, 1], lights[k, 2]
        ndl = nx * lx + ny * ly + nz * lz
        rv = 2.0 * ndl * nz - lz
        diffuse = ndl if ndl > 0.0 else 0.0
        t = rv if rv > 0.0 else 0.0
        t2 = t * t
        spec = t2 * t2 if specular[3] == 4.0 else pow(t, specular[3])
        for c in range(3):
            out[c] = out[c] + lights[k, 3 + c] * diffuse
            out[3 + c] = out[3 + c] + lights[k, 3 + c] * specular[c] * spec


cdef double _INV255 = 1.0 / 255.0  # the double nearest 1/255


cdef struct Image:
    # A texture (``texels.pxd``): its texels, its levels (offset, width, height) and how many.
    const uint8_t* texels
    const int64_t* levels
    int64_t count


cdef inline int64_t _fill_textured(uint8_t[:, :, ::1] color, double[:, ::1] zbuf,
                                   const double* tri, const double* va, int n, bint lit,
                                   const double[::1] ambient, const double[:, ::1] lights,
                                   const double* specular, const Image* image) noexcept nogil:
    """One triangle ``tri`` with ``n`` values per vertex ``va`` (as gathered: u q, v q, q,
    then A and S, or with ``lit`` a normal), textured (see the module docstring). Returns
    the pixels written."""
    cdef int64_t h = zbuf.shape[0], w = zbuf.shape[1], j, i, lo, hi, row, written = 0
    cdef double y, dy, dx, z_row, z, inv, u, v, rho2
    cdef double wf = <double>image.levels[1], hf = <double>image.levels[2]
    cdef double ddx[9]
    cdef double ddy[9]
    cdef double a_row[9]
    cdef double a[9]
    cdef double tex[3]
    cdef double light[6]
    cdef int k, c
    cdef Setup s
    if not _setup(tri, h, &s):
        return 0
    cdef int b = n * s.b, m = n * s.m, t = n * s.t
    for k in range(n):
        _gradient(&s, va[b + k], va[m + k], va[t + k], &ddx[k], &ddy[k])
    for j in range(s.row_lo, s.row_hi + 1):
        y = <double>j
        if not _span(&s, y, w, &lo, &hi):
            continue
        dy = y - s.yb
        z_row = s.zb + s.dzdy * dy
        for k in range(n):
            a_row[k] = va[b + k] + ddy[k] * dy
        row = h - 1 - j
        for i in range(lo, hi + 1):
            dx = <double>i - s.xb
            z = z_row + s.dzdx * dx
            if z >= zbuf[row, i]:
                zbuf[row, i] = z
                for k in range(n):
                    a[k] = a_row[k] + ddx[k] * dx
                inv = 1.0 / a[2]
                u, v = a[0] * inv, a[1] * inv
                rho2 = _footprint((ddx[0] - u * ddx[2]) * inv, (ddx[1] - v * ddx[2]) * inv,
                                  (ddy[0] - u * ddy[2]) * inv, (ddy[1] - v * ddy[2]) * inv,
                                  wf, hf)
                _sample(image.texels, image.levels, image.count, u, v, rho2, tex)
                if lit:
                    _light_terms(a[3], a[4], a[5], ambient, lights, specular, light)
                else:
                    for k in range(6):
                        light[k] = a[3 + k]
                for c in range(3):  # t / 255 A + S, the division a multiplication by 1/255
                    color[row, i, c] = _byte(tex[c] * light[c] * _INV255 + light[3 + c])
                written += 1
    return written


# --- The fill kernels: one per shading model, over the faces of an indexed mesh ------------
# ``screen (V, 3)`` points, ``faces (F, 3) int32``; each face is gathered, culled (kept if
# counter-clockwise seen from +z) and filled. Each returns how many faces have a non-finite
# screen coordinate (they are not drawn); given ``counts (5,) int64``, it adds to
# counts[0:4] the faces drawn, culled (back faces), non-finite, and the pixels written
# (z-test passed, overdraw included; counts[4] is the segments': ``lines``). Lighting arguments: ``ambient (3,)``,
# ``lights (L, 6)`` (unit direction towards the light, colour), ``material (3, 3)`` rows ka,
# kd, ks; the view vector is (0, 0, 1).


cdef _check(uint8_t[:, :, ::1] color, double[:, ::1] zbuf, const double[:, ::1] screen,
            const int32_t[:, ::1] faces, const double[:, ::1] per_vertex):
    """ValueError unless the arrays have the shapes the loops index by."""
    if color.shape[0] != zbuf.shape[0] or color.shape[1] != zbuf.shape[1] or color.shape[2] != 3:
        raise ValueError("color must be (H, W, 3) for a zbuf (H, W)")
    if screen.shape[1] != 3 or faces.shape[1] != 3 or per_vertex.shape[1] != 3:
        raise ValueError("points must be (V, 3) and faces (F, 3)")


cdef _add_counts(int64_t[::1] counts, const int64_t* n, int k):
    """counts[0:k] += n[0:k], if there are ``counts``; a ValueError if it is too short."""
    cdef int c
    if counts is None:
        return
    if counts.shape[0] < 5:
        raise ValueError("counts must be (5,) int64")
    for c in range(k):
        counts[c] += n[c]


cdef _check_lights(const double[::1] ambient, const double[:, ::1] lights,
                   const double[:, ::1] material):
    """ValueError unless the lighting arguments have the shapes ``_phong`` indexes by."""
    if (ambient.shape[0] != 3 or lights.shape[1] != 6 or material.shape[0] not in (3, 4)
            or material.shape[1] != 3):
        raise ValueError("ambient must be (3,), lights (L, 6) and material (3, 3) or (4, 3)")


cdef int64_t _flat(uint8_t[:, :, ::1] color, double[:, ::1] zbuf, const double[:, ::1] screen,
                   const double[:, ::1] view, const int32_t[:, ::1] faces,
                   const double[::1] ambient, const double[:, ::1] lights,
                   const double[:, ::1] material, int64_t* n) noexcept nogil:
    """The loop of ``flat_kernel``, counting into ``n[0:4]`` (see above)."""
    cdef double tri[9]
    cdef double tv[9]
    cdef int64_t f
    cdef Vec3 nv, c
    for f in range(faces.shape[0]):
        # view has screen's rows (checked): its gather cannot fail where screen's did not.
        if _face(screen, faces, f, tri, n) and _gather(view, faces, f, tv):
            nv = _cross(tv)
            c = _phong(nv.x, nv.y, nv.z, ambient, lights, material)
            n[3] += _fill_flat(color, zbuf, tri, _byte(c.x), _byte(c.y), _byte(c.z))


def flat_kernel(uint8_t[:, :, ::1] color, double[:, ::1] zbuf, const double[:, ::1] screen,
                const double[:, ::1] view, const int32_t[:, ::1] faces,
                const double[::1] ambient, const double[:, ::1] lights,
                const double[:, ::1] material, int64_t[::1] counts=None) -> int:
    """Each front face in one colour, lit by its normal taken in ``view (V, 3)`` space (the
    same vertices as ``screen``; may be the same array)."""
    _check(color, zbuf, screen, faces, view)
    _check_lights(ambient, lights, material)
    if view.shape[0] != screen.shape[0]:
        raise ValueError("view must have a row per screen vertex")
    _add_counts(counts, NULL, 0)
    cdef int64_t n[4]
    n[0] = n[1] = n[2] = n[3] = 0
    with nogil:
        _flat(color, zbuf, screen, view, faces, ambient, lights, material, n)
    _add_counts(counts, n, 4)
    return n[2]


cdef int64_t _interpolated(uint8_t[:, :, ::1] color, double[:, ::1] zbuf,
                           const double[:, ::1] screen, const int32_t[:, ::1] faces,
                           const double[:, ::1] per_vertex, bint lit, const double[::1] ambient,
                           const double[:, ::1] lights,
                           const double[:, ::1] material, int64_t* n) noexcept nogil:
    """The loop of ``gouraud_kernel`` and ``phong_kernel``, counting into ``n[0:4]``."""
    cdef double tri[9]
    cdef double vt[9]
    cdef int64_t f
    for f in range(faces.shape[0]):
        if _face(screen, faces, f, tri, n) and _gather(per_vertex, faces, f, vt):
            if lit:
                n[3] += _fill_interpolated(color, zbuf, tri, vt, True, ambient, lights,
                                           material)
            else:
                n[3] += _fill_interpolated(color, zbuf, tri, vt, False, ambient, lights,
                                           material)


def gouraud_kernel(uint8_t[:, :, ::1] color, double[:, ::1] zbuf, const double[:, ::1] screen,
                   const int32_t[:, ::1] faces, const double[:, ::1] vertex_colors,
                   int64_t[::1] counts=None) -> int:
    """Each front face interpolating ``vertex_colors (V, 3)`` (0-255)."""
    _check(color, zbuf, screen, faces, vertex_colors)
    # Unlit: the lighting arguments are never read.
    cdef const double[::1] ambient = np.zeros(3)
    cdef const double[:, ::1] lights = np.zeros((0, 6)), material = np.zeros((3, 3))
    _add_counts(counts, NULL, 0)
    cdef int64_t n[4]
    n[0] = n[1] = n[2] = n[3] = 0
    with nogil:
        _interpolated(color, zbuf, screen, faces, vertex_colors, False, ambient, lights,
                      material, n)
    _add_counts(counts, n, 4)
    return n[2]


def phong_kernel(uint8_t[:, :, ::1] color, double[:, ::1] zbuf, const double[:, ::1] screen,
                 const int32_t[:, ::1] faces, const double[:, ::1] vertex_normals,
                 const double[::1] ambient, const double[:, ::1] lights,
                 const double[:, ::1] material, int64_t[::1] counts=None) -> int:
    """Each front face lit per pixel from the interpolated ``vertex_normals (V, 3)``."""
    _check(color, zbuf, screen, faces, vertex_normals)
    _check_lights(ambient, lights, material)
    _add_counts(counts, NULL, 0)
    cdef int64_t n[4]
    n[0] = n[1] = n[2] = n[3] = 0
    with nogil:
        _interpolated(color, zbuf, screen, faces, vertex_normals, True, ambient, lights,
                      material, n)
    _add_counts(counts, n, 4)
    return n[2]


cdef inline void _gather_columns(const double[:, ::1] a, const int32_t[:, ::1] faces,
                                 int64_t f, int first, int n, double* out) noexcept nogil:
    """The columns of ``a`` of face ``f``'s corners into ``out[n v + first + c]`` (the
    indices were checked by ``_face`` on an array of as many rows)."""
    cdef int v, c
    cdef int64_t row
    for v in range(3):
        row = faces[f, v]
        for c in range(a.shape[1]):
            out[n * v + first + c] = a[row, c]


def textured_kernel(uint8_t[:, :, ::1] color, double[:, ::1] zbuf, const double[:, ::1] screen,
                    const int32_t[:, ::1] faces, const double[:, ::1] uvq,
                    const double[:, ::1] shading, const double[::1] ambient,
                    const double[:, ::1] lights, const double[::1] specular,
                    const uint8_t[::1] texels, const int64_t[:, ::1] levels,
                    int64_t[::1] counts=None) -> int:
    """Each front face textured: ``uvq (V, 3)`` (u q, v q, q per vertex), the image's
    ``texels`` and ``levels``; lit by ``shading (V, 6)`` (A and S per vertex) or, per pixel,
    from ``shading (V, 3)`` (vertex normals) with the lights and ``specular (4,)`` (ks r g b,
    the exponent)."""
    _check(color, zbuf, screen, faces, uvq)
    if uvq.shape[0] != screen.shape[0] or shading.shape[0] != screen.shape[0]:
        raise ValueError("uvq and shading must have a row per screen vertex")
    if shading.shape[1] not in (3, 6) or specular.shape[0] != 4:
        raise ValueError("shading must be (V, 3) or (V, 6) and specular (4,)")
    if ambient.shape[0] != 3 or lights.shape[1] != 6:
        raise ValueError("ambient must be (3,) and lights (L, 6)")
    _check_image(texels, levels)
    _add_counts(counts, NULL, 0)
    cdef int64_t n[4]
    n[0] = n[1] = n[2] = n[3] = 0
    cdef bint lit = shading.shape[1] == 3
    cdef int width = 3 + <int>shading.shape[1]
    cdef double tri[9]
    cdef double va[27]
    cdef int64_t f
    cdef Image image
    image.texels, image.levels, image.count = &texels[0], &levels[0, 0], levels.shape[0]
    with nogil:
        for f in range(faces.shape[0]):
            if _face(screen, faces, f, tri, n):
                _gather_columns(uvq, faces, f, 0, width, va)
                _gather_columns(shading, faces, f, 3, width, va)
                if lit:
                    n[3] += _fill_textured(color, zbuf, tri, va, width, True, ambient, lights,
                                           &specular[0], &image)
                else:
                    n[3] += _fill_textured(color, zbuf, tri, va, width, False, ambient,
                                           lights, &specular[0], &image)
    _add_counts(counts, n, 4)
    return n[2]
