from libc.stdint cimport uint8_t

cdef void _segment(uint8_t[:, :, ::1] color, double[:, ::1] zbuf, double x0, double y0,
                   double z0, double x1, double y1, double z1, uint8_t r, uint8_t g,
                   uint8_t b) noexcept nogil
