from libc.stdint cimport int64_t, uint8_t

cdef int64_t _segment(uint8_t[:, :, ::1] color, double[:, ::1] zbuf, double x0, double y0,
                      double z0, double x1, double y1, double z1, uint8_t r, uint8_t g,
                      uint8_t b) noexcept nogil
