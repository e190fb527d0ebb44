# cython: language_level=3
# distutils: extra_compile_args=-fopenmp
# distutils: extra_link_args=-fopenmp
"""The ray tracer's hot loop: rays through a BVH of triangles, Phong at each hit, shadow rays,
mirror reflection and refraction; rows of the picture in parallel (OpenMP).

Input (all C-contiguous; view space, x right, y up, the viewer looking down -z):
``tris (T, 9)`` and ``normals (T, 9)`` (three vertices, three vertex normals, in the BVH's
order), ``mat (T,) int32`` into ``mats (M, 13)`` (ka rgb, kd rgb, ks rgb, reflect, transmit,
ior, shine), the BVH ``bounds (N, 6)``, ``links (N, 2) int32`` (``bvh.pyx``), ``lights (L, 6)``
(unit direction towards the light, colour), ``ambient (3,)``, ``background (3,)`` (the colour a
ray that hits nothing sees, 0-255); textures: ``uvs (T, 6)`` each triangle's corners' (u, v),
``tex (T, 2) int32`` its texture's first level in ``levels`` and how many (-1, 0: none), the
texture pyramids ``texels`` and ``levels (L, 3) int64`` as ``render/_kernels/texels.pxd`` reads
them.
Knows: the course's Phong equation with a shadow ray per light (a transmitting surface passes
its ``transmit`` fraction of the light, without bending it); a surface's colour is
``(1 - reflect - transmit) * phong + reflect * mirror + transmit * refracted``, Snell's law with
total internal reflection (its share goes to the mirror ray); on a textured triangle
ka = kd = the texel / 255, sampled as the rasterizer samples it, at the hit's barycentric
(u, v), for a primary ray's footprint from the derivatives of (u, v) across the screen (the
rasterizer's), for a reflected or refracted one from a cone that has grown with the distance
travelled as the primary ray's footprint grows; a ray that hits nothing — a primary, a
reflected or a refracted one — sees the background (as POV-Ray's do); rays recurse to
``max_depth`` (beyond it they see black). Triangles are two-sided: the normals are turned to
face the ray, so the back faces of glass refract the right way. Secondary and shadow rays start ``eps`` off the
surface along its geometric normal (no acne). Primary rays: ``perspective`` 0 — orthographic
along -z from z = ``z_start`` through (column, world row); 1 — from the eye at the origin,
direction ((x - W/2) / F, (y - H/2) / F, -1), hits nearer than depth 1 (the rasterizer's near
plane) ignored. Each pixel takes ``aa x aa`` samples at the centres of a regular grid of
sub-pixels. A ray's hit is its nearest (of two at one t, the lower triangle's), whatever
order the search tries triangles in: orthographic samples of a pixel go down the BVH as one
packet, and so do their shadow rays towards a light (``Ray``), each ray finding what it
would alone; a shadow ray alone is searched from the leaf of the triangle it leaves.
Output: ``color (H, W, 3) uint8`` (the mean of the samples, each clamped to 0-255, truncated)
and ``zbuf (H, W) float64`` (the nearest sample's depth as the rasterizer stores it: z, or
1 / depth in perspective; -inf where no ray hit), written in place. Every pixel is computed
alone, in a fixed order, so the picture is the same for any number of threads.
"""

import numpy as np

from cython.parallel cimport prange
from libc.math cimport INFINITY, fabs, pow, sqrt
from libc.stdint cimport int32_t, int64_t, uint8_t

from moviola.render._kernels.texels cimport _check_image, _footprint, _sample

cdef enum:
    _STACK = 64
    _PACKET = 16  # orthographic samples of a pixel traced together, at most
    _LIGHTS = 8  # their shadow rays too, with at most this many lights
    _MAT = 13
    _SHADOW_STEPS = 32


cdef struct Scene:
    const double* tris
    const double* normals
    const int32_t* mat
    const double* mats
    const double* bounds
    const double* pairs  # bounds, each two children's side by side: _pairs
    const int32_t* links
    const int32_t* parent  # (N,) each node's parent (the root's: -1)
    const int32_t* leaf  # (T,) the leaf that lists each triangle
    const double* lights
    int nlights
    double ambient[3]
    double background[3]
    double eps
    int max_depth
    bint glass  # some material transmits (shadow rays must look past such surfaces)
    const double* uvs
    const int32_t* tex
    const uint8_t* texels
    const int64_t* levels
    # The primary rays' camera, for a footprint: perspective or not, F, the canvas, samples.
    int perspective
    double focal, width, height, aa


cdef struct Sample:
    # Where a ray's footprint comes from: the screen position of its primary ray (x, y)
    # and, once it has bounced, the cone: its width where the ray starts and its growth
    # per unit of distance.
    double x
    double y
    double width
    double spread


cdef struct Hit:
    double t
    double u
    double v
    int tri


cdef inline double _dot(const double* a, const double* b) noexcept nogil:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


cdef inline void _cross(const double* a, const double* b, double* out) noexcept nogil:
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


cdef inline bint _unit(double* v) noexcept nogil:
    cdef double n = sqrt(_dot(v, v))
    if not n > 0:
        return False
    v[0] /= n
    v[1] /= n
    v[2] /= n
    return True


cdef extern from *:
    """
    #if defined(__SSE2__)
    #include <emmintrin.h>
    #endif
    /* _box of two boxes laid side by side (each plane's value for the left box, then the
       right: _pairs), both at once where the machine has SSE2: the same IEEE operations
       (maxpd and minpd select as the scalar comparisons do), so the same t's. */
    static inline void moviola_two_boxes(const double* b, const double* on, const double* of,
                                         const double* inv, const int* near, const int* far,
                                         double tmin, double tmax, double* t) {
    #if defined(__SSE2__)
        __m128d lo = _mm_set1_pd(tmin), hi = _mm_set1_pd(tmax), ok;
        int k;
        for (k = 0; k < 3; k++) {
            __m128d ik = _mm_set1_pd(inv[k]);
            __m128d tn = _mm_mul_pd(_mm_sub_pd(_mm_loadu_pd(b + 2 * near[k]),
                                               _mm_set1_pd(on[k])), ik);
            __m128d tf = _mm_mul_pd(_mm_sub_pd(_mm_loadu_pd(b + 2 * far[k]),
                                               _mm_set1_pd(of[k])), ik);
            lo = _mm_max_pd(tn, lo);
            hi = _mm_min_pd(tf, hi);
        }
        ok = _mm_cmple_pd(lo, hi);
        _mm_storeu_pd(t, _mm_or_pd(_mm_and_pd(ok, lo),
                                   _mm_andnot_pd(ok, _mm_set1_pd(INFINITY))));
    #else
        int k, c;
        for (c = 0; c < 2; c++) {
            double lo = tmin, hi = tmax, tn, tf;
            for (k = 0; k < 3; k++) {
                tn = (b[2 * near[k] + c] - on[k]) * inv[k];
                tf = (b[2 * far[k] + c] - of[k]) * inv[k];
                lo = tn > lo ? tn : lo;
                hi = tf < hi ? tf : hi;
            }
            t[c] = lo <= hi ? lo : INFINITY;
        }
    #endif
    }
    """
    void _two_boxes "moviola_two_boxes"(const double* b, const double* on, const double* of,
                                         const double* inv, const int* near, const int* far,
                                         double tmin, double tmax, double* t) noexcept nogil


cdef struct Ray:
    # What the slab test needs of o + t d: 1 / d (a zero component: 1e300), on each axis
    # which of a box's planes the ray meets first (its min if d goes up the axis), and the
    # origin, o for both planes. A packet of rays along one d (_packet_ray) is tested as one
    # ray whose origin is, for each plane, the packet's origin that meets it soonest (near)
    # or leaves it last (far): the slab test's t's only grow or only shrink with o, rounding
    # included, so the packet enters every box one of its rays enters.
    const double* on
    const double* of
    double inv[3]
    int near[3]  # into a box's (min xyz, max xyz)
    int far[3]


cdef inline void _ray(const double* o, const double* d, Ray* r) noexcept nogil:
    cdef int k
    r.on = r.of = o
    for k in range(3):
        r.inv[k] = 1.0 / d[k] if d[k] != 0.0 else 1e300
        r.near[k] = k if r.inv[k] >= 0.0 else 3 + k
        r.far[k] = 3 + k if r.inv[k] >= 0.0 else k


cdef inline double _box(const double* b, const Ray* r, double tmin, double tmax) noexcept nogil:
    """Where the ray enters box ``b`` within (tmin, tmax), or INFINITY if it misses. The
    near plane's t is the smaller of the two (rounding keeps their order): the same as
    comparing them, without the comparison."""
    cdef double tn, tf
    cdef int k
    for k in range(3):
        tn = (b[r.near[k]] - r.on[k]) * r.inv[k]
        tf = (b[r.far[k]] - r.of[k]) * r.inv[k]
        tmin = tn if tn > tmin else tmin
        tmax = tf if tf < tmax else tmax
    return tmin if tmin <= tmax else INFINITY


cdef inline void _triangle(const double* p, int tri, const double* o, const double* d,
                           double tmin, Hit* h) noexcept nogil:
    """Moller-Trumbore, both sides: record the hit in ``h`` if nearer than ``h.t`` (or as
    near and of a lower index: which hit is the nearest does not depend on the order the
    triangles are tried in)."""
    cdef double e1[3]
    cdef double e2[3]
    cdef double s[3]
    cdef double q[3]
    cdef double pv[3]
    cdef double det, inv, u, v, t
    cdef int k
    for k in range(3):
        e1[k] = p[3 + k] - p[k]
        e2[k] = p[6 + k] - p[k]
        s[k] = o[k] - p[k]
    _cross(d, e2, pv)
    det = _dot(e1, pv)
    if det == 0.0:
        return
    inv = 1.0 / det
    u = _dot(s, pv) * inv
    if u < 0.0 or u > 1.0:
        return
    _cross(s, e1, q)
    v = _dot(d, q) * inv
    if v < 0.0 or u + v > 1.0:
        return
    t = _dot(e2, q) * inv
    if t > tmin and (t < h.t or (t == h.t and tri < h.tri)):
        h.t, h.u, h.v, h.tri = t, u, v, tri


cdef bint _nearest(const Scene* s, const double* o, const double* d, double tmin,
                   Hit* h) noexcept nogil:
    """The nearest hit beyond ``tmin`` along o + t d (any length of d)."""
    cdef Ray r
    cdef int stack[_STACK]
    cdef int sp = 0, node, k, first, count
    _ray(o, d, &r)
    h.t = INFINITY
    h.tri = -1
    if _box(s.bounds, &r, tmin, INFINITY) == INFINITY:
        return False
    stack[0] = 0
    sp = 1
    while sp > 0:
        sp -= 1
        node = stack[sp]
        first, count = s.links[2 * node], s.links[2 * node + 1]
        if count > 0:
            for k in range(first, first + count):
                _triangle(&s.tris[9 * k], k, o, d, tmin, h)
            continue
        sp = _push_children(s, first, &r, tmin, h.t, stack, sp)
    return h.tri >= 0


cdef inline int _push_children(const Scene* s, int left, const Ray* r, double tmin,
                               double tmax, int* stack, int sp) noexcept nogil:
    """Push the children ``left`` and ``left + 1`` the ray enters within (tmin, tmax), the
    nearer last (it is taken first; the left one on a tie); returns the new stack size."""
    cdef double t[2]
    cdef double tl, tr
    cdef int near = left, far = left + 1
    _two_boxes(&s.pairs[6 * left], r.on, r.of, r.inv, r.near, r.far, tmin, tmax, t)
    tl, tr = t[0], t[1]
    if sp + 2 > _STACK:
        return sp  # deeper than any SAH tree of a real scene; cannot happen below 2**32
    if tr < tl:
        near, far = far, near
        tl, tr = tr, tl
    if tr != INFINITY:
        stack[sp] = far
        sp += 1
    if tl != INFINITY:
        stack[sp] = near
        sp += 1
    return sp


cdef inline void _packet_ray(const double* origins, int n, const double* d, double* on,
                             double* of, Ray* r) noexcept nogil:
    """The ``Ray`` of the ``n`` rays origins[i] + t d as one: its origins ``on`` and ``of``."""
    cdef double lo, hi
    cdef int i, k
    _ray(origins, d, r)
    for k in range(3):
        lo = hi = origins[k]
        for i in range(1, n):
            lo = origins[3 * i + k] if origins[3 * i + k] < lo else lo
            hi = origins[3 * i + k] if origins[3 * i + k] > hi else hi
        on[k] = hi if r.inv[k] >= 0.0 else lo  # the nearest t at the near plane
        of[k] = lo if r.inv[k] >= 0.0 else hi  # the farthest at the far one
    r.on, r.of = on, of


cdef void _opaque_packet(const Scene* s, const double* origins, int n, const double* d,
                         bint* blocked) noexcept nogil:
    """``_opaque_hit`` of each of the ``n`` rays origins[i] + t d, into ``blocked[i]``: the
    packet goes down the BVH as one ``Ray``, each ray not yet blocked trying the triangles
    of each leaf it enters, until every ray is."""
    cdef Ray r
    cdef double on[3]
    cdef double of[3]
    cdef int stack[_STACK]
    cdef int sp = 1, node, i, free = n
    _packet_ray(origins, n, d, on, of, &r)
    for i in range(n):
        blocked[i] = False
    if _box(s.bounds, &r, 0.0, INFINITY) == INFINITY:
        return
    stack[0] = 0
    while sp > 0:
        sp -= 1
        node = stack[sp]
        if s.links[2 * node + 1] == 0:
            sp = _push_children(s, s.links[2 * node], &r, 0.0, INFINITY, stack, sp)
            continue
        for i in range(n):
            if not blocked[i] and _any_in_leaf(s, node, &origins[3 * i], d):
                blocked[i] = True
                free -= 1
        if free == 0:
            return


cdef void _nearest_packet(const Scene* s, const double* origins, int n, const double* d,
                          double tmin, Hit* hits) noexcept nogil:
    """The nearest hit beyond ``tmin`` of each of the ``n`` rays origins[i] + t d, as
    ``_nearest`` finds it: the packet goes down the BVH as one ``Ray`` (it enters every box
    one of its rays enters), as far as its farthest hit so far, and each of its rays tries
    every triangle of each leaf the packet enters."""
    cdef Ray r
    cdef double on[3]
    cdef double of[3]
    cdef double tmax
    cdef int stack[_STACK]
    cdef int sp, node, i, k, first, count
    _packet_ray(origins, n, d, on, of, &r)
    for i in range(n):
        hits[i].t = INFINITY
        hits[i].tri = -1
    if _box(s.bounds, &r, tmin, INFINITY) == INFINITY:
        return
    tmax = INFINITY
    stack[0] = 0
    sp = 1
    while sp > 0:
        sp -= 1
        node = stack[sp]
        first, count = s.links[2 * node], s.links[2 * node + 1]
        if count == 0:
            sp = _push_children(s, first, &r, tmin, tmax, stack, sp)
            continue
        tmax = -INFINITY
        for i in range(n):
            for k in range(first, first + count):
                _triangle(&s.tris[9 * k], k, &origins[3 * i], d, tmin, &hits[i])
            tmax = hits[i].t if hits[i].t > tmax else tmax


cdef bint _opaque_hit(const Scene* s, const double* o, const double* d,
                      int tri) noexcept nogil:
    """Whether o + t d, t > 0, meets any surface that transmits nothing (any hit will do:
    the first found ends the search). The ray starts on (or next to) triangle ``tri``: it
    is searched from that triangle's leaf up, the leaf first, then at each node on the way
    to the root the other child's subtree. Together they are every leaf, so the answer is
    the search from the root's; but the nodes on the way up are never tested, and from
    the root down the ray would have entered each of them (they hold its start)."""
    cdef Ray r
    cdef int node = s.leaf[tri], other
    _ray(o, d, &r)
    if _any_in_leaf(s, node, o, d):
        return True
    while node != 0:
        other = node + 1 if node % 2 == 1 else node - 1  # children are 2i + 1, 2i + 2
        if _box(&s.bounds[6 * other], &r, 0.0, INFINITY) != INFINITY \
                and _any_below(s, other, &r, o, d):
            return True
        node = s.parent[node]
    return False


cdef bint _any_below(const Scene* s, int top, const Ray* r, const double* o,
                     const double* d) noexcept nogil:
    """Whether the ray meets an opaque triangle under node ``top`` (its box entered)."""
    cdef int stack[_STACK]
    cdef int sp = 1, node
    stack[0] = top
    while sp > 0:
        sp -= 1
        node = stack[sp]
        if s.links[2 * node + 1] > 0:
            if _any_in_leaf(s, node, o, d):
                return True
        else:
            sp = _push_children(s, s.links[2 * node], r, 0.0, INFINITY, stack, sp)
    return False


cdef inline bint _any_in_leaf(const Scene* s, int node, const double* o,
                              const double* d) noexcept nogil:
    cdef int k, first = s.links[2 * node], count = s.links[2 * node + 1]
    cdef Hit h
    for k in range(first, first + count):
        if s.glass and s.mats[_MAT * s.mat[k] + 10] != 0.0:
            continue
        h.t = INFINITY
        h.tri = -1
        _triangle(&s.tris[9 * k], k, o, d, 0.0, &h)
        if h.tri >= 0:
            return True
    return False


cdef void _geometric_normal(const Scene* s, int tri, double* ng) noexcept nogil:
    cdef const double* p = &s.tris[9 * tri]
    cdef double e1[3]
    cdef double e2[3]
    cdef int k
    for k in range(3):
        e1[k] = p[3 + k] - p[k]
        e2[k] = p[6 + k] - p[k]
    _cross(e1, e2, ng)
    if not _unit(ng):
        ng[0], ng[1], ng[2] = 0.0, 0.0, 1.0


cdef double _light_through(const Scene* s, const double* p, const double* l,
                           int tri) noexcept nogil:
    """The fraction of a directional light that reaches ``p`` (next to triangle ``tri``)
    along ``l``."""
    if _opaque_hit(s, p, l, tri):
        return 0.0
    return _past_glass(s, p, l)


cdef double _past_glass(const Scene* s, const double* p, const double* l) noexcept nogil:
    """The fraction of a directional light that reaches ``p`` along ``l``, which meets no
    opaque surface: what the transmitting ones it crosses let through."""
    cdef double o[3]
    cdef double ng[3]
    cdef double f = 1.0, side
    cdef Hit h
    cdef int k, step
    if not s.glass:
        return 1.0
    o[0], o[1], o[2] = p[0], p[1], p[2]
    for step in range(_SHADOW_STEPS):
        if not _nearest(s, o, l, 0.0, &h):
            return f
        f *= s.mats[_MAT * s.mat[h.tri] + 10]
        if f == 0.0:
            return 0.0
        _geometric_normal(s, h.tri, ng)
        side = 1.0 if _dot(ng, l) > 0 else -1.0
        for k in range(3):
            o[k] = o[k] + h.t * l[k] + side * s.eps * ng[k]
    return 0.0


cdef void _screen(const Scene* s, const double* p, double* out) noexcept nogil:
    """Screen x, y and q (1 / depth in perspective, else 1) of the traced-space point p."""
    if s.perspective:
        out[2] = -1.0 / p[2]
        out[0] = s.width / 2.0 + s.focal * p[0] * out[2]
        out[1] = s.height / 2.0 + s.focal * p[1] * out[2]
    else:
        out[0], out[1], out[2] = p[0], p[1], 1.0


cdef double _primary_rho2(const Scene* s, int tri, const Sample* at, double u,
                          double v) noexcept nogil:
    """The footprint of a primary ray's sample on textured triangle ``tri`` (``texels.pxd``):
    the derivatives of (u, v) across the screen at the sample, as the rasterizer takes
    them (u q, v q and q are linear in screen space), over ``aa`` samples a pixel side."""
    cdef const double* p = &s.tris[9 * tri]
    cdef const double* uv = &s.uvs[6 * tri]
    cdef const int64_t* lv = &s.levels[3 * s.tex[2 * tri]]
    cdef double c0[3]
    cdef double c1[3]
    cdef double c2[3]
    cdef double gx[3]
    cdef double gy[3]
    cdef double a0, a1, a2, q, det, ex1, ey1, ex2, ey2
    cdef int k
    _screen(s, p, c0)
    _screen(s, p + 3, c1)
    _screen(s, p + 6, c2)
    ex1, ey1, ex2, ey2 = c1[0] - c0[0], c1[1] - c0[1], c2[0] - c0[0], c2[1] - c0[1]
    det = ex1 * ey2 - ex2 * ey1
    if det == 0.0:
        return 0.0
    for k in range(3):  # k = 0: u q, 1: v q, 2: q
        a0 = c0[2] * uv[k] if k < 2 else c0[2]
        a1 = c1[2] * uv[2 + k] if k < 2 else c1[2]
        a2 = c2[2] * uv[4 + k] if k < 2 else c2[2]
        gx[k] = ((a1 - a0) * ey2 - (a2 - a0) * ey1) / det
        gy[k] = ((a2 - a0) * ex1 - (a1 - a0) * ex2) / det
    q = c0[2] + gx[2] * (at.x - c0[0]) + gy[2] * (at.y - c0[1])
    return _footprint((gx[0] - u * gx[2]) / q, (gx[1] - v * gx[2]) / q,
                      (gy[0] - u * gy[2]) / q, (gy[1] - v * gy[2]) / q,
                      <double>lv[1], <double>lv[2]) / (s.aa * s.aa)


cdef double _cone_rho2(const Scene* s, int tri, double width, const double* d,
                       const double* ng) noexcept nogil:
    """The footprint of a cone ``width`` wide arriving along ``d`` on triangle ``tri``: its
    width over the cosine, in texels (the square root of the image's area on the triangle
    over the triangle's)."""
    cdef const double* p = &s.tris[9 * tri]
    cdef const double* uv = &s.uvs[6 * tri]
    cdef const int64_t* lv = &s.levels[3 * s.tex[2 * tri]]
    cdef double e1[3]
    cdef double e2[3]
    cdef double c[3]
    cdef double area, uv_area, cosine, rho
    cdef int k
    for k in range(3):
        e1[k] = p[3 + k] - p[k]
        e2[k] = p[6 + k] - p[k]
    _cross(e1, e2, c)
    area = sqrt(_dot(c, c))
    uv_area = fabs((uv[2] - uv[0]) * (uv[5] - uv[1]) - (uv[4] - uv[0]) * (uv[3] - uv[1]))
    cosine = fabs(_dot(d, ng)) / sqrt(_dot(d, d))
    if not (area > 0.0 and cosine > 1e-6):
        return INFINITY
    rho = width / cosine * sqrt(uv_area * <double>lv[1] * <double>lv[2] / area)
    return rho * rho


cdef void _texel(const Scene* s, const Hit* h, const Sample* at, int depth, double travelled,
                 const double* d, const double* ng, double* m) noexcept nogil:
    """A textured hit's ka and kd into ``m[0:6]``: the texel at its barycentric (u, v),
    over 255."""
    cdef const double* uv = &s.uvs[6 * h.tri]
    cdef double a = 1.0 - h.u - h.v
    cdef double u = a * uv[0] + h.u * uv[2] + h.v * uv[4]
    cdef double v = a * uv[1] + h.u * uv[3] + h.v * uv[5]
    cdef double rho2
    cdef double t[3]
    cdef int c
    if depth == 0:
        rho2 = _primary_rho2(s, h.tri, at, u, v)
    else:
        rho2 = _cone_rho2(s, h.tri, at.width + (travelled + h.t) * at.spread, d, ng)
    _sample(s.texels, &s.levels[3 * s.tex[2 * h.tri]], s.tex[2 * h.tri + 1], u, v, rho2, t)
    for c in range(3):
        m[c] = t[c] / 255.0
        m[3 + c] = m[c]


cdef void _packet_shadows(const Scene* s, const double* origins, const double* d,
                          const Hit* hits, int n, double* lit) noexcept nogil:
    """What of each light reaches each hit of a packet (``hits[j]`` of origins[j] + t d;
    none: tri -1), as ``_phong`` finds it, into ``lit[j * _LIGHTS + i]`` (lights behind the
    surface left out): the shadow rays towards a light go down the BVH together."""
    cdef double p[3]
    cdef double v[3]
    cdef double ng[3 * _PACKET]
    cdef double q[3 * _PACKET]
    cdef double at[3 * _PACKET]
    cdef int who[_PACKET]
    cdef bint blocked[_PACKET]
    cdef const double* l
    cdef int i, j, m, c
    for j in range(n):
        if hits[j].tri >= 0:
            _facing(s, &origins[3 * j], d, &hits[j], p, v, &ng[3 * j])
            for c in range(3):
                q[3 * j + c] = p[c] + s.eps * ng[3 * j + c]
    for i in range(s.nlights):
        l = &s.lights[6 * i]
        m = 0
        for j in range(n):
            if hits[j].tri >= 0 and _dot(&ng[3 * j], l) > 0.0:
                for c in range(3):
                    at[3 * m + c] = q[3 * j + c]
                who[m] = j
                m += 1
        if m == 1:
            blocked[0] = _opaque_hit(s, at, l, hits[who[0]].tri)
        elif m > 1:
            _opaque_packet(s, at, m, l, blocked)
        for j in range(m):
            lit[who[j] * _LIGHTS + i] = 0.0 if blocked[j] else _past_glass(s, &at[3 * j], l)


cdef void _phong(const Scene* s, const double* m, const double* p, const double* n,
                 const double* ng, const double* v, int tri, const double* lit,
                 double* out) noexcept nogil:
    """The course's Phong equation at ``p`` on triangle ``tri`` (shading normal n,
    geometric ng, both facing the viewer ``v``), each light weighted by what of it gets
    through (``lit[i]`` for light i, if given: ``_packet_shadows``); clamped to 0-255."""
    cdef double q[3]
    cdef double r[3]
    cdef const double* l
    cdef double ndl, rv, t, spec, seen
    cdef int i, c
    for c in range(3):
        out[c] = s.ambient[c] * m[c]
        q[c] = p[c] + s.eps * ng[c]
    for i in range(s.nlights):
        l = &s.lights[6 * i]
        if _dot(ng, l) <= 0.0:
            continue  # the light is behind the surface: it shades itself
        seen = _light_through(s, q, l, tri) if lit == NULL else lit[i]
        if seen == 0.0:
            continue
        ndl = _dot(n, l)
        for c in range(3):
            r[c] = 2.0 * ndl * n[c] - l[c]
        rv = _dot(r, v)
        t = rv if rv > 0.0 else 0.0
        spec = t * t * t * t if m[12] == 4.0 else pow(t, m[12])
        if ndl < 0.0:
            ndl = 0.0
        for c in range(3):
            out[c] += seen * (l[3 + c] * m[3 + c] * ndl + l[3 + c] * m[6 + c] * spec)
    for c in range(3):
        out[c] = 0.0 if not out[c] > 0.0 else (255.0 if out[c] > 255.0 else out[c])


cdef bint _radiance(const Scene* s, const double* o, const double* d, double tmin, int depth,
                    const Sample* at, double travelled, double* out,
                    double* t_hit) noexcept nogil:
    """The colour seen along o + t d (the background if nothing is hit: then False); the
    hit's t in ``t_hit``. ``at``: the sample the ray serves, ``travelled`` the distance its
    path has come."""
    cdef Hit h
    if not _nearest(s, o, d, tmin, &h):
        out[0], out[1], out[2] = s.background[0], s.background[1], s.background[2]
        return False
    t_hit[0] = h.t
    _shade(s, o, d, &h, depth, at, travelled, NULL, out)
    return True


cdef bint _facing(const Scene* s, const double* o, const double* d, const Hit* h, double* p,
                  double* v, double* ng) noexcept nogil:
    """Where o + t d hits ``h`` (``p``), the unit direction back along the ray (``v``) and the
    geometric normal turned to face it (``ng``); whether it faced the ray already."""
    cdef int c
    cdef bint entering
    for c in range(3):
        p[c] = o[c] + h.t * d[c]
        v[c] = -d[c]
    _unit(v)
    _geometric_normal(s, h.tri, ng)
    entering = _dot(ng, v) >= 0.0
    if not entering:  # a back face
        for c in range(3):
            ng[c] = -ng[c]
    return entering


cdef void _shade(const Scene* s, const double* o, const double* d, const Hit* h, int depth,
                 const Sample* at, double travelled, const double* lit,
                 double* out) noexcept nogil:
    """The colour seen along o + t d where it hits ``h`` (``lit``: what of each light
    reaches the hit, if known: ``_phong``)."""
    cdef double p[3]
    cdef double n[3]
    cdef double ng[3]
    cdef double v[3]
    cdef double rd[3]
    cdef double q[3]
    cdef double sub[3]
    cdef double own[_MAT]
    cdef double ignored, w_local, w_mirror, w_glass, cosi, eta, k2, a, b, c0, far
    cdef const double* m
    cdef const double* vn
    cdef int c
    cdef bint entering
    m = &s.mats[_MAT * s.mat[h.tri]]
    vn = &s.normals[9 * h.tri]
    a, b, c0 = 1.0 - h.u - h.v, h.u, h.v
    entering = _facing(s, o, d, h, p, v, ng)
    for c in range(3):
        n[c] = a * vn[c] + b * vn[3 + c] + c0 * vn[6 + c]
    if not _unit(n):
        n[0], n[1], n[2] = ng[0], ng[1], ng[2]
    elif not entering:  # a back face: the shading normal turned to face the ray too
        for c in range(3):
            n[c] = -n[c]
    if s.tex[2 * h.tri] >= 0:
        for c in range(_MAT):
            own[c] = m[c]
        _texel(s, h, at, depth, travelled, d, ng, own)
        m = own
    _phong(s, m, p, n, ng, v, h.tri, lit, out)
    w_mirror, w_glass = m[9], m[10]
    if w_mirror + w_glass == 0.0:
        return
    w_local = 1.0 - w_mirror - w_glass
    for c in range(3):
        out[c] *= w_local
    if depth >= s.max_depth:
        return  # the mirror and refracted rays would go deeper: they see black
    cosi = _dot(n, v)
    far = travelled + h.t * sqrt(_dot(d, d))
    if w_glass > 0.0:
        eta = 1.0 / m[11] if entering else m[11]
        k2 = 1.0 - eta * eta * (1.0 - cosi * cosi)
        if k2 < 0.0:
            w_mirror += w_glass  # total internal reflection
        else:
            for c in range(3):
                rd[c] = -eta * v[c] + (eta * cosi - sqrt(k2)) * n[c]
                q[c] = p[c] - s.eps * ng[c]
            _unit(rd)
            _radiance(s, q, rd, 0.0, depth + 1, at, far, sub, &ignored)
            for c in range(3):
                out[c] += w_glass * sub[c]
    if w_mirror > 0.0:
        for c in range(3):
            rd[c] = 2.0 * cosi * n[c] - v[c]
            q[c] = p[c] + s.eps * ng[c]
        _radiance(s, q, rd, 0.0, depth + 1, at, far, sub, &ignored)
        for c in range(3):
            out[c] += w_mirror * sub[c]


cdef void _row(const Scene* s, int row, uint8_t[:, :, ::1] color, double[:, ::1] zbuf,
               int aa, int perspective, double focal, double z_start) noexcept nogil:
    cdef int height = color.shape[0], width = color.shape[1], col, i, j, n, c
    cdef double origins[3 * _PACKET]
    cdef double d[3]
    cdef double rgb[3]
    cdef double acc[3]
    cdef double z, best
    cdef Sample at
    cdef Hit hits[_PACKET]
    cdef double lit[_PACKET * _LIGHTS]
    cdef bint packed
    # A sub-pixel's footprint: 1 / aa pixels wide, orthographic; a cone from the eye that
    # grows by a pixel per focal length of distance, in perspective (secondary rays).
    at.width = 0.0 if perspective else 1.0 / aa
    at.spread = 1.0 / (focal * aa) if perspective else 0.0
    d[0], d[1], d[2] = 0.0, 0.0, -1.0
    for col in range(width):
        acc[0] = acc[1] = acc[2] = 0.0
        best = -INFINITY
        i = 0
        while i < aa * aa:  # the samples, _PACKET at a time (one at a time in perspective)
            n = 1 if perspective else min(aa * aa - i, _PACKET)
            for j in range(n):
                origins[3 * j] = col + ((i + j) % aa + 0.5) / aa - 0.5
                origins[3 * j + 1] = (height - 1 - row) + (aa - (i + j) // aa - 0.5) / aa - 0.5
                origins[3 * j + 2] = z_start
            if perspective:
                _perspective_sample(s, origins[0], origins[1], width, height, focal, &at, rgb,
                                    &best)
                for c in range(3):
                    acc[c] += rgb[c]
            else:
                _nearest_packet(s, origins, n, d, 0.0, hits)
                packed = n > 1 and s.nlights <= _LIGHTS
                if packed:
                    _packet_shadows(s, origins, d, hits, n, lit)
                for j in range(n):
                    at.x, at.y = origins[3 * j], origins[3 * j + 1]
                    if hits[j].tri >= 0:
                        _shade(s, &origins[3 * j], d, &hits[j], 0, &at, 0.0,
                               &lit[j * _LIGHTS] if packed else NULL, rgb)
                        z = z_start - hits[j].t
                        best = z if z > best else best
                    else:
                        rgb[0], rgb[1], rgb[2] = s.background[0], s.background[1], s.background[2]
                    for c in range(3):
                        acc[c] += rgb[c]
            i += n
        for c in range(3):
            color[row, col, c] = <uint8_t>(acc[c] / (aa * aa))
        zbuf[row, col] = best


cdef inline void _perspective_sample(const Scene* s, double x, double y, int width, int height,
                                     double focal, Sample* at, double* rgb,
                                     double* best) noexcept nogil:
    """The sample at screen (x, y) seen from the eye; the nearest 1 / depth into ``best``."""
    cdef double o[3]
    cdef double d[3]
    cdef double t, z
    at.x, at.y = x, y
    o[0] = o[1] = o[2] = 0.0
    d[0], d[1], d[2] = (x - width / 2.0) / focal, (y - height / 2.0) / focal, -1.0
    if _radiance(s, o, d, 1.0, 0, at, 0.0, rgb, &t):
        z = 1.0 / t
        best[0] = z if z > best[0] else best[0]


def _pairs(const double[:, ::1] bounds, const int32_t[:, ::1] links):
    """The BVH's boxes with each two children's (rows 2i + 1 and 2i + 2) interleaved: min x
    of the left, of the right, min y of the left, …: what ``_two_boxes`` reads."""
    if bounds.shape[0] % 2 != 1 or bounds.shape[1] != 6 or links.shape[0] != bounds.shape[0]:
        raise ValueError("bounds must be (N, 6) and links (N, 2), N odd (bvh.pyx)")
    pairs = np.array(bounds, dtype=np.float64)
    pairs[1:] = pairs[1:].reshape(-1, 2, 6).transpose(0, 2, 1).reshape(-1, 6)
    return pairs


def _up_links(const int32_t[:, ::1] links, Py_ssize_t triangles):
    """Each node's parent and each triangle's leaf, from ``links`` (``bvh.pyx``), checked:
    the children of inner node i are i + 1 and i + 2 for some even i, each node has one
    parent, and the leaves list each triangle once."""
    cdef Py_ssize_t n = links.shape[0], node, k, first, count
    parent_array = np.full(n, -2, dtype=np.int32)
    leaf_array = np.full(triangles, -1, dtype=np.int32)
    cdef int32_t[::1] parent = parent_array, leaf = leaf_array
    if links.shape[1] != 2 or n < 1:
        raise ValueError("links must be (N, 2), N >= 1")
    parent[0] = -1
    for node in range(n):
        first, count = links[node, 0], links[node, 1]
        if count > 0:
            if first < 0 or first + count > triangles:
                raise ValueError(f"leaf {node} lists triangles outside tris")
            for k in range(first, first + count):
                if leaf[k] != -1:
                    raise ValueError(f"triangle {k} is in two leaves")
                leaf[k] = node
        elif first % 2 == 0 or first <= node or first + 1 >= n or parent[first] != -2 \
                or parent[first + 1] != -2:
            raise ValueError(f"node {node}'s children are not a pair of unused nodes")
        else:
            parent[first] = parent[first + 1] = node
    for k in range(triangles):
        if leaf[k] == -1:
            raise ValueError(f"triangle {k} is in no leaf")
    return parent_array, leaf_array


def trace_kernel(uint8_t[:, :, ::1] color, double[:, ::1] zbuf, const double[:, ::1] tris,
                 const double[:, ::1] normals, const int32_t[::1] mat,
                 const double[:, ::1] mats, const double[:, ::1] bounds,
                 const int32_t[:, ::1] links, const double[:, ::1] uvs,
                 const int32_t[:, ::1] tex, const uint8_t[::1] texels,
                 const int64_t[:, ::1] levels, const double[:, ::1] lights,
                 const double[::1] ambient, const double[::1] background, double eps,
                 int max_depth, int aa,
                 int perspective, double focal, double z_start, int threads):
    """Trace every pixel of ``color``/``zbuf`` (see the module docstring)."""
    cdef Scene s
    cdef int row, height = color.shape[0]
    cdef Py_ssize_t k
    cdef int32_t[::1] parent, leaf
    cdef const double[:, ::1] pairs
    if uvs.shape[0] != tris.shape[0] or uvs.shape[1] != 6 or tex.shape[0] != tris.shape[0] \
            or tex.shape[1] != 2:
        raise ValueError("uvs must be (T, 6) and tex (T, 2) for tris (T, 9)")
    _check_image(texels, levels)
    for k in range(tex.shape[0]):
        if tex[k, 0] >= 0 and not (tex[k, 1] >= 1 and tex[k, 0] + tex[k, 1] <= levels.shape[0]):
            raise ValueError(f"triangle {k}'s texture is not in levels")
    if tris.shape[0] == 0:
        for row in range(3):
            color[:, :, row] = <uint8_t>background[row]
        zbuf[:, :] = -INFINITY
        return
    s.tris, s.normals, s.mat, s.mats = &tris[0, 0], &normals[0, 0], &mat[0], &mats[0, 0]
    pairs = _pairs(bounds, links)
    s.bounds, s.pairs, s.links = &bounds[0, 0], &pairs[0, 0], &links[0, 0]
    parent, leaf = _up_links(links, tris.shape[0])
    s.parent, s.leaf = &parent[0], &leaf[0]
    s.lights = &lights[0, 0] if lights.shape[0] > 0 else NULL
    s.nlights = lights.shape[0]
    s.ambient[0], s.ambient[1], s.ambient[2] = ambient[0], ambient[1], ambient[2]
    for row in range(3):
        s.background[row] = background[row]
    s.eps, s.max_depth = eps, max_depth
    s.uvs, s.tex, s.texels, s.levels = &uvs[0, 0], &tex[0, 0], &texels[0], &levels[0, 0]
    s.perspective, s.focal, s.aa = perspective, focal, aa
    s.width, s.height = color.shape[1], color.shape[0]
    s.glass = False
    for row in range(mats.shape[0]):
        if mats[row, 10] != 0.0:
            s.glass = True
    for row in prange(height, nogil=True, schedule="dynamic", chunksize=1,
                      num_threads=threads):
        _row(&s, row, color, zbuf, aa, perspective, focal, z_start)


def _check_packets(const double[:, ::1] directions, int packet):
    """Each run of ``packet`` rays (the last may be shorter) goes one way."""
    if not 1 <= packet <= _PACKET:
        raise ValueError(f"packet must be 1 to {_PACKET}, got {packet}")
    if packet == 1:
        return
    along = np.asarray(directions)
    first = np.repeat(along[::packet], packet, axis=0)[:len(along)]
    apart = np.flatnonzero((along != first).any(axis=1))
    if len(apart):
        raise ValueError(f"the rays of the packet at {apart[0] // packet * packet} go "
                         "different ways")


def nearest_kernel(const double[:, ::1] tris, const double[:, ::1] bounds,
                   const int32_t[:, ::1] links, const double[:, ::1] origins,
                   const double[:, ::1] directions, double tmin, double[::1] t_out,
                   int32_t[::1] tri_out, int packet=1):
    """The nearest hit of each ray ``origins[i] + t directions[i]``, t > tmin: its t (inf for
    none) and triangle (-1 for none, else an index into ``tris``, in the BVH's order; of
    hits at the same t, the lowest). ``packet`` > 1: the rays in runs of that many (the last
    may be shorter), each run along one direction, traced together as the orthographic
    tracer traces a pixel's samples (the same hits)."""
    cdef Scene s
    cdef Hit hits[_PACKET]
    cdef Py_ssize_t i, j, m, n = origins.shape[0]
    cdef const double[:, ::1] pairs
    if origins.shape[1] != 3 or directions.shape[0] != n or directions.shape[1] != 3 \
            or t_out.shape[0] != n or tri_out.shape[0] != n:
        raise ValueError("origins and directions must be (R, 3), t_out and tri_out (R,)")
    _check_packets(directions, packet)
    if tris.shape[0] == 0:
        t_out[:] = INFINITY
        tri_out[:] = -1
        return
    pairs = _pairs(bounds, links)
    s.tris, s.bounds, s.pairs, s.links = &tris[0, 0], &bounds[0, 0], &pairs[0, 0], &links[0, 0]
    i = 0
    with nogil:
        while i < n:
            m = min(packet, n - i)
            if m == 1:
                _nearest(&s, &origins[i, 0], &directions[i, 0], tmin, &hits[0])
            else:
                _nearest_packet(&s, &origins[i, 0], m, &directions[i, 0], tmin, hits)
            for j in range(m):
                t_out[i + j], tri_out[i + j] = hits[j].t, hits[j].tri
            i += m


def blocked_kernel(const double[:, ::1] tris, const double[:, ::1] bounds,
                   const int32_t[:, ::1] links, const double[:, ::1] origins,
                   const double[:, ::1] directions, const int32_t[::1] starts,
                   uint8_t[::1] out, int packet=1):
    """Whether each ray ``origins[i] + t directions[i]``, t > 0, meets any triangle, as a
    shadow ray asks: 1 or 0 into ``out``. ``starts[i]``: the triangle (in the BVH's order)
    the ray leaves, where its search begins (``_opaque_hit``). ``packet`` > 1: the rays in
    runs of that many, each along one direction, traced together as the orthographic
    tracer traces a pixel's shadow rays (the same answers)."""
    cdef Scene s
    cdef bint blocked[_PACKET]
    cdef Py_ssize_t i, j, m, n = origins.shape[0]
    cdef const double[:, ::1] pairs
    cdef int32_t[::1] parent, leaf
    if origins.shape[1] != 3 or directions.shape[0] != n or directions.shape[1] != 3 \
            or starts.shape[0] != n or out.shape[0] != n:
        raise ValueError("origins and directions must be (R, 3), starts and out (R,)")
    _check_packets(directions, packet)
    for i in range(n):
        if not 0 <= starts[i] < tris.shape[0]:
            raise ValueError(f"ray {i} starts on no triangle")
    if n == 0:
        return
    pairs = _pairs(bounds, links)
    parent, leaf = _up_links(links, tris.shape[0])
    s.tris, s.bounds, s.pairs, s.links = &tris[0, 0], &bounds[0, 0], &pairs[0, 0], &links[0, 0]
    s.parent, s.leaf, s.glass = &parent[0], &leaf[0], False
    i = 0
    with nogil:
        while i < n:
            m = min(packet, n - i)
            if m == 1:
                blocked[0] = _opaque_hit(&s, &origins[i, 0], &directions[i, 0], starts[i])
            else:
                _opaque_packet(&s, &origins[i, 0], m, &directions[i, 0], blocked)
            for j in range(m):
                out[i + j] = blocked[j]
            i += m
