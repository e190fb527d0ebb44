# cython: language_level=3
"""Lines (the course's midpoint algorithm, integer decision variable ``d = 2A + B``):
  * endpoints are rounded to pixels with ``floor(v + 0.5)``; both endpoints are drawn;
  * shallow lines (|dx| >= |dy|) run along x with x0 <= x1, steep ones along y with y0 <= y1,
    so p0 -> p1 and p1 -> p0 draw the same pixels;
  * tie rule: when the midpoint is exactly on the line (d == 0) the minor coordinate does NOT
    step (the notes' ``if d > 0``), in every octant;
  * z is linear along the major axis: ``z0 + i * ((z1 - z0) / n)`` at step i of n (one
    pixel: the nearer of the two z), evaluated per pixel, never accumulated;
  * clipping is exact: the loop starts at the first on-canvas step of the major axis with the
    minor coordinate and ``d`` computed in closed form, so the pixels drawn are exactly those of
    the unclipped algorithm. Endpoints beyond +-2**28 are first clipped in float to that square
    (so integers fit in int64; the bound that is hit is set exactly). Only such far-out
    segments may differ from the ideal: float64 cannot place them to a pixel at, say, 1e300.
"""

from libc.math cimport fabs, floor
from libc.stdint cimport int64_t, uint8_t

from moviola.render._kernels.scalars cimport COORD_LIMIT, MAX_COORD, _clampf


cdef inline int64_t _iabs(int64_t v) noexcept nogil:
    return v if v >= 0 else -v


cdef inline void _enter(double xa, double ya, double za, double xb, double yb, double zb,
                        double lim, double* out) noexcept nogil:
    """Slide endpoint a towards b to where the line enters the square |x|, |y| <= lim: the
    point into ``out[0:3]``.

    The bound that is hit is set exactly (not as ``a + t (b - a)``, which loses everything
    when |a| ~ 1e300); the other coordinates move by the fraction of the way to b.
    """
    cdef double fx = 0.0, fy = 0.0
    if xa > lim:
        fx = (lim - xa) / (xb - xa)
    elif xa < -lim:
        fx = (-lim - xa) / (xb - xa)
    if ya > lim:
        fy = (lim - ya) / (yb - ya)
    elif ya < -lim:
        fy = (-lim - ya) / (yb - ya)
    if fx == 0.0 and fy == 0.0:
        out[0], out[1], out[2] = xa, ya, za
    elif fx >= fy:
        out[0] = lim if xa > lim else -lim
        out[1] = ya + fx * (yb - ya)
        out[2] = za + fx * (zb - za)
    else:
        out[0] = xa + fy * (xb - xa)
        out[1] = lim if ya > lim else -lim
        out[2] = za + fy * (zb - za)


cdef inline bint _preclip(double* p, double lim) noexcept nogil:
    """The part of the segment ``p = (x0, y0, z0, x1, y1, z1)`` inside the square |x|, |y| <=
    lim (z follows), in place; False: none."""
    cdef double x0 = p[0], y0 = p[1], z0 = p[2], x1 = p[3], y1 = p[4], z1 = p[5]
    cdef double a[3]
    cdef double b[3]
    if ((x0 > lim and x1 > lim) or (x0 < -lim and x1 < -lim)
            or (y0 > lim and y1 > lim) or (y0 < -lim and y1 < -lim)):
        return False
    _enter(x0, y0, z0, x1, y1, z1, lim, a)
    _enter(x1, y1, z1, x0, y0, z0, lim, b)
    cdef double slack = lim * (1.0 + 1e-9)  # rounding of the entry points; beyond: a miss
    if not (fabs(a[0]) <= slack and fabs(a[1]) <= slack
            and fabs(b[0]) <= slack and fabs(b[1]) <= slack):
        return False
    p[0], p[1], p[2] = _clampf(a[0], -lim, lim), _clampf(a[1], -lim, lim), a[2]
    p[3], p[4], p[5] = _clampf(b[0], -lim, lim), _clampf(b[1], -lim, lim), b[2]
    return True


cdef inline int64_t _run(uint8_t[:, :, ::1] color, double[:, ::1] zbuf, int64_t major0,
                      int64_t minor0, double z0, int64_t n, int64_t dminor, double z1,
                      bint steep, uint8_t r, uint8_t g, uint8_t b) noexcept nogil:
    """Midpoint steps i = 0..n along the major axis (x, or y when ``steep``), clipped exactly.

    At step i the minor offset k and the decision variable are, in closed form,
    k = floor((2 i m + n - 1) / (2 n)) (the nearest pixel, ties to the smaller offset) and
    d = 2 m (i + 1) - n (2 k + 1) — what the incremental loop would hold after i steps.
    (Every operand of ``//`` is non-negative: C and Python division agree.) Returns the
    pixels written (z-test passed).
    """
    cdef int64_t h = zbuf.shape[0], w = zbuf.shape[1]
    cdef int64_t major_size = h if steep else w
    cdef int64_t minor_size = w if steep else h
    cdef int64_t sign = 1 if dminor >= 0 else -1
    cdef int64_t m = dminor if dminor >= 0 else -dminor
    cdef int64_t i_lo = 0 if major0 >= 0 else -major0
    cdef int64_t i_hi = n if n < major_size - 1 - major0 else major_size - 1 - major0
    cdef int64_t k, d, i, minor, row, col, written = 0
    cdef double dz, zs, z
    if i_lo > i_hi:
        return 0
    k = 0 if n == 0 else (2 * i_lo * m + n - 1) // (2 * n)
    d = 2 * m * (i_lo + 1) - n * (2 * k + 1)
    dz = (z1 - z0) / <double>n if n > 0 else 0.0
    zs = z0 if n > 0 else (z1 if z1 > z0 else z0)
    for i in range(i_lo, i_hi + 1):
        minor = minor0 + sign * k
        if 0 <= minor < minor_size:
            row = h - 1 - (major0 + i if steep else minor)
            col = minor if steep else major0 + i
            z = zs + dz * <double>i
            if z >= zbuf[row, col]:
                zbuf[row, col] = z
                color[row, col, 0] = r
                color[row, col, 1] = g
                color[row, col, 2] = b
                written += 1
        elif (sign > 0 and minor >= minor_size) or (sign < 0 and minor < 0):
            break  # the minor coordinate only moves further off the canvas
        if d > 0:
            k += 1
            d -= 2 * n
        d += 2 * m
    return written


cdef int64_t _segment(uint8_t[:, :, ::1] color, double[:, ::1] zbuf, double x0, double y0,
                      double z0, double x1, double y1, double z1, uint8_t r, uint8_t g,
                      uint8_t b) noexcept nogil:
    """One segment: skip non-finite input, pre-clip far-out coordinates, round, run.
    Returns the pixels written, -1 for a segment skipped as non-finite."""
    cdef double p[6]
    cdef int64_t ix0, iy0, ix1, iy1, ti
    cdef double tz
    if not (fabs(x0) <= MAX_COORD and fabs(y0) <= MAX_COORD and fabs(z0) <= MAX_COORD
            and fabs(x1) <= MAX_COORD and fabs(y1) <= MAX_COORD and fabs(z1) <= MAX_COORD):
        return -1  # NaN fails every comparison, so it is skipped too
    if max(fabs(x0), fabs(y0), fabs(x1), fabs(y1)) > COORD_LIMIT:
        p[0], p[1], p[2], p[3], p[4], p[5] = x0, y0, z0, x1, y1, z1
        if not _preclip(p, COORD_LIMIT):
            return 0
        x0, y0, z0, x1, y1, z1 = p[0], p[1], p[2], p[3], p[4], p[5]
    # |coordinates| <= 2**28 here: the conversions are exact and cannot overflow.
    ix0 = <int64_t>floor(x0 + 0.5)
    iy0 = <int64_t>floor(y0 + 0.5)
    ix1 = <int64_t>floor(x1 + 0.5)
    iy1 = <int64_t>floor(y1 + 0.5)
    if _iabs(ix1 - ix0) >= _iabs(iy1 - iy0):
        if ix0 > ix1:
            ix0, iy0, z0, ix1, iy1, z1 = ix1, iy1, z1, ix0, iy0, z0
        return _run(color, zbuf, ix0, iy0, z0, ix1 - ix0, iy1 - iy0, z1, False, r, g, b)
    else:
        if iy0 > iy1:
            ix0, iy0, z0, ix1, iy1, z1 = ix1, iy1, z1, ix0, iy0, z0
        return _run(color, zbuf, iy0, ix0, z0, iy1 - iy0, ix1 - ix0, z1, True, r, g, b)


def segments_kernel(uint8_t[:, :, ::1] color, double[:, ::1] zbuf,
                    const double[:, :, ::1] edges, const uint8_t[:, ::1] colors,
                    int64_t[::1] counts=None) -> None:
    """Draw ``edges: (n, 2, 3) float64`` with ``colors: (n, 3) uint8``; given ``counts (5,)
    int64``, add the pixels written to counts[3] and the segments drawn (those with finite
    coordinates) to counts[4] (the layout of ``triangles``' counts)."""
    cdef Py_ssize_t e, n = edges.shape[0]
    cdef int64_t written, pixels = 0, drawn = 0
    if color.shape[0] != zbuf.shape[0] or color.shape[1] != zbuf.shape[1] or color.shape[2] != 3:
        raise ValueError("color must be (H, W, 3) for a zbuf (H, W)")
    if edges.shape[1] != 2 or edges.shape[2] != 3 or colors.shape[0] < n or colors.shape[1] != 3:
        raise ValueError("edges must be (n, 2, 3) with colors (n, 3)")
    if counts is not None and counts.shape[0] < 5:
        raise ValueError("counts must be (5,) int64")
    with nogil:
        for e in range(n):
            written = _segment(color, zbuf, edges[e, 0, 0], edges[e, 0, 1], edges[e, 0, 2],
                               edges[e, 1, 0], edges[e, 1, 1], edges[e, 1, 2],
                               colors[e, 0], colors[e, 1], colors[e, 2])
            if written >= 0:
                drawn += 1
                pixels += written
    if counts is not None:
        counts[3] += pixels
        counts[4] += drawn
