# cython: language_level=3
"""A bounding volume hierarchy over triangles, built by the surface area heuristic (binned).

Input: ``tris (T, 3, 3) float64`` (triangle, vertex, xyz).
Knows: binned SAH (16 bins on each axis of the centroids' box; a split is taken when it is
cheaper than a leaf), leaves of at most 8 triangles unless no split separates them.
Output: ``bounds (N, 6) float64`` (min xyz, max xyz per node), ``links (N, 2) int32``
(a leaf: first triangle and count > 0; an inner node: its left child, 0 — the right child is
left + 1), and ``order (T,) int32``: the triangles as the leaves list them. Node 0 is the root.
The build depends only on ``tris`` (no randomness, no threads), so it is the same every run.
"""

import numpy as np

from libc.math cimport INFINITY
from libc.stdint cimport int32_t

cdef enum:
    _BINS = 16
    _LEAF = 8  # at most this many triangles in a leaf, where a split exists
    _SMALL = 2  # fewer than this: always a leaf


cdef inline double _area(double* b) noexcept nogil:
    cdef double dx = b[3] - b[0], dy = b[4] - b[1], dz = b[5] - b[2]
    if dx < 0:
        return 0.0
    return dx * dy + dy * dz + dz * dx


cdef inline void _empty(double* b) noexcept nogil:
    b[0] = b[1] = b[2] = INFINITY
    b[3] = b[4] = b[5] = -INFINITY


cdef inline void _grow(double* b, const double* lo, const double* hi) noexcept nogil:
    # Plain comparisons, not fmin/fmax (library calls without -ffast-math); no NaN reaches
    # here. Selections, not branches: the compiler makes them min and max instructions.
    b[0] = lo[0] if lo[0] < b[0] else b[0]
    b[1] = lo[1] if lo[1] < b[1] else b[1]
    b[2] = lo[2] if lo[2] < b[2] else b[2]
    b[3] = hi[0] if hi[0] > b[3] else b[3]
    b[4] = hi[1] if hi[1] > b[4] else b[4]
    b[5] = hi[2] if hi[2] > b[5] else b[5]


cdef void _boxes(const double[:, :, ::1] tris, double[:, ::1] box, double[:, ::1] cen
                 ) noexcept nogil:
    """Each triangle's box, a hair larger (the intersection test's rounding may accept a
    point just outside a triangle: the box must not reject what the test accepts), and its
    centroid."""
    cdef Py_ssize_t t, k
    cdef double lo, hi, pad, a, b, c
    for t in range(tris.shape[0]):
        pad = 0.0
        for k in range(3):
            a, b, c = tris[t, 0, k], tris[t, 1, k], tris[t, 2, k]
            lo = a if a < b else b
            lo = lo if lo < c else c
            hi = a if a > b else b
            hi = hi if hi > c else c
            box[t, k], box[t, 3 + k] = lo, hi
            cen[t, k] = (a + b + c) / 3.0
            pad = hi - lo if hi - lo > pad else pad
        pad = 1e-9 * pad + 1e-300
        for k in range(3):
            box[t, k] -= pad
            box[t, 3 + k] += pad


cdef int _split(double[:, ::1] box, double[:, ::1] cen, int32_t[::1] order, int first,
                int count, double* node_box) noexcept nogil:
    """Partition ``order[first:first+count]`` by the cheapest binned SAH split; returns how
    many go left (0: make a leaf)."""
    cdef double cb[6]
    cdef double bins[_BINS][6]
    cdef int counts[_BINS]
    cdef double left_area[_BINS]
    cdef double acc[6]
    cdef int left_count[_BINS]
    cdef int i, k, axis, b, n, best_axis = -1, best_bin = 0, lo, hi, t
    cdef double best = INFINITY, cost, scale, extent
    _empty(cb)
    for i in range(first, first + count):
        _grow(cb, &cen[order[i], 0], &cen[order[i], 0])
    # Every axis is binned (binning only the longest made rays twice as slow, for no faster
    # build: benchmarks/README.md).
    for axis in range(3):
        extent = cb[3 + axis] - cb[axis]
        if not extent > 0:
            continue
        scale = _BINS / extent
        for b in range(_BINS):
            _empty(bins[b])
            counts[b] = 0
        for i in range(first, first + count):
            t = order[i]
            b = <int>((cen[t, axis] - cb[axis]) * scale)
            b = 0 if b < 0 else (_BINS - 1 if b >= _BINS else b)
            counts[b] += 1
            _grow(bins[b], &box[t, 0], &box[t, 3])
        _empty(acc)
        n = 0
        for b in range(_BINS - 1):  # left_area[b]: bins 0..b
            n += counts[b]
            _grow(acc, &bins[b][0], &bins[b][3])
            left_area[b] = _area(acc)
            left_count[b] = n
        _empty(acc)
        n = 0
        for b in range(_BINS - 1, 0, -1):  # the right side of a split after bin b - 1
            n += counts[b]
            _grow(acc, &bins[b][0], &bins[b][3])
            if left_count[b - 1] == 0 or n == 0:
                continue
            cost = left_area[b - 1] * left_count[b - 1] + _area(acc) * n
            if cost < best:
                best, best_axis, best_bin = cost, axis, b
    if best_axis < 0:
        return 0
    # The cost of a split: one box test (as much as a triangle test, say) plus the triangles
    # of each side weighted by the chance a ray through this node enters it.
    if count <= _LEAF and _area(node_box) + best >= _area(node_box) * count:
        return 0
    axis = best_axis
    scale = _BINS / (cb[3 + axis] - cb[axis])
    lo, hi = first, first + count - 1
    while lo <= hi:
        t = order[lo]
        b = <int>((cen[t, axis] - cb[axis]) * scale)
        b = 0 if b < 0 else (_BINS - 1 if b >= _BINS else b)
        if b < best_bin:
            lo += 1
        else:
            order[lo], order[hi] = order[hi], order[lo]
            hi -= 1
    return lo - first


cdef int _build(double[:, ::1] box, double[:, ::1] cen, int32_t[::1] order,
                double[:, ::1] bounds, int32_t[:, ::1] links) noexcept nogil:
    """Fill the nodes depth first from an explicit stack; returns the node count."""
    cdef int stack_node[128]
    cdef int stack_first[128]
    cdef int stack_count[128]
    cdef int sp = 0, used = 1, node, first, count, i, left
    stack_node[0], stack_first[0], stack_count[0] = 0, 0, order.shape[0]
    sp = 1
    while sp > 0:
        sp -= 1
        node, first, count = stack_node[sp], stack_first[sp], stack_count[sp]
        _empty(&bounds[node, 0])
        for i in range(first, first + count):
            _grow(&bounds[node, 0], &box[order[i], 0], &box[order[i], 3])
        left = 0
        if count >= _SMALL and sp + 2 < 128:
            left = _split(box, cen, order, first, count, &bounds[node, 0])
        if left == 0:
            links[node, 0], links[node, 1] = first, count
            continue
        links[node, 0], links[node, 1] = used, 0
        stack_node[sp], stack_first[sp], stack_count[sp] = used, first, left
        stack_node[sp + 1], stack_first[sp + 1], stack_count[sp + 1] = (
            used + 1, first + left, count - left)
        sp += 2
        used += 2
    return used


def build_bvh(tris_view):
    """``tris (T, 3, 3) float64`` -> ``(bounds (N, 6), links (N, 2) int32, order (T,))``."""
    tris = np.ascontiguousarray(tris_view, dtype=np.float64).reshape(-1, 3, 3)
    n = tris.shape[0]
    box = np.empty((n, 6), dtype=np.float64)
    cen = np.empty((n, 3), dtype=np.float64)
    cdef const double[:, :, ::1] tris_v = tris
    order = np.arange(n, dtype=np.int32)
    bounds = np.empty((max(2 * n - 1, 1), 6), dtype=np.float64)
    links = np.zeros((max(2 * n - 1, 1), 2), dtype=np.int32)
    cdef double[:, ::1] box_v = box, cen_v = cen, bounds_v = bounds
    cdef int32_t[::1] order_v = order
    cdef int32_t[:, ::1] links_v = links
    cdef int used
    if n == 0:
        bounds[0] = (1.0, 1.0, 1.0, -1.0, -1.0, -1.0)  # an empty box: no ray enters it
        return bounds, links, order
    with nogil:
        _boxes(tris_v, box_v, cen_v)
        used = _build(box_v, cen_v, order_v, bounds_v, links_v)
    return bounds[:used].copy(), links[:used].copy(), order
