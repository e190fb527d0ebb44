"""Slow, obviously-correct twins of the render kernels (and of rotation), for property tests.

Input: one primitive at a time in screen space (x = column, y up, z larger = nearer); meshes
as lists of points and faces; view-space triangles for near-plane clipping; for
:func:`naive_rotate`, one point in object space.
Knows: the course notes' algorithms written as directly as possible, in pure Python integers
and floats, sharing no code with ``moviola.render`` (its kernels, or its clipping).
Output: the pixels (and z / interpolated values) the kernels must produce, ignoring the canvas
(callers intersect with it).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

Point = Sequence[float]


def _pixel(v: float) -> int:
    """The pixel a coordinate belongs to: pixel centres are integers."""
    return math.floor(v + 0.5)


def naive_line_z(x0: float, y0: float, z0: float,
                 x1: float, y1: float, z1: float) -> list[tuple[int, int, float]]:
    """Bresenham from the notes, evaluating ``d = 2 f(midpoint)`` afresh at every step.

    f(x, y) = A x + B y + C with A = dy, B = -dx; 2 f at a midpoint is an integer. Shallow
    lines are drawn left to right, steep ones bottom to top; on a tie (d == 0) the minor
    coordinate stays. z is linear in the step along the major axis (one pixel: the larger z).
    """
    ix0, iy0, ix1, iy1 = _pixel(x0), _pixel(y0), _pixel(x1), _pixel(y1)
    steep = abs(iy1 - iy0) > abs(ix1 - ix0)
    if (not steep and ix0 > ix1) or (steep and iy0 > iy1):
        ix0, iy0, z0, ix1, iy1, z1 = ix1, iy1, z1, ix0, iy0, z0
    a, b = iy1 - iy0, -(ix1 - ix0)
    c = -(a * ix0 + b * iy0)

    def two_f(x2: int, y2: int) -> int:
        """2 f(x2 / 2, y2 / 2): midpoints in doubled coordinates, so everything is integer."""
        return a * x2 + b * y2 + 2 * c

    pixels: list[tuple[int, int]] = []
    x, y = ix0, iy0
    if not steep and a >= 0:  # octant 1 (octant 5 once swapped): steps (x+1, y) or (x+1, y+1)
        while x <= ix1:
            pixels.append((x, y))
            if two_f(2 * x + 2, 2 * y + 1) > 0:  # midpoint below the line
                y += 1
            x += 1
    elif not steep:  # octant 8 (octant 4 once swapped): steps (x+1, y) or (x+1, y-1)
        while x <= ix1:
            pixels.append((x, y))
            if two_f(2 * x + 2, 2 * y - 1) < 0:  # midpoint above the line
                y -= 1
            x += 1
    elif b <= 0:  # octant 2 (octant 6 once swapped): steps (x, y+1) or (x+1, y+1)
        while y <= iy1:
            pixels.append((x, y))
            if two_f(2 * x + 1, 2 * y + 2) < 0:  # midpoint left of the line
                x += 1
            y += 1
    else:  # octant 3 (octant 7 once swapped): steps (x, y+1) or (x-1, y+1)
        while y <= iy1:
            pixels.append((x, y))
            if two_f(2 * x - 1, 2 * y + 2) > 0:  # midpoint right of the line
                x -= 1
            y += 1
    n = len(pixels) - 1
    if n == 0:
        return [(pixels[0][0], pixels[0][1], max(z0, z1))]
    return [(px, py, z0 + (z1 - z0) * i / n) for i, (px, py) in enumerate(pixels)]


def naive_line(x0: float, y0: float, x1: float, y1: float) -> list[tuple[int, int]]:
    """The pixels of the segment, in drawing order."""
    return [(x, y) for x, y, _ in naive_line_z(x0, y0, 0.0, x1, y1, 0.0)]


def is_degenerate(tri: Sequence[Point]) -> bool:
    """The kernels' rule: (M - B) x (T - B) == 0 in float64, B, M, T stably sorted by y."""
    bot, mid, top = sorted(tri, key=lambda p: p[1])
    return (mid[0] - bot[0]) * (top[1] - bot[1]) - (top[0] - bot[0]) * (mid[1] - bot[1]) == 0.0


def edge_x(p: Point, q: Point, y: float) -> float:
    """x of edge p-q at height y, in the contract's float formula (lo/hi: endpoints by y)."""
    lo, hi = (p, q) if p[1] < q[1] else (q, p)
    return lo[0] + (y - lo[1]) * ((hi[0] - lo[0]) / (hi[1] - lo[1]))


def naive_pixels(tri: Sequence[Point]) -> list[tuple[int, int]]:
    """Pixel centres inside the triangle by the half-open rule, found row by row.

    Row y is crossed by the edges with y_lo <= y < y_hi (exactly two of them); the pixel
    centres x with ceil(x_left) <= x < ceil(x_right) are inside.
    """
    if is_degenerate(tri):
        return []
    ys = [p[1] for p in tri]
    out = []
    for y in range(math.ceil(min(ys)), math.ceil(max(ys))):
        crossings = [edge_x(tri[i], tri[(i + 1) % 3], y) for i in range(3)
                     if min(tri[i][1], tri[(i + 1) % 3][1]) <= y < max(tri[i][1],
                                                                        tri[(i + 1) % 3][1])]
        assert len(crossings) == 2, (tri, y, crossings)
        left, right = min(crossings), max(crossings)
        out.extend((x, y) for x in range(math.ceil(left), math.ceil(right)))
    return out


def barycentric(tri: Sequence[Point], x: float, y: float) -> tuple[float, float, float]:
    """Weights (l0, l1, l2) of the vertices at (x, y): l0 p0 + l1 p1 + l2 p2 = (x, y)."""
    (x0, y0), (x1, y1), (x2, y2) = (p[:2] for p in tri)
    det = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    l1 = ((x - x0) * (y2 - y0) - (x2 - x0) * (y - y0)) / det
    l2 = ((x1 - x0) * (y - y0) - (x - x0) * (y1 - y0)) / det
    return 1.0 - l1 - l2, l1, l2


def interpolate(tri: Sequence[Point], values: Sequence[Sequence[float]],
                x: float, y: float) -> list[float]:
    """Per-vertex ``values`` (3 rows of k numbers) interpolated linearly at (x, y)."""
    weights = barycentric(tri, x, y)
    return [sum(w * row[k] for w, row in zip(weights, values, strict=True))
            for k in range(len(values[0]))]


def naive_fill(tri: Sequence[Point]) -> dict[tuple[int, int], float]:
    """Pixel -> z for the filled triangle (z linear in screen space)."""
    return {(x, y): interpolate(tri, [[p[2]] for p in tri], x, y)[0]
            for x, y in naive_pixels(tri)}


# --- transformation matrices (notes §4.4 and §5), 4x4 nested lists on column points ---------

Matrix = list[list[float]]


def naive_matrix(kind: str, *args: float | str) -> Matrix:
    """``move x y z``, ``scale x y z`` or ``rotate axis degrees`` as a 4x4 matrix, written out
    from MDL.md's formulas (rotations: x, y and z as the course's engines turn them)."""
    m = [[1.0 if i == j else 0.0 for j in range(4)] for i in range(4)]
    if kind == "move":
        for i in range(3):
            m[i][3] = float(args[i])
    elif kind == "scale":
        for i in range(3):
            m[i][i] = float(args[i])
    else:
        axis, theta = str(args[0]), math.radians(float(args[1]))
        c, s = math.cos(theta), math.sin(theta)
        a, b = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]  # the plane turned, in order
        m[a][a], m[a][b], m[b][a], m[b][b] = c, -s, s, c
    return m


def naive_transform(m: Matrix, p: Sequence[float]) -> list[float]:
    """M · [x, y, z, 1], one row at a time; the first three coordinates."""
    column = [p[0], p[1], p[2], 1.0]
    return [sum(m[i][k] * column[k] for k in range(4)) for i in range(3)]


def naive_rotate(axis: str, degrees: float, point: Point) -> tuple[float, float, float]:
    """One point turned about ``axis`` by ``degrees``: MDL.md's three formulas, written out.

    x: (x, y cosθ − z sinθ, y sinθ + z cosθ); y: (x cosθ + z sinθ, y, −x sinθ + z cosθ);
    z: (x cosθ − y sinθ, x sinθ + y cosθ, z). Positive y turns +z towards +x.
    """
    x, y, z = (float(v) for v in point)
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    if axis.lower() == "x":
        return x, y * c - z * s, y * s + z * c
    if axis.lower() == "y":
        return x * c + z * s, y, -x * s + z * c
    return x * c - y * s, x * s + y * c, z


# --- easings: the formulas of easings.net (Robert Penner's equations), one scalar at a time ---

def _bounce_out(t: float) -> float:
    n1, d1 = 7.5625, 2.75
    if t < 1 / d1:
        return n1 * t * t
    if t < 2 / d1:
        t -= 1.5 / d1
        return n1 * t * t + 0.75
    if t < 2.5 / d1:
        t -= 2.25 / d1
        return n1 * t * t + 0.9375
    t -= 2.625 / d1
    return n1 * t * t + 0.984375


def _elastic_in_out(t: float) -> float:
    c5 = (2 * math.pi) / 4.5
    if t in (0.0, 1.0):
        return t
    if t < 0.5:
        return -(2 ** (20 * t - 10) * math.sin((20 * t - 11.125) * c5)) / 2
    return (2 ** (-20 * t + 10) * math.sin((20 * t - 11.125) * c5)) / 2 + 1


_C1 = 1.70158
_C2 = _C1 * 1.525
_C3 = _C1 + 1
_C4 = (2 * math.pi) / 3

NAIVE_EASINGS: dict[str, Callable[[float], float]] = {
    "linear": lambda t: t,
    "quad_in": lambda t: t * t,
    "quad_out": lambda t: 1 - (1 - t) * (1 - t),
    "quad_in_out": lambda t: 2 * t * t if t < 0.5 else 1 - (-2 * t + 2) ** 2 / 2,
    "cubic_in": lambda t: t * t * t,
    "cubic_out": lambda t: 1 - (1 - t) ** 3,
    "cubic_in_out": lambda t: 4 * t * t * t if t < 0.5 else 1 - (-2 * t + 2) ** 3 / 2,
    "quart_in": lambda t: t ** 4,
    "quart_out": lambda t: 1 - (1 - t) ** 4,
    "quart_in_out": lambda t: 8 * t ** 4 if t < 0.5 else 1 - (-2 * t + 2) ** 4 / 2,
    "quint_in": lambda t: t ** 5,
    "quint_out": lambda t: 1 - (1 - t) ** 5,
    "quint_in_out": lambda t: 16 * t ** 5 if t < 0.5 else 1 - (-2 * t + 2) ** 5 / 2,
    "sine_in": lambda t: 1 - math.cos((t * math.pi) / 2),
    "sine_out": lambda t: math.sin((t * math.pi) / 2),
    "sine_in_out": lambda t: -(math.cos(math.pi * t) - 1) / 2,
    "expo_in": lambda t: 0.0 if t == 0 else 2 ** (10 * t - 10),
    "expo_out": lambda t: 1.0 if t == 1 else 1 - 2 ** (-10 * t),
    "expo_in_out": lambda t: (t if t in (0.0, 1.0) else 2 ** (20 * t - 10) / 2 if t < 0.5
                              else (2 - 2 ** (-20 * t + 10)) / 2),
    "circ_in": lambda t: 1 - math.sqrt(1 - t * t),
    "circ_out": lambda t: math.sqrt(1 - (t - 1) ** 2),
    "circ_in_out": lambda t: ((1 - math.sqrt(1 - (2 * t) ** 2)) / 2 if t < 0.5
                              else (math.sqrt(1 - (-2 * t + 2) ** 2) + 1) / 2),
    "back_in": lambda t: _C3 * t ** 3 - _C1 * t * t,
    "back_out": lambda t: 1 + _C3 * (t - 1) ** 3 + _C1 * (t - 1) ** 2,
    "back_in_out": lambda t: (((2 * t) ** 2 * ((_C2 + 1) * 2 * t - _C2)) / 2 if t < 0.5
                              else ((2 * t - 2) ** 2 * ((_C2 + 1) * (t * 2 - 2) + _C2) + 2) / 2),
    "elastic_in": lambda t: (t if t in (0.0, 1.0)
                             else -(2 ** (10 * t - 10)) * math.sin((t * 10 - 10.75) * _C4)),
    "elastic_out": lambda t: (t if t in (0.0, 1.0)
                              else 2 ** (-10 * t) * math.sin((t * 10 - 0.75) * _C4) + 1),
    "elastic_in_out": _elastic_in_out,
    "bounce_in": lambda t: 1 - _bounce_out(1 - t),
    "bounce_out": _bounce_out,
    "bounce_in_out": lambda t: ((1 - _bounce_out(1 - 2 * t)) / 2 if t < 0.5
                                else (1 + _bounce_out(2 * t - 1)) / 2),
}


def naive_ease(name: str, t: float) -> float:
    """e(t) of the canonical easing ``name`` for one t in [0, 1]."""
    return float(NAIVE_EASINGS[name](t))


def is_front(tri: Sequence[Point]) -> bool:
    """The culling rule: z of (p1 - p0) x (p2 - p0) > 0 (counter-clockwise seen from +z)."""
    a0, a1 = tri[1][0] - tri[0][0], tri[1][1] - tri[0][1]
    b0, b1 = tri[2][0] - tri[0][0], tri[2][1] - tri[0][1]
    return a0 * b1 - a1 * b0 > 0


def naive_mesh(points: Sequence[Point], faces: Sequence[Sequence[int]]
               ) -> dict[tuple[int, int], list[tuple[float, int]]]:
    """Pixel -> [(z, face index), ...] of every finite front face of an indexed mesh covering it,
    in face order (the fill keeps the largest z; on a tie, the later face)."""
    out: dict[tuple[int, int], list[tuple[float, int]]] = {}
    for f, face in enumerate(faces):
        tri = [points[i] for i in face]
        if not all(math.isfinite(c) for p in tri for c in p) or not is_front(tri):
            continue
        for pixel, z in naive_fill(tri).items():
            out.setdefault(pixel, []).append((z, f))
    return out


def naive_mesh_counts(points: Sequence[Point], faces: Sequence[Sequence[int]], width: int,
                      height: int) -> tuple[int, int, int, int]:
    """(faces drawn, culled, non-finite, pixels written) of an indexed mesh whose every
    covering of a pixel passes the z-test (all z equal: ties go to the later face). A face is
    non-finite if a coordinate is, else drawn if front, else culled; each on-canvas pixel of
    a drawn face is one write (overdraw counts each time)."""
    counts = [0, 0, 0, 0]
    for face in faces:
        tri = [points[i] for i in face]
        if not all(math.isfinite(c) for p in tri for c in p):
            counts[2] += 1
        elif not is_front(tri):
            counts[1] += 1
        else:
            counts[0] += 1
            counts[3] += sum(0 <= x < width and 0 <= y < height for x, y in naive_pixels(tri))
    return counts[0], counts[1], counts[2], counts[3]


def _plane_point(p: Point, q: Point, near: float) -> tuple[float, float, float]:
    """Where the edge p -> q meets the plane d = -z = near, walking from p (z set exactly)."""
    dp, dq = -p[2], -q[2]
    t = (near - dp) / (dq - dp)
    return (p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]), -near)


def naive_clip_near(tri: Sequence[Point], near: float) -> list[list[Point]]:
    """Sutherland–Hodgman of one view-space triangle against d = -z >= near, fanned.

    The polygon walk starts at the odd vertex out (the one vertex in front, or the one
    behind), keeping each vertex in front and adding a point where an edge crosses the plane;
    the clipped polygon is then fanned from its first vertex. A NaN depth counts as behind.
    """
    inside = [-p[2] >= near for p in tri]
    if not any(inside):
        return []
    if all(inside):
        return [list(tri)]
    odd = inside.index(True) if sum(inside) == 1 else inside.index(False)
    poly = [tri[(odd + k) % 3] for k in range(3)]
    out: list[Point] = []
    for k in range(3):
        p, q = poly[k], poly[(k + 1) % 3]
        if -p[2] >= near:
            out.append(p)
        if (-p[2] >= near) != (-q[2] >= near):
            out.append(_plane_point(p, q, near))
    return [[out[0], out[i], out[i + 1]] for i in range(1, len(out) - 1)]


def naive_ray_triangle(tri: Sequence[Point], origin: Point, direction: Point,
                       tmin: float) -> float | None:
    """Moller-Trumbore, both sides, as ``raytrace/_kernels/trace.pyx`` writes it: the ray's t
    at the triangle (t > tmin), or None."""
    def sub(a: Point, b: Point) -> tuple[float, float, float]:
        return (a[0] - b[0], a[1] - b[1], a[2] - b[2])

    def cross(a: Point, b: Point) -> tuple[float, float, float]:
        return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0])

    def dot(a: Point, b: Point) -> float:
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]

    e1, e2, s = sub(tri[1], tri[0]), sub(tri[2], tri[0]), sub(origin, tri[0])
    pv = cross(direction, e2)
    det = dot(e1, pv)
    if det == 0.0:
        return None
    inv = 1.0 / det
    u = dot(s, pv) * inv
    if u < 0.0 or u > 1.0:
        return None
    q = cross(s, e1)
    v = dot(direction, q) * inv
    if v < 0.0 or u + v > 1.0:
        return None
    t = dot(e2, q) * inv
    return t if t > tmin else None


def naive_nearest(tris: Sequence[Sequence[Point]], origin: Point, direction: Point,
                  tmin: float) -> float:
    """The nearest t over every triangle, one by one (inf for none): the BVH's twin."""
    return naive_nearest_hit(tris, origin, direction, tmin)[0]


def naive_blocked(tris: Sequence[Sequence[Point]], origin: Point, direction: Point) -> bool:
    """Whether the ray meets any triangle at t > 0, trying every one: the shadow rays' twin."""
    return any(naive_ray_triangle(tri, origin, direction, 0.0) is not None for tri in tris)


def naive_nearest_hit(tris: Sequence[Sequence[Point]], origin: Point, direction: Point,
                      tmin: float) -> tuple[float, int]:
    """The nearest hit over every triangle, one by one: its t and the triangle's index, the
    lowest of those at that t ((inf, -1) for none)."""
    hits = [(t, i) for i, tri in enumerate(tris)
            if (t := naive_ray_triangle(tri, origin, direction, tmin)) is not None]
    return min(hits, default=(math.inf, -1))


# --- textures: the sampling contract of render/_kernels/texels.pxd, one sample at a time -----

Level = Sequence[Sequence[Sequence[int]]]  # rows (top first) of RGB texels


def naive_bilinear(level: Level, u: float, v: float) -> list[float]:
    """The four texels around (u, v) of one level, weighted by distance, indices wrapped
    (texel (i, j), column i and row j from the top, centred at ((i + 0.5) / w,
    1 - (j + 0.5) / h); u and v taken modulo 1)."""
    h, w = len(level), len(level[0])
    u = u - math.floor(u) if math.isfinite(u) else 0.0
    v = v - math.floor(v) if math.isfinite(v) else 0.0
    x, y = u * w - 0.5, (1.0 - v) * h - 0.5
    i, j = math.floor(x), math.floor(y)
    fx, fy = x - i, y - j
    corners = [((i, j), (1 - fx) * (1 - fy)), ((i + 1, j), fx * (1 - fy)),
               ((i, j + 1), (1 - fx) * fy), ((i + 1, j + 1), fx * fy)]
    return [sum(weight * level[b % h][a % w][c] for (a, b), weight in corners)
            for c in range(3)]


def naive_sample(levels: Sequence[Level], u: float, v: float, rho2: float) -> list[float]:
    """Trilinear: lambda = log2(rho2) / 2 picks the level (0 at or below 0, the last at or
    beyond it), blending the two levels around it."""
    if not rho2 > 1.0 or len(levels) == 1:
        return naive_bilinear(levels[0], u, v)
    lam = 0.5 * math.log2(rho2)
    if lam >= len(levels) - 1:
        return naive_bilinear(levels[-1], u, v)
    k = math.floor(lam)
    f = lam - k
    a, b = naive_bilinear(levels[k], u, v), naive_bilinear(levels[k + 1], u, v)
    return [(1 - f) * a[c] + f * b[c] for c in range(3)]


def naive_light_terms(n: Point, ambient: Point, lights: Sequence[Sequence[float]],
                      ks: Point, shine: float) -> list[float]:
    """A = ambient + sum of C max(N.L, 0) and S = sum of C ks max(R.V, 0)^shine for the unit
    normal along ``n`` ((0, 0, 1) for a zero one), V = (0, 0, 1): the Phong equation with the
    texel's colour factored out."""
    length = math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
    nx, ny, nz = (n[0] / length, n[1] / length, n[2] / length) if length > 0 else (0, 0, 1)
    out = [*ambient, 0.0, 0.0, 0.0]
    for lx, ly, lz, *color in lights:
        ndl = nx * lx + ny * ly + nz * lz
        rv = 2 * ndl * nz - lz
        spec = max(rv, 0.0) ** shine
        for c in range(3):
            out[c] += color[c] * max(ndl, 0.0)
            out[3 + c] += color[c] * ks[c] * spec
    return out


def naive_textured(tri: Sequence[Point], uvq: Sequence[Point], levels: Sequence[Level],
                   shade: Callable[[list[float]], list[float]],
                   per_vertex: Sequence[Sequence[float]]) -> dict[tuple[int, int], list[float]]:
    """Pixel -> colour (0-255 floats, before clamping) of a textured triangle: at each pixel
    centre u = (u q) / q from the linearly interpolated (u q, v q, q); its derivatives along
    x and y by the quotient rule on the planes of u q, v q and q (exact: they are linear);
    the footprint rho2 = the larger squared length of d(u w, v h) along x or along y;
    ``shade`` turns the interpolated ``per_vertex`` values into (A, S); colour = t A / 255 + S.
    """
    w, h = len(levels[0][0]), len(levels[0])
    out = {}
    for x, y in naive_pixels(tri):
        here = interpolate(tri, uvq, x, y)
        right, up = interpolate(tri, uvq, x + 1, y), interpolate(tri, uvq, x, y + 1)
        uq, vq, q = here
        u, v = uq / q, vq / q

        def derivative(other: list[float], uq: float = uq, vq: float = vq, q: float = q,
                       u: float = u, v: float = v) -> tuple[float, float]:
            duq, dvq, dq = other[0] - uq, other[1] - vq, other[2] - q
            return (duq - u * dq) / q, (dvq - v * dq) / q

        (dudx, dvdx), (dudy, dvdy) = derivative(right), derivative(up)
        rho2 = max((dudx * w) ** 2 + (dvdx * h) ** 2, (dudy * w) ** 2 + (dvdy * h) ** 2)
        texel = naive_sample(levels, u, v, rho2)
        light = shade(interpolate(tri, per_vertex, x, y))
        out[(x, y)] = [texel[c] * light[c] / 255 + light[3 + c] for c in range(3)]
    return out


def naive_changed_box(image: Sequence[Sequence[Sequence[int]]],
                      previous: Sequence[Sequence[Sequence[int]]]
                      ) -> tuple[int, int, int, int] | None:
    """(top, left, bottom, right) bounding every pixel whose colour differs, or None."""
    changed = [(y, x) for y, (row, old) in enumerate(zip(image, previous, strict=True))
               for x, (pixel, was) in enumerate(zip(row, old, strict=True))
               if list(pixel) != list(was)]
    if not changed:
        return None
    ys, xs = [y for y, _ in changed], [x for _, x in changed]
    return min(ys), min(xs), max(ys) + 1, max(xs) + 1


def naive_palette_index(pixel: Sequence[int], palette: Sequence[Sequence[int]]) -> int:
    """The GIF palette entry of one pixel as Pillow maps it: its colour with each channel's
    two low bits cleared, then the nearest entry by squared distance, the first of ties."""
    cell = [c & ~3 for c in pixel]
    distances = [sum((a - b) ** 2 for a, b in zip(cell, entry, strict=True))
                 for entry in palette]
    return distances.index(min(distances))
