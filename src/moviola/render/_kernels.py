"""The hot loops: Bresenham lines with z, and scanline fill (flat, Gouraud, Phong) with a z-buffer.

Input: a canvas's ``color: (H, W, 3) uint8`` and ``zbuf: (H, W) float64`` arrays (written in
place) and whole batches of primitives in screen space: ``edges (n, 2, 3)``, ``tris (n, 3, 3)``,
or indexed meshes ``(V, 3)`` points + ``faces (F, 3) int32`` (culled in the kernel)
(x = column, y up, z larger = nearer; pixel centres at integer coordinates).
Knows: the conventions of ``canvas.py``; nothing about shapes, cameras or the operation list.
Output: pixels written where ``z >= zbuf`` (ties go to the later draw), clipped to the canvas.
Also here, being hot loops too: per-vertex normals of a mesh and the GIF LZW encoder.

Layout: each idea once — one triangle setup (``_setup``), one span (``_span``), one fill per
kind of pixel (``_fill_flat``; ``_smooth`` makes Gouraud's and Phong's), one lighting of a
normal (``_phong``), one face gather-and-cull (``_face``); the kernels only loop over them.

Rules every kernel keeps (Numba has no bounds checks): every write is clipped to the canvas;
primitives with non-finite coordinates, or beyond +-8e307 (where a difference of two would
overflow), are skipped; loop ranges are clamped in float before any conversion to int, so
coordinates like +-1e300 cost O(canvas), never O(1e300). No fastmath: results are
deterministic and equal under NUMBA_DISABLE_JIT=1.
Slow obvious twins of every kernel live in ``tests/naive.py``.

Lines (the course's midpoint algorithm, integer decision variable ``d = 2A + B``):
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

Triangles (the notes' scanline conversion, sampled at pixel centres, half-open):
  * vertices sorted by y (stable) into B, M, T; rows j with ceil(yB) <= j <= ceil(yT) - 1;
    rows j < yM use edge B->M, the others M->T, the other span end is on B->T;
  * an edge's x at row j is ``x_lo + (j - y_lo) * ((x_hi - x_lo) / (y_hi - y_lo))`` (lo/hi:
    its endpoints by y) — the same float in every triangle sharing the edge, so triangles that
    share an edge cover each pixel exactly once; columns ceil(xl) <= i <= ceil(xr) - 1;
  * degenerate triangles — ``(M - B) x (T - B) == 0`` in float64 — draw nothing;
  * z, colours and normals are linear in screen space: ``a = a_B + da/dy (y - yB) + da/dx
    (x - xB)``, gradients per triangle, evaluated per pixel (no accumulated drift).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba
import numpy as np

F = TypeVar("F", bound=Callable[..., Any])


def _kernel(fn: F) -> F:
    """Compile an entry point (called from Python) with Numba: no Python objects, so the GIL
    is released (frames render on threads); cached on disk where Numba can write (beside this
    file, else its user cache dir). A cached kernel holds the helpers it calls, so only the
    kernels a script uses are loaded. With no writable place (a read-only install and home)
    Numba refuses ``cache=True``; the kernels then compile in every process instead of failing
    the import."""
    try:
        return cast(F, numba.njit(cache=True, nogil=True)(fn))
    except RuntimeError:  # "cannot cache function ...: no locator available"
        return cast(F, numba.njit(nogil=True)(fn))


def _jit(fn: F) -> F:
    """A helper of the kernels: compiled into the kernels that call it (no cache of its own)."""
    return cast(F, numba.njit(nogil=True)(fn))


def _jit_inline(fn: F) -> F:
    """A helper inlined into its caller by Numba itself. Measured: left to LLVM, the per-face
    ``_setup`` and ``_face`` and the per-pixel ``_phong`` stayed calls (10-50% slower)."""
    return cast(F, numba.njit(nogil=True, inline="always")(fn))


# Beyond this, segment endpoints are clipped in float first so that 2 * i * dy fits in int64.
_COORD_LIMIT = float(2**28)
# Coordinates beyond this are skipped like non-finite ones: differences of two would overflow.
_MAX_COORD = 8e307
# Triangles with an edge component this large are rescaled before their cross product.
_SCALE_FROM = 2.0**500


@_jit
def _byte(v: float) -> int:
    """Truncate a 0-255 float colour to int, clamped (NaN -> 0)."""
    if v >= 255.0:
        return 255
    if v >= 0.0:
        return int(v)
    return 0


@_jit
def _clampf(v: float, lo: float, hi: float) -> float:
    """Clamp in float (NaN -> lo) so that the later int conversion cannot overflow."""
    if v >= lo:
        return v if v <= hi else hi
    return lo


# --- Lines ---------------------------------------------------------------------------------


@_jit
def _enter(xa: float, ya: float, za: float, xb: float, yb: float, zb: float,
           lim: float) -> tuple[float, float, float]:
    """Slide endpoint a towards b to where the line enters the square |x|, |y| <= lim.

    The bound that is hit is set exactly (not as ``a + t (b - a)``, which loses everything
    when |a| ~ 1e300); the other coordinates move by the fraction of the way to b.
    """
    fx = 0.0
    if xa > lim:
        fx = (lim - xa) / (xb - xa)
    elif xa < -lim:
        fx = (-lim - xa) / (xb - xa)
    fy = 0.0
    if ya > lim:
        fy = (lim - ya) / (yb - ya)
    elif ya < -lim:
        fy = (-lim - ya) / (yb - ya)
    if fx == 0.0 and fy == 0.0:
        return xa, ya, za
    if fx >= fy:
        return (lim if xa > lim else -lim), ya + fx * (yb - ya), za + fx * (zb - za)
    return xa + fy * (xb - xa), (lim if ya > lim else -lim), za + fy * (zb - za)


@_jit
def _preclip(x0: float, y0: float, z0: float, x1: float, y1: float, z1: float,
             lim: float) -> tuple[bool, float, float, float, float, float, float]:
    """The part of the segment inside the square |x|, |y| <= lim (z follows); ok=False: none."""
    if ((x0 > lim and x1 > lim) or (x0 < -lim and x1 < -lim)
            or (y0 > lim and y1 > lim) or (y0 < -lim and y1 < -lim)):
        return False, x0, y0, z0, x1, y1, z1
    ax, ay, az = _enter(x0, y0, z0, x1, y1, z1, lim)
    bx, by, bz = _enter(x1, y1, z1, x0, y0, z0, lim)
    slack = lim * (1.0 + 1e-9)  # rounding of the entry points; beyond it the line misses
    if not (abs(ax) <= slack and abs(ay) <= slack and abs(bx) <= slack and abs(by) <= slack):
        return False, x0, y0, z0, x1, y1, z1
    return (True, _clampf(ax, -lim, lim), _clampf(ay, -lim, lim), az,
            _clampf(bx, -lim, lim), _clampf(by, -lim, lim), bz)


@_jit
def _run(color: np.ndarray, zbuf: np.ndarray, major0: int, minor0: int, z0: float,
         n: int, dminor: int, z1: float, steep: bool, r: int, g: int, b: int) -> None:
    """Midpoint steps i = 0..n along the major axis (x, or y when ``steep``), clipped exactly.

    At step i the minor offset k and the decision variable are, in closed form,
    k = floor((2 i m + n - 1) / (2 n)) (the nearest pixel, ties to the smaller offset) and
    d = 2 m (i + 1) - n (2 k + 1) — what the incremental loop would hold after i steps.
    """
    h, w = zbuf.shape
    major_size = h if steep else w
    minor_size = w if steep else h
    sign = 1 if dminor >= 0 else -1
    m = abs(dminor)
    i_lo = max(0, -major0)
    i_hi = min(n, major_size - 1 - major0)
    if i_lo > i_hi:
        return
    k = 0 if n == 0 else (2 * i_lo * m + n - 1) // (2 * n)
    d = 2 * m * (i_lo + 1) - n * (2 * k + 1)
    dz = (z1 - z0) / n if n > 0 else 0.0
    zs = z0 if n > 0 else max(z0, z1)
    for i in range(i_lo, i_hi + 1):
        minor = minor0 + sign * k
        if 0 <= minor < minor_size:
            row = h - 1 - (major0 + i if steep else minor)
            col = minor if steep else major0 + i
            z = zs + dz * i
            if z >= zbuf[row, col]:
                zbuf[row, col] = z
                color[row, col, 0] = r
                color[row, col, 1] = g
                color[row, col, 2] = b
        elif (sign > 0 and minor >= minor_size) or (sign < 0 and minor < 0):
            return  # the minor coordinate only moves further off the canvas
        if d > 0:
            k += 1
            d -= 2 * n
        d += 2 * m


@_jit
def _segment(color: np.ndarray, zbuf: np.ndarray, x0: float, y0: float, z0: float,
             x1: float, y1: float, z1: float, r: int, g: int, b: int) -> None:
    """One segment: skip non-finite input, pre-clip far-out coordinates, round, run."""
    if not (abs(x0) <= _MAX_COORD and abs(y0) <= _MAX_COORD and abs(z0) <= _MAX_COORD
            and abs(x1) <= _MAX_COORD and abs(y1) <= _MAX_COORD and abs(z1) <= _MAX_COORD):
        return  # NaN fails every comparison, so it is skipped too
    if max(abs(x0), abs(y0), abs(x1), abs(y1)) > _COORD_LIMIT:
        ok, x0, y0, z0, x1, y1, z1 = _preclip(x0, y0, z0, x1, y1, z1, _COORD_LIMIT)
        if not ok:
            return
    ix0 = int(math.floor(x0 + 0.5))
    iy0 = int(math.floor(y0 + 0.5))
    ix1 = int(math.floor(x1 + 0.5))
    iy1 = int(math.floor(y1 + 0.5))
    if abs(ix1 - ix0) >= abs(iy1 - iy0):
        if ix0 > ix1:
            ix0, iy0, z0, ix1, iy1, z1 = ix1, iy1, z1, ix0, iy0, z0
        _run(color, zbuf, ix0, iy0, z0, ix1 - ix0, iy1 - iy0, z1, False, r, g, b)
    else:
        if iy0 > iy1:
            ix0, iy0, z0, ix1, iy1, z1 = ix1, iy1, z1, ix0, iy0, z0
        _run(color, zbuf, iy0, ix0, z0, iy1 - iy0, ix1 - ix0, z1, True, r, g, b)


@_kernel
def segments_kernel(color: np.ndarray, zbuf: np.ndarray, edges: np.ndarray,
                    colors: np.ndarray) -> None:
    """Draw ``edges: (n, 2, 3) float64`` with ``colors: (n, 3) uint8``."""
    for e in range(edges.shape[0]):
        _segment(color, zbuf, edges[e, 0, 0], edges[e, 0, 1], edges[e, 0, 2],
                 edges[e, 1, 0], edges[e, 1, 1], edges[e, 1, 2],
                 colors[e, 0], colors[e, 1], colors[e, 2])


# --- Triangles -----------------------------------------------------------------------------
# One fill per kind of pixel, for one triangle ``tri (3, 3)``: ``_fill_flat`` (one colour) and
# those of ``_smooth`` (three values interpolated per vertex: colours, or normals lit per
# pixel). The batched kernels and the indexed mesh kernels only loop over them.


@_jit_inline
def _setup(tri: np.ndarray, h: int
           ) -> tuple[int, int, int, int, int, tuple[float, float, float, float, float, float,
                                                     float],
                      tuple[float, float, float, float, float], tuple[float, float, float]]:
    """Per-triangle setup: ``(row_lo, row_hi, b, m, t, span, e, (zB, dz/dx, dz/dy))``.

    b, m, t index the vertices sorted by y (a stable 3-sort, on values in registers). Rows
    row_lo..row_hi are on the canvas and inside the triangle (row_hi < row_lo: nothing to
    draw). ``span = (xB, yB, xM, yM, dx/dy of B->T, B->M, M->T)`` (a slope 0 for a horizontal
    edge, which is never used) for ``_span``; ``e = (ex1, ey1, ex2, ey2, det / sc)`` for
    ``_gradient``: e1 = M - B and e2 = T - B scaled by sc (an exact power of two, 1 unless the
    triangle is huge, so that products cannot overflow), det that of the scaled edges.
    """
    xb, yb, zb, b = tri[0, 0], tri[0, 1], tri[0, 2], 0
    xm, ym, zm, m = tri[1, 0], tri[1, 1], tri[1, 2], 1
    xt, yt, zt, t = tri[2, 0], tri[2, 1], tri[2, 2], 2
    if ym < yb:
        xb, yb, zb, b, xm, ym, zm, m = xm, ym, zm, m, xb, yb, zb, b
    if yt < ym:
        xm, ym, zm, m, xt, yt, zt, t = xt, yt, zt, t, xm, ym, zm, m
    if ym < yb:
        xb, yb, zb, b, xm, ym, zm, m = xm, ym, zm, m, xb, yb, zb, b
    span = (xb, yb, xm, ym, 0.0, 0.0, 0.0)
    e = (0.0, 0.0, 0.0, 0.0, 0.0)
    if not (abs(xb) <= _MAX_COORD and abs(yb) <= _MAX_COORD and abs(zb) <= _MAX_COORD
            and abs(xm) <= _MAX_COORD and abs(ym) <= _MAX_COORD and abs(zm) <= _MAX_COORD
            and abs(xt) <= _MAX_COORD and abs(yt) <= _MAX_COORD and abs(zt) <= _MAX_COORD):
        return 0, -1, b, m, t, span, e, (0.0, 0.0, 0.0)  # also NaN
    ex1, ey1, ex2, ey2 = xm - xb, ym - yb, xt - xb, yt - yb
    s = max(abs(ex1), abs(ey1), abs(ex2), abs(ey2))
    # Only huge triangles are rescaled (by an exact power of two, so the zero test below is
    # unchanged); products of edges below 2**500 cannot overflow.
    sc = 1.0 if s < _SCALE_FROM else math.ldexp(1.0, -math.frexp(s)[1])
    ex1 *= sc
    ey1 *= sc
    ex2 *= sc
    ey2 *= sc
    det = ex1 * ey2 - ex2 * ey1
    if det == 0.0:
        return 0, -1, b, m, t, span, e, (0.0, 0.0, 0.0)
    hf = float(h)
    row_lo = max(int(math.ceil(_clampf(yb, -1.0, hf + 1.0))), 0)
    row_hi = min(int(math.ceil(_clampf(yt, -1.0, hf + 1.0))) - 1, h - 1)
    dy_bt, dy_bm, dy_mt = yt - yb, ym - yb, yt - ym
    span = (xb, yb, xm, ym, (xt - xb) / dy_bt if dy_bt > 0.0 else 0.0,
            (xm - xb) / dy_bm if dy_bm > 0.0 else 0.0, (xt - xm) / dy_mt if dy_mt > 0.0 else 0.0)
    e = (ex1, ey1, ex2, ey2, det / sc)
    dzdx, dzdy = _gradient(zb, zm, zt, e)
    return row_lo, row_hi, b, m, t, span, e, (zb, dzdx, dzdy)


@_jit
def _gradient(a_b: float, a_m: float, a_t: float,
              e: tuple[float, float, float, float, float]) -> tuple[float, float]:
    """(d/dx, d/dy) of the attribute that is a_b, a_m, a_t at B, M, T (plane through them).

    Cramer's rule on e1 . grad = a_m - a_b, e2 . grad = a_t - a_b. A division, not a
    multiplication by 1/det, so that a constant attribute has gradient exactly 0 even for
    a sliver whose 1/det overflows.
    """
    ex1, ey1, ex2, ey2, det = e
    da1 = a_m - a_b
    da2 = a_t - a_b
    return (da1 * ey2 - da2 * ey1) / det, (da2 * ex1 - da1 * ex2) / det


@_jit_inline
def _span(y: float, span: tuple[float, float, float, float, float, float, float],
          w: int) -> tuple[int, int]:
    """On-canvas columns lo..hi of the span at row y (hi < lo: empty)."""
    xb, yb, xm, ym, s_bt, s_bm, s_mt = span
    xa = xb + (y - yb) * s_bt
    # Rows below M end on B->M, the rest on M->T.
    xe = xb + (y - yb) * s_bm if y < ym else xm + (y - ym) * s_mt
    if xa > xe:
        xa, xe = xe, xa
    if not xa <= xe:  # NaN from a huge slope
        return 0, -1
    wf = float(w)
    lo = max(int(math.ceil(_clampf(xa, -1.0, wf + 1.0))), 0)
    hi = min(int(math.ceil(_clampf(xe, -1.0, wf + 1.0))) - 1, w - 1)
    return lo, hi


@_jit
def _fill_flat(color: np.ndarray, zbuf: np.ndarray, tri: np.ndarray, r: int, g: int,
               bl: int) -> None:
    """One triangle ``tri (3, 3)`` in one colour."""
    h, w = zbuf.shape
    row_lo, row_hi, _, _, _, span, _, (zb, dzdx, dzdy) = _setup(tri, h)
    if row_hi < row_lo:
        return
    xb, yb = span[0], span[1]
    for j in range(row_lo, row_hi + 1):
        y = float(j)
        lo, hi = _span(y, span, w)
        z_row = zb + dzdy * (y - yb)
        row = h - 1 - j
        for i in range(lo, hi + 1):
            z = z_row + dzdx * (i - xb)
            if z >= zbuf[row, i]:
                zbuf[row, i] = z
                color[row, i, 0] = r
                color[row, i, 1] = g
                color[row, i, 2] = bl


@_jit_inline
def _phong(nx: float, ny: float, nz: float, ambient: np.ndarray, light_dirs: np.ndarray,
           light_colors: np.ndarray, material: np.ndarray) -> tuple[float, float, float]:
    """The lighting equation of ``lighting.shade`` for one normal, operation for operation."""
    length = math.sqrt(nx * nx + ny * ny + nz * nz)
    if length > 0.0:
        nx, ny, nz = nx / length, ny / length, nz / length
    else:
        nx, ny, nz = 0.0, 0.0, 1.0
    r = ambient[0] * material[0, 0]
    g = ambient[1] * material[0, 1]
    b = ambient[2] * material[0, 2]
    for k in range(light_dirs.shape[0]):
        lx, ly, lz = light_dirs[k, 0], light_dirs[k, 1], light_dirs[k, 2]
        ndl = nx * lx + ny * ly + nz * lz
        rv = 2.0 * ndl * nz - lz  # R.V with R = 2(N.L)N - L and V = (0, 0, 1)
        diffuse = ndl if ndl > 0.0 else 0.0
        t = rv if rv > 0.0 else 0.0
        t2 = t * t
        spec = t2 * t2
        r = r + light_colors[k, 0] * material[1, 0] * diffuse
        r = r + light_colors[k, 0] * material[2, 0] * spec
        g = g + light_colors[k, 1] * material[1, 1] * diffuse
        g = g + light_colors[k, 1] * material[2, 1] * spec
        b = b + light_colors[k, 2] * material[1, 2] * diffuse
        b = b + light_colors[k, 2] * material[2, 2] * spec
    return r, g, b


@_jit_inline
def _unlit(c0: float, c1: float, c2: float, ambient: np.ndarray, light_dirs: np.ndarray,
           light_colors: np.ndarray, material: np.ndarray) -> tuple[float, float, float]:
    """Gouraud's pixel: the interpolated colour as it is."""
    return c0, c1, c2


# --- Indexed meshes ------------------------------------------------------------------------
# One pass over ``faces (F, 3) int32`` into per-vertex arrays ``(V, 3)``: each face's corners
# are gathered into a small scratch array, culled, lit and filled, so no (F, 3, 3) arrays are
# built. A face with an index outside 0..V-1 is skipped (no out-of-bounds read). The result is
# the same, pixel for pixel, as gathering ``points[faces]`` and calling the batched kernels
# with the front-facing triangles.


@_jit
def _gather(points: np.ndarray, faces: np.ndarray, f: int, out: np.ndarray) -> bool:
    """Copy the three points of face ``f`` into ``out (3, 3)``; False for a bad index."""
    n = points.shape[0]
    for v in range(3):
        k = faces[f, v]
        if k < 0 or k >= n:
            return False
        out[v, 0] = points[k, 0]
        out[v, 1] = points[k, 1]
        out[v, 2] = points[k, 2]
    return True


@_jit
def _cross(t: np.ndarray) -> tuple[float, float, float]:
    """(p1 - p0) x (p2 - p0) of ``t (3, 3)``, in ``np.cross``'s order of operations."""
    a0, a1, a2 = t[1, 0] - t[0, 0], t[1, 1] - t[0, 1], t[1, 2] - t[0, 2]
    b0, b1, b2 = t[2, 0] - t[0, 0], t[2, 1] - t[0, 1], t[2, 2] - t[0, 2]
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@_jit_inline
def _face(screen: np.ndarray, faces: np.ndarray, f: int, tri: np.ndarray) -> tuple[bool, int]:
    """Gather face ``f`` into ``tri``: (drawn?, 1 if it has a non-finite coordinate else 0).

    Drawn: its indices are good and it is counter-clockwise seen from +z (z of
    (p1 - p0) x (p2 - p0) > 0, False for NaN).
    """
    if not _gather(screen, faces, f, tri):
        return False, 0
    for v in range(3):
        for c in range(3):
            if not math.isfinite(tri[v, c]):
                return _cross(tri)[2] > 0.0, 1
    return _cross(tri)[2] > 0.0, 0


def _smooth(shade: Callable[..., tuple[float, float, float]]
            ) -> tuple[Callable[..., None], Callable[..., int]]:
    """Fills interpolating three values per vertex, each pixel's colour ``shade`` of its three
    values (and of the lighting arguments): (one triangle, a mesh's front faces).

    ``shade`` is a constant of the compiled fills (a closure, not an argument: Numba would not
    cache the kernels), so it is inlined: no per-pixel test of the shading model.
    """

    @_jit
    def fill(color: np.ndarray, zbuf: np.ndarray, tri: np.ndarray, va: np.ndarray,
             ambient: np.ndarray, light_dirs: np.ndarray, light_colors: np.ndarray,
             material: np.ndarray) -> None:
        h, w = zbuf.shape
        row_lo, row_hi, b, m, t, span, e, (zb, dzdx, dzdy) = _setup(tri, h)
        if row_hi < row_lo:
            return
        xb, yb = span[0], span[1]
        d0dx, d0dy = _gradient(va[b, 0], va[m, 0], va[t, 0], e)
        d1dx, d1dy = _gradient(va[b, 1], va[m, 1], va[t, 1], e)
        d2dx, d2dy = _gradient(va[b, 2], va[m, 2], va[t, 2], e)
        for j in range(row_lo, row_hi + 1):
            y = float(j)
            lo, hi = _span(y, span, w)
            dy = y - yb
            z_row = zb + dzdy * dy
            a0, a1, a2 = va[b, 0] + d0dy * dy, va[b, 1] + d1dy * dy, va[b, 2] + d2dy * dy
            row = h - 1 - j
            for i in range(lo, hi + 1):
                dx = i - xb
                z = z_row + dzdx * dx
                if z >= zbuf[row, i]:
                    zbuf[row, i] = z
                    c0, c1, c2 = shade(a0 + d0dx * dx, a1 + d1dx * dx, a2 + d2dx * dx,
                                       ambient, light_dirs, light_colors, material)
                    color[row, i, 0] = _byte(c0)
                    color[row, i, 1] = _byte(c1)
                    color[row, i, 2] = _byte(c2)

    @_jit
    def fill_faces(color: np.ndarray, zbuf: np.ndarray, screen: np.ndarray, faces: np.ndarray,
                   va: np.ndarray, ambient: np.ndarray, light_dirs: np.ndarray,
                   light_colors: np.ndarray, material: np.ndarray) -> int:
        tri = np.empty((3, 3))
        vt = np.empty((3, 3))
        dropped = 0
        for f in range(faces.shape[0]):
            drawn, bad = _face(screen, faces, f, tri)
            dropped += bad
            if drawn and _gather(va, faces, f, vt):
                fill(color, zbuf, tri, vt, ambient, light_dirs, light_colors, material)
        return dropped

    return fill, fill_faces


_fill_gouraud, _gouraud_faces = _smooth(_unlit)
_fill_phong, _phong_faces = _smooth(_phong)


# --- The fill kernels: batched ``tris (n, 3, 3)``, then indexed meshes ---------------------


@_kernel
def flat_kernel(color: np.ndarray, zbuf: np.ndarray, tris: np.ndarray,
                colors: np.ndarray) -> None:
    """Fill ``tris: (n, 3, 3) float64``, one colour each (``colors: (n, 3) float64``)."""
    for f in range(tris.shape[0]):
        _fill_flat(color, zbuf, tris[f], _byte(colors[f, 0]), _byte(colors[f, 1]),
                   _byte(colors[f, 2]))


@_kernel
def gouraud_kernel(color: np.ndarray, zbuf: np.ndarray, tris: np.ndarray,
                   vertex_colors: np.ndarray) -> None:
    """Fill ``tris (n, 3, 3)`` interpolating ``vertex_colors: (n, 3, 3) float64`` (0-255)."""
    ambient, unread = np.zeros(3), np.zeros((0, 3))
    for f in range(tris.shape[0]):
        _fill_gouraud(color, zbuf, tris[f], vertex_colors[f], ambient, unread, unread, unread)


@_kernel
def phong_kernel(color: np.ndarray, zbuf: np.ndarray, tris: np.ndarray,
                 vertex_normals: np.ndarray, ambient: np.ndarray, light_dirs: np.ndarray,
                 light_colors: np.ndarray, material: np.ndarray) -> None:
    """Fill ``tris (n, 3, 3)``, lighting each pixel with the interpolated, renormalised normal.

    ``vertex_normals (n, 3, 3)``, ``ambient (3,)``, ``light_dirs (L, 3)`` unit,
    ``light_colors (L, 3)``, ``material (3, 3)`` rows ka, kd, ks; view vector (0, 0, 1).
    """
    for f in range(tris.shape[0]):
        _fill_phong(color, zbuf, tris[f], vertex_normals[f], ambient, light_dirs,
                    light_colors, material)


@_kernel
def mesh_flat_kernel(color: np.ndarray, zbuf: np.ndarray, screen: np.ndarray,
                     view: np.ndarray, faces: np.ndarray, ambient: np.ndarray,
                     light_dirs: np.ndarray, light_colors: np.ndarray,
                     material: np.ndarray) -> int:
    """Cull, light (face normal in ``view`` space) and fill each face; returns how many faces
    have a non-finite screen coordinate (they are not drawn).

    ``screen (V, 3)``, ``view (V, 3)`` the same vertices in screen and view space (may be the
    same array), ``faces (F, 3) int32``; the lighting arguments as in ``phong_kernel``.
    """
    tri = np.empty((3, 3))
    tv = np.empty((3, 3))
    dropped = 0
    for f in range(faces.shape[0]):
        drawn, bad = _face(screen, faces, f, tri)
        dropped += bad
        if drawn:
            _gather(view, faces, f, tv)
            nx, ny, nz = _cross(tv)
            r, g, b = _phong(nx, ny, nz, ambient, light_dirs, light_colors, material)
            _fill_flat(color, zbuf, tri, _byte(r), _byte(g), _byte(b))
    return dropped


@_kernel
def mesh_gouraud_kernel(color: np.ndarray, zbuf: np.ndarray, screen: np.ndarray,
                        faces: np.ndarray, vertex_colors: np.ndarray) -> int:
    """Cull and fill each face interpolating ``vertex_colors (V, 3)`` (0-255); returns the
    count of faces with a non-finite screen coordinate."""
    unread = np.zeros((0, 3))
    return _gouraud_faces(color, zbuf, screen, faces, vertex_colors, np.zeros(3), unread,
                          unread, unread)


@_kernel
def mesh_phong_kernel(color: np.ndarray, zbuf: np.ndarray, screen: np.ndarray,
                      faces: np.ndarray, vertex_normals: np.ndarray, ambient: np.ndarray,
                      light_dirs: np.ndarray, light_colors: np.ndarray,
                      material: np.ndarray) -> int:
    """Cull and fill each face, lighting every pixel from ``vertex_normals (V, 3)``; returns
    the count of faces with a non-finite screen coordinate."""
    return _phong_faces(color, zbuf, screen, faces, vertex_normals, ambient, light_dirs,
                        light_colors, material)


@_kernel
def mesh_wire_kernel(color: np.ndarray, zbuf: np.ndarray, screen: np.ndarray,
                     faces: np.ndarray, r: int, g: int, b: int) -> int:
    """Draw the edges 0-1, 1-2, 2-0 of each front face; returns the count of faces with a
    non-finite screen coordinate (their non-finite edges are skipped)."""
    tri = np.empty((3, 3))
    dropped = 0
    for f in range(faces.shape[0]):
        drawn, bad = _face(screen, faces, f, tri)
        dropped += bad
        if drawn:
            for e in range(3):
                p, q = e, (e + 1) % 3
                _segment(color, zbuf, tri[p, 0], tri[p, 1], tri[p, 2],
                         tri[q, 0], tri[q, 1], tri[q, 2], r, g, b)
    return dropped


@_kernel
def vertex_normals_kernel(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """``(V, 3)`` unit normals: each vertex's normalised sum of its faces' (p1 - p0) x (p2 - p0)
    ((0, 0, 1) for none, a zero or a non-finite sum). Sums run corner by corner, face by face
    (the order of ``np.add.at`` per corner), so the bits match the NumPy formulation."""
    nv = vertices.shape[0]
    nf = faces.shape[0]
    per_face = np.zeros((nf, 3))
    ok = np.zeros(nf, dtype=np.bool_)
    t = np.empty((3, 3))
    for f in range(nf):
        if _gather(vertices, faces, f, t):
            ok[f] = True
            per_face[f, 0], per_face[f, 1], per_face[f, 2] = _cross(t)
    sums = np.zeros((nv, 3))
    for corner in range(3):
        for f in range(nf):
            if ok[f]:
                k = faces[f, corner]
                sums[k, 0] += per_face[f, 0]
                sums[k, 1] += per_face[f, 1]
                sums[k, 2] += per_face[f, 2]
    out = np.zeros((nv, 3))
    for k in range(nv):
        x, y, z = sums[k, 0], sums[k, 1], sums[k, 2]
        length = math.sqrt(x * x + y * y + z * z)
        if length > 0.0:
            out[k, 0], out[k, 1], out[k, 2] = x / length, y / length, z / length
        else:
            out[k, 2] = 1.0
    return out


# --- GIF LZW ---------------------------------------------------------------------------------
# Here because it is a per-frame hot loop of the animation pipeline: Pillow's GIF encoder holds
# the GIL while it compresses, which serialised the worker threads.

_LZW_HASH = 8192  # open-addressing table; at most 4096 - 258 entries between clear codes


@_jit_inline
def _emit(out: np.ndarray, pos: int, acc: int, nacc: int, code: int, bits: int
          ) -> tuple[int, int, int]:
    """Append ``code`` (``bits`` wide) to the pending bits; write the whole bytes."""
    acc |= code << nacc
    nacc += bits
    while nacc >= 8:
        out[pos] = acc & 255
        pos += 1
        acc >>= 8
        nacc -= 8
    return pos, acc, nacc


@_kernel
def gif_lzw_kernel(pixels: np.ndarray) -> np.ndarray:
    """GIF image data (code size 8) of ``pixels`` (n,) uint8: the LZW codes in sub-blocks of
    at most 255 bytes, each after its length byte, and the empty block that ends them.

    The same code sequence as giflib's encoder: a clear code first; after each code is
    written, the code width grows when the next free code no longer fits; a clear code when
    the table reaches 4095 entries; the end code last; bits packed least significant first.
    The table is int32 keys and int16 codes (48 kB, in L1/L2 cache): 20% faster than int64.
    """
    n = pixels.shape[0]
    out = np.empty(2 * n + 16, dtype=np.uint8)
    keys = np.full(_LZW_HASH, -1, dtype=np.int32)  # prefix code << 8 | pixel, or -1
    codes = np.zeros(_LZW_HASH, dtype=np.int16)
    clear, end = 256, 257
    bits, limit, running = 9, 512, 258
    pos, acc, nacc = _emit(out, 0, 0, 0, clear, bits)
    cur = np.int32(-1) if n == 0 else np.int32(pixels[0])
    for k in range(1, n):
        p = np.int32(pixels[k])
        key = (cur << 8) | p
        h = ((key >> 12) ^ key) & (_LZW_HASH - 1)
        found = keys[h]
        while found != -1 and found != key:
            h = (h + 1) & (_LZW_HASH - 1)
            found = keys[h]
        if found == key:
            cur = np.int32(codes[h])
            continue
        pos, acc, nacc = _emit(out, pos, acc, nacc, int(cur), bits)
        if running >= limit and bits < 12:
            bits += 1
            limit = 1 << bits
        cur = p
        if running >= 4095:
            pos, acc, nacc = _emit(out, pos, acc, nacc, clear, bits)
            bits, limit, running = 9, 512, 258
            keys[:] = -1
        else:
            keys[h] = key
            codes[h] = running
            running += 1
    if cur >= 0:
        pos, acc, nacc = _emit(out, pos, acc, nacc, int(cur), bits)
        if running >= limit and bits < 12:
            bits += 1
    pos, acc, nacc = _emit(out, pos, acc, nacc, end, bits)
    if nacc > 0:
        out[pos] = acc & 255
        pos += 1
    return _sub_blocks(out[:pos])


@_jit
def _sub_blocks(data: np.ndarray) -> np.ndarray:
    """``data`` as GIF sub-blocks: runs of at most 255 bytes after their length, then a 0."""
    n = data.shape[0]
    out = np.empty(n + (n + 254) // 255 + 1, dtype=np.uint8)
    pos = 0
    for start in range(0, n, 255):
        size = min(255, n - start)
        out[pos] = size
        out[pos + 1:pos + 1 + size] = data[start:start + size]
        pos += 1 + size
    out[pos] = 0
    return out
