"""Slow, obviously-correct twins of the render kernels, for property tests.

Input: one primitive at a time in screen space (x = column, y up, z larger = nearer); meshes
as lists of points and faces; view-space triangles for near-plane clipping.
Knows: the course notes' algorithms written as directly as possible, in pure Python integers
and floats, sharing no code with ``moviola.render`` (its kernels, or its clipping).
Output: the pixels (and z / interpolated values) the kernels must produce, ignoring the canvas
(callers intersect with it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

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
