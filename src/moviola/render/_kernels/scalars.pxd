"""The limits and scalar helpers every kernel shares, inline: compiled into each caller."""

from libc.stdint cimport int64_t, uint8_t

cdef extern from *:
    """
    /* Beyond this, segment endpoints are clipped in float first so that 2 * i * dy fits in
       int64. */
    #define MOVIOLA_COORD_LIMIT 268435456.0
    /* Coordinates beyond this are skipped like non-finite ones: differences of two would
       overflow. */
    #define MOVIOLA_MAX_COORD 8e307
    /* Triangles with an edge component this large are rescaled before their cross product. */
    #define MOVIOLA_SCALE_FROM 0x1p500  /* 2**500 */
    """
    const double COORD_LIMIT "MOVIOLA_COORD_LIMIT"
    const double MAX_COORD "MOVIOLA_MAX_COORD"
    const double SCALE_FROM "MOVIOLA_SCALE_FROM"


cdef inline uint8_t _byte(double v) noexcept nogil:
    """Truncate a 0-255 float colour to an integer, clamped (NaN -> 0)."""
    if v >= 255.0:
        return 255
    if v >= 0.0:
        return <uint8_t>v
    return 0


cdef inline double _clampf(double v, double lo, double hi) noexcept nogil:
    """Clamp in float (NaN -> lo) so that the later int conversion cannot overflow."""
    if v >= lo:
        return v if v <= hi else hi
    return lo


# Rounding by truncation: a few instructions, where libm's floor and ceil are calls (a fill
# rounds four times a triangle and twice a row, a texture lookup twice a sample).

cdef inline double _floor(double v) noexcept nogil:
    """floor(v) for |v| < 2**62: the same number."""
    cdef int64_t i = <int64_t>v
    return <double>(i - 1) if <double>i > v else <double>i


cdef inline int64_t _ceil_clamped(double v, double lo, double hi) noexcept nogil:
    """``ceil(_clampf(v, lo, hi))`` as an integer, for bounds within +-2**62."""
    cdef double c = _clampf(v, lo, hi)
    cdef int64_t t = <int64_t>c  # towards zero
    return t + 1 if <double>t < c else t
