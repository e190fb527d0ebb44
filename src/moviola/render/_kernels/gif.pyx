# cython: language_level=3
"""The GIF LZW encoder: palette indices -> GIF image data. A hot loop of the animation
pipeline, compiled here because Pillow's GIF encoder holds the GIL while it compresses,
which serialised the worker threads. The loop runs without the GIL."""

import numpy as np

from libc.stdint cimport int16_t, int32_t, int64_t, uint8_t

cdef enum:
    _LZW_HASH = 8192  # open-addressing table; at most 4096 - 258 entries between clear codes


cdef struct _Bits:
    int64_t pos    # next byte of out
    int64_t acc    # pending bits, least significant first
    int64_t nacc   # how many


cdef inline void _emit(uint8_t[::1] out, _Bits* b, int64_t code, int64_t bits) noexcept nogil:
    """Append ``code`` (``bits`` wide) to the pending bits; write the whole bytes."""
    b.acc |= code << b.nacc
    b.nacc += bits
    while b.nacc >= 8:
        out[b.pos] = b.acc & 255
        b.pos += 1
        b.acc >>= 8
        b.nacc -= 8


cdef int64_t _lzw(const uint8_t[::1] pixels, uint8_t[::1] out, int32_t[::1] keys,
                  int16_t[::1] codes) noexcept nogil:
    """The LZW codes of ``pixels`` packed into ``out``; returns the number of bytes."""
    cdef int64_t n = pixels.shape[0], k, h
    cdef int32_t cur, p, key, found
    cdef int64_t clear = 256, end = 257, bits = 9, limit = 512, running = 258
    cdef _Bits b
    b.pos = 0
    b.acc = 0
    b.nacc = 0
    _emit(out, &b, clear, bits)
    cur = -1 if n == 0 else pixels[0]
    for k in range(1, n):
        p = pixels[k]
        key = (cur << 8) | p
        h = ((key >> 12) ^ key) & (_LZW_HASH - 1)
        found = keys[h]
        while found != -1 and found != key:
            h = (h + 1) & (_LZW_HASH - 1)
            found = keys[h]
        if found == key:
            cur = codes[h]
            continue
        _emit(out, &b, cur, bits)
        if running >= limit and bits < 12:
            bits += 1
            limit = 1 << bits
        cur = p
        if running >= 4095:
            _emit(out, &b, clear, bits)
            bits = 9
            limit = 512
            running = 258
            keys[:] = -1
        else:
            keys[h] = key
            codes[h] = <int16_t>running
            running += 1
    if cur >= 0:
        _emit(out, &b, cur, bits)
        if running >= limit and bits < 12:
            bits += 1
    _emit(out, &b, end, bits)
    if b.nacc > 0:
        out[b.pos] = b.acc & 255
        b.pos += 1
    return b.pos


cdef int64_t _sub_blocks(const uint8_t[::1] data, int64_t n, uint8_t[::1] out) noexcept nogil:
    """``data[:n]`` as GIF sub-blocks in ``out``: runs of at most 255 bytes after their
    length, then a 0; returns the number of bytes."""
    cdef int64_t pos = 0, start = 0, size, i
    while start < n:
        size = min(255, n - start)
        out[pos] = <uint8_t>size
        for i in range(size):
            out[pos + 1 + i] = data[start + i]
        pos += 1 + size
        start += 255
    out[pos] = 0
    return pos + 1


def gif_lzw_kernel(const uint8_t[::1] pixels):
    """GIF image data (code size 8) of ``pixels`` (n,) uint8: the LZW codes in sub-blocks of
    at most 255 bytes, each after its length byte, and the empty block that ends them.

    The same code sequence as giflib's encoder: a clear code first; after each code is
    written, the code width grows when the next free code no longer fits; a clear code when
    the table reaches 4095 entries; the end code last; bits packed least significant first.
    The table is int32 keys and int16 codes (48 kB, in L1/L2 cache).
    """
    cdef int64_t n = pixels.shape[0], used, total
    packed = np.empty(2 * n + 16, dtype=np.uint8)
    keys = np.full(_LZW_HASH, -1, dtype=np.int32)  # prefix code << 8 | pixel, or -1
    codes = np.zeros(_LZW_HASH, dtype=np.int16)
    cdef uint8_t[::1] packed_v = packed
    cdef int32_t[::1] keys_v = keys
    cdef int16_t[::1] codes_v = codes
    with nogil:
        used = _lzw(pixels, packed_v, keys_v, codes_v)
    blocks = np.empty(used + (used + 254) // 255 + 1, dtype=np.uint8)
    cdef uint8_t[::1] blocks_v = blocks
    with nogil:
        total = _sub_blocks(packed_v, used, blocks_v)
    return blocks[:total]
