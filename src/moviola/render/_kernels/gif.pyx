# cython: language_level=3
"""The GIF encoder's loops: the box where a frame differs from the one before, each pixel's
palette entry, and LZW (palette indices -> GIF image data). Hot loops of the animation
pipeline, compiled here because Pillow holds the GIL while it compresses and while it copies a
frame in and out, which serialised the worker threads. The loops run without the GIL."""

import numpy as np

from libc.stdint cimport int16_t, int32_t, int64_t, uint8_t, uint32_t
from libc.string cimport memcmp, memset

cdef enum:
    # Open addressing, at most 4096 - 258 entries between clear codes: a quarter full at most,
    # so that a search rarely probes twice.
    _LZW_BITS = 14
    _CELLS = 64 * 64 * 64  # colour cells: the top six bits of each channel

GIF_CELLS = _CELLS  # the length of gif_indices_kernel's cells


cdef int64_t _first_change(const uint8_t* a, const uint8_t* b, int64_t n) noexcept nogil:
    """The first byte where a[:n] and b[:n] differ, or n."""
    cdef int64_t i
    for i in range(n):
        if a[i] != b[i]:
            return i
    return n


cdef int64_t _last_change(const uint8_t* a, const uint8_t* b, int64_t n) noexcept nogil:
    """The last byte where a[:n] and b[:n] differ, or -1."""
    cdef int64_t i
    for i in range(n - 1, -1, -1):
        if a[i] != b[i]:
            return i
    return -1


def gif_changed_box(const uint8_t[:, :, ::1] image, const uint8_t[:, :, ::1] previous):
    """``(top, left, bottom, right)``: the smallest rectangle of ``image`` ``(H, W, 3)``
    holding every pixel that differs from ``previous`` (the same shape); ``None`` if none
    does."""
    if image.shape[0] != previous.shape[0] or image.shape[1] != previous.shape[1] or (
            image.shape[2] != 3 or previous.shape[2] != 3):
        raise ValueError("image and previous must both be (H, W, 3)")
    cdef int64_t h = image.shape[0], n = 3 * image.shape[1], y, tail, top = -1, bottom = -1
    cdef int64_t first = n, last = -1
    if h == 0 or n == 0:
        return None
    cdef const uint8_t* a = &image[0, 0, 0]
    cdef const uint8_t* b = &previous[0, 0, 0]
    with nogil:
        for y in range(h):
            if memcmp(a + y * n, b + y * n, n) != 0:
                if top < 0:
                    top = y
                bottom = y
                # Only bytes before the first change so far can move it, and after the last;
                # most rows have neither, which memcmp tells fastest.
                if first > 0 and memcmp(a + y * n, b + y * n, first) != 0:
                    first = _first_change(a + y * n, b + y * n, first)
                tail = last + 1
                if tail < n and memcmp(a + y * n + tail, b + y * n + tail, n - tail) != 0:
                    last = tail + _last_change(a + y * n + tail, b + y * n + tail, n - tail)
    if top < 0:
        return None
    return top, first // 3, bottom + 1, last // 3 + 1


cdef struct _ByRed:
    # The palette's entries sorted by red (stable): their indices and their reds; first[v]
    # is how many entries have a red below v, where those of red v start.
    int32_t n
    int16_t order[256]
    int32_t red[256]
    int32_t first[257]


cdef void _sort_by_red(const uint8_t[::1] palette, _ByRed* s) noexcept nogil:
    """``s``: ``palette``'s entries sorted by red, by counting (stable: by index on a tie)."""
    cdef int32_t i, v
    cdef int32_t at[256]
    s.n = <int32_t>(palette.shape[0] // 3)
    for v in range(257):
        s.first[v] = 0
    for i in range(s.n):
        s.first[palette[3 * i] + 1] += 1
    for v in range(256):
        s.first[v + 1] += s.first[v]
        at[v] = s.first[v]
    for i in range(s.n):
        v = palette[3 * i]
        s.order[at[v]] = <int16_t>i
        s.red[at[v]] = v
        at[v] += 1


cdef inline void _consider(const uint8_t[::1] palette, int16_t i, int32_t dr, int32_t g,
                           int32_t b, int32_t* best_d, int16_t* best) noexcept nogil:
    """Entry ``i`` (red difference ``dr``) becomes the best if nearer, or as near and first."""
    cdef int32_t dg = g - palette[3 * i + 1], db = b - palette[3 * i + 2]
    cdef int32_t d = dr * dr + dg * dg + db * db
    if d < best_d[0] or (d == best_d[0] and i < best[0]):
        best_d[0], best[0] = d, i


cdef inline int16_t _nearest(const uint8_t[::1] palette, const _ByRed* s, int32_t r,
                             int32_t g, int32_t b) noexcept nogil:
    """The entry of ``palette`` (RGB triples) nearest (r, g, b) by squared distance; of
    equally near ones the first. Outwards from r in the entries sorted by red, each way until
    the red difference alone is farther than the best so far (so no tie is missed either)."""
    cdef int32_t lo = s.first[r] - 1, hi = s.first[r], dr, best_d = 1 << 30
    cdef int16_t best = 0
    while lo >= 0 or hi < s.n:
        if hi < s.n:
            dr = s.red[hi] - r
            if dr * dr <= best_d:
                _consider(palette, s.order[hi], dr, g, b, &best_d, &best)
                hi += 1
            else:
                hi = s.n
        if lo >= 0:
            dr = r - s.red[lo]
            if dr * dr <= best_d:
                _consider(palette, s.order[lo], dr, g, b, &best_d, &best)
                lo -= 1
            else:
                lo = -1
    return best


def gif_indices_kernel(const uint8_t[:, :, :] region, const uint8_t[::1] palette,
                           int16_t[::1] cells):
    """``(H * W,) uint8``: the palette entry of each pixel of ``region`` ``(H, W, 3)``, rows
    in order, as Pillow's ``quantize(palette=..., dither=NONE)`` maps them.

    That is: a pixel stands for its colour cell (each channel's low two bits cleared), and a
    cell's entry is the one of ``palette`` (1 to 256 RGB triples) nearest the cell's colour, the
    first of equally near ones. ``cells`` ``(64**3,) int16`` remembers each cell's entry
    (``cell = r >> 2 | (g >> 2) << 6 | (b >> 2) << 12``; -1 for not yet known) from one call to
    the next: it must be kept for one palette only, and by one thread at a time.
    """
    cdef int64_t h = region.shape[0], w = region.shape[1], y, x, k = 0
    cdef int32_t r, g, b, cell
    cdef int16_t c
    if region.shape[2] != 3:
        raise ValueError("region must be (H, W, 3)")
    if palette.shape[0] % 3 != 0 or not 3 <= palette.shape[0] <= 768:
        raise ValueError("palette must hold 1 to 256 RGB triples")
    if cells.shape[0] != _CELLS:
        raise ValueError(f"cells must have {GIF_CELLS} entries")
    out = np.empty(h * w, dtype=np.uint8)
    cdef uint8_t[::1] out_v = out
    cdef int16_t entries = <int16_t>(palette.shape[0] // 3)
    cdef const uint8_t* px
    cdef int64_t step = region.strides[1], channel = region.strides[2]
    cdef _ByRed by_red
    with nogil:
        _sort_by_red(palette, &by_red)
        for y in range(h):
            px = &region[y, 0, 0] if w > 0 else NULL
            for x in range(w):
                r = px[0]
                g = px[channel]
                b = px[2 * channel]
                px += step
                cell = (r >> 2) | ((g >> 2) << 6) | ((b >> 2) << 12)
                c = cells[cell]
                if c < 0 or c >= entries:  # unknown (or not from this palette)
                    c = _nearest(palette, &by_red, r & 0xfc, g & 0xfc, b & 0xfc)
                    cells[cell] = c
                out_v[k] = <uint8_t>c
                k += 1
    return out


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


cdef int64_t _lzw(const uint8_t[::1] pixels, uint8_t[::1] out, uint32_t[::1] table
                  ) noexcept nogil:
    """The LZW codes of ``pixels`` packed into ``out``; returns the number of bytes.

    ``table`` (2**_LZW_BITS entries, all 0): each string in it is its prefix's code and last
    pixel (20 bits) above its own code (12 bits, never 0: codes start at 258), found by one
    load from a multiplicative hash of the key."""
    cdef int64_t n = pixels.shape[0], k
    cdef uint32_t cur, p, key, entry, h, mask = (1 << _LZW_BITS) - 1
    cdef int64_t clear = 256, end = 257, bits = 9, limit = 512, running = 258
    cdef _Bits b
    b.pos = 0
    b.acc = 0
    b.nacc = 0
    _emit(out, &b, clear, bits)
    cur = 0 if n == 0 else pixels[0]
    for k in range(1, n):
        p = pixels[k]
        key = (cur << 8) | p
        h = (key * 2654435761u) >> (32 - _LZW_BITS)
        entry = table[h]
        while entry != 0 and (entry >> 12) != key:
            h = (h + 1) & mask
            entry = table[h]
        if entry != 0:
            cur = entry & 4095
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
            memset(&table[0], 0, (mask + 1) * sizeof(uint32_t))
        else:
            table[h] = (key << 12) | <uint32_t>running
            running += 1
    if n > 0:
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
    The table is one uint32 an entry (64 kB, in L2 cache).
    """
    cdef int64_t n = pixels.shape[0], used, total
    packed = np.empty(2 * n + 16, dtype=np.uint8)
    table = np.zeros(1 << _LZW_BITS, dtype=np.uint32)
    cdef uint8_t[::1] packed_v = packed
    cdef uint32_t[::1] table_v = table
    with nogil:
        used = _lzw(pixels, packed_v, table_v)
    blocks = np.empty(used + (used + 254) // 255 + 1, dtype=np.uint8)
    cdef uint8_t[::1] blocks_v = blocks
    with nogil:
        total = _sub_blocks(packed_v, used, blocks_v)
    return blocks[:total]
