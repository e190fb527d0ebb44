"""Texture sampling, inline: compiled into each caller (the textured fill, the ray tracer), so
both renderers read the same texels with the same operations.

A texture is ``texels`` (uint8 RGB rows, top row first, level after level) and ``levels``
(3 int64 per level: offset into ``texels``, width, height; level 0 the image, each next one
half the size, the last 1 x 1): ``geometry.textures.Texture``.

The contract (``tests/naive.py`` has its slow twin):
  * repeat wrap: u and v are taken modulo 1 first (``u - floor(u)``; a non-finite one is 0);
  * a level of w x h texels has texel (i, j) (column i, row j from the top) centred at
    u = (i + 0.5) / w, v = 1 - (j + 0.5) / h: v = 0 is the image's bottom edge;
  * bilinear: x = u w - 0.5, y = (1 - v) h - 0.5; the four texels around (x, y), their
    indices wrapped, weighted (1 - fx)(1 - fy), fx (1 - fy), (1 - fx) fy, fx fy, with
    fx = x - floor(x), fy = y - floor(y), summed in that order;
  * the level: ``rho2`` is the squared footprint of a sample in level-0 texels (the larger of
    |d(u w, v h)/dx|^2 and |.../dy|^2); lambda = log2(rho2) / 2; lambda <= 0 (or rho2 NaN):
    level 0 alone; lambda >= L - 1: the last level alone; else the levels floor(lambda) and
    the next, blended (1 - f) a + f b with f = lambda - floor(lambda) (trilinear).
Colours come out as doubles in 0-255.
"""

from libc.math cimport fabs, floor, isfinite, log2
from libc.stdint cimport int64_t, uint8_t

from moviola.render._kernels.scalars cimport _floor


cdef inline double _wrapped(double u) noexcept nogil:
    """u modulo 1, in [0, 1] (1 only by rounding: the texel index wraps); NaN or inf: 0."""
    if fabs(u) < 4e18:
        return u - _floor(u)
    if not isfinite(u):
        return 0.0
    return u - floor(u)


cdef inline void _bilinear(const uint8_t* texels, const int64_t* level, double uf, double vf,
                           double* out) noexcept nogil:
    """The bilinear sample of one level at (u, v) already wrapped (``_wrapped``) into
    ``out[0:3]``."""
    cdef int64_t offset = level[0], w = level[1], h = level[2]
    cdef double x = uf * <double>w - 0.5
    cdef double y = (1.0 - vf) * <double>h - 0.5
    cdef double x0 = _floor(x), y0 = _floor(y)
    cdef double fx = x - x0, fy = y - y0
    cdef double w00 = (1.0 - fx) * (1.0 - fy), w10 = fx * (1.0 - fy)
    cdef double w01 = (1.0 - fx) * fy, w11 = fx * fy
    # x0 is in -1..w-1 and y0 in -1..h-1 (u, v in [0, 1]): one wrap each way at most.
    cdef int64_t i0 = <int64_t>x0, j0 = <int64_t>y0, i1, j1
    if i0 < 0:
        i0 += w
    if j0 < 0:
        j0 += h
    i1 = i0 + 1 if i0 + 1 < w else 0
    j1 = j0 + 1 if j0 + 1 < h else 0
    cdef const uint8_t* t00 = texels + offset + 3 * (j0 * w + i0)
    cdef const uint8_t* t10 = texels + offset + 3 * (j0 * w + i1)
    cdef const uint8_t* t01 = texels + offset + 3 * (j1 * w + i0)
    cdef const uint8_t* t11 = texels + offset + 3 * (j1 * w + i1)
    cdef int c
    for c in range(3):
        out[c] = w00 * t00[c] + w10 * t10[c] + w01 * t01[c] + w11 * t11[c]


cdef inline void _sample(const uint8_t* texels, const int64_t* levels, int64_t count,
                         double u, double v, double rho2, double* out) noexcept nogil:
    """The trilinear sample at (u, v) for a footprint of ``rho2`` (see the module docstring)
    into ``out[0:3]``; ``levels`` points at the first of ``count`` levels."""
    cdef double lam, f
    cdef double a[3]
    cdef double b[3]
    cdef double uf = _wrapped(u), vf = _wrapped(v)
    cdef int64_t k
    cdef int c
    if count <= 1 or not rho2 > 1.0:
        _bilinear(texels, levels, uf, vf, out)
        return
    lam = 0.5 * log2(rho2)
    if lam >= <double>(count - 1):
        _bilinear(texels, levels + 3 * (count - 1), uf, vf, out)
        return
    k = <int64_t>floor(lam)
    f = lam - <double>k
    _bilinear(texels, levels + 3 * k, uf, vf, a)
    _bilinear(texels, levels + 3 * (k + 1), uf, vf, b)
    for c in range(3):
        out[c] = (1.0 - f) * a[c] + f * b[c]


cdef inline double _footprint(double dudx, double dvdx, double dudy, double dvdy, double w,
                              double h) noexcept nogil:
    """rho2 for the derivatives of (u, v) along screen x and y, in a w x h level 0."""
    cdef double ax = dudx * w, bx = dvdx * h, ay = dudy * w, by = dvdy * h
    cdef double sx = ax * ax + bx * bx, sy = ay * ay + by * by
    return sx if sx > sy else sy


cdef inline _check_image(const uint8_t[::1] texels, const int64_t[:, ::1] levels):
    """ValueError unless every level lies inside ``texels`` (what ``_sample`` reads)."""
    cdef Py_ssize_t k
    cdef int64_t offset, w, h, size = texels.shape[0]
    if levels.shape[0] < 1 or levels.shape[1] != 3:
        raise ValueError("levels must be (L, 3) with L >= 1")
    for k in range(levels.shape[0]):
        offset, w, h = levels[k, 0], levels[k, 1], levels[k, 2]
        if not (0 <= offset <= size and 1 <= w <= size and 1 <= h <= size
                and w * h <= (size - offset) // 3):
            raise ValueError(f"level {k} ({offset}, {w}, {h}) is not inside the texels")
