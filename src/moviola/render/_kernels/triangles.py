"""Triangles (the notes' scanline conversion, sampled at pixel centres, half-open):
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

import numpy as np

from moviola.render._kernels.jit import (
    _MAX_COORD,
    _SCALE_FROM,
    _byte,
    _clampf,
    _jit,
    _jit_inline,
    _kernel,
)
from moviola.render._kernels.meshes import _cross, _face, _gather

# --- Triangles -----------------------------------------------------------------------------
# One fill per kind of pixel, for one triangle ``tri (3, 3)``: ``_fill_flat`` (one colour),
# ``_fill_gouraud`` (colours interpolated) and ``_fill_phong`` (normals interpolated and lit per
# pixel). The kernels at the end loop over a mesh's faces and call them.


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
def _phong(nx: float, ny: float, nz: float, ambient: np.ndarray, lights: np.ndarray,
           material: np.ndarray) -> tuple[float, float, float]:
    """The lighting equation of ``lighting.shade`` for one normal, operation for operation.

    ``lights (L, 6)``: per light the unit direction towards it, then its colour."""
    length = math.sqrt(nx * nx + ny * ny + nz * nz)
    if length > 0.0:
        nx, ny, nz = nx / length, ny / length, nz / length
    else:
        nx, ny, nz = 0.0, 0.0, 1.0
    r = ambient[0] * material[0, 0]
    g = ambient[1] * material[0, 1]
    b = ambient[2] * material[0, 2]
    for k in range(lights.shape[0]):
        lx, ly, lz = lights[k, 0], lights[k, 1], lights[k, 2]
        ndl = nx * lx + ny * ly + nz * lz
        rv = 2.0 * ndl * nz - lz  # R.V with R = 2(N.L)N - L and V = (0, 0, 1)
        diffuse = ndl if ndl > 0.0 else 0.0
        t = rv if rv > 0.0 else 0.0
        t2 = t * t
        spec = t2 * t2
        r = r + lights[k, 3] * material[1, 0] * diffuse
        r = r + lights[k, 3] * material[2, 0] * spec
        g = g + lights[k, 4] * material[1, 1] * diffuse
        g = g + lights[k, 4] * material[2, 1] * spec
        b = b + lights[k, 5] * material[1, 2] * diffuse
        b = b + lights[k, 5] * material[2, 2] * spec
    return r, g, b


@_jit_inline
def _planes(va: np.ndarray, b: int, m: int, t: int,
            e: tuple[float, float, float, float, float]
            ) -> tuple[float, float, float, float, float, float]:
    """(d/dx, d/dy) of each of the three values per vertex ``va (3, 3)`` (rows: vertices)."""
    d0dx, d0dy = _gradient(va[b, 0], va[m, 0], va[t, 0], e)
    d1dx, d1dy = _gradient(va[b, 1], va[m, 1], va[t, 1], e)
    d2dx, d2dy = _gradient(va[b, 2], va[m, 2], va[t, 2], e)
    return d0dx, d0dy, d1dx, d1dy, d2dx, d2dy


@_jit_inline
def _fill_interpolated(color: np.ndarray, zbuf: np.ndarray, tri: np.ndarray, va: np.ndarray,
                       lit: bool, ambient: np.ndarray, lights: np.ndarray,
                       material: np.ndarray) -> None:
    """One triangle ``tri (3, 3)`` interpolating three values per vertex ``va (3, 3)``: the
    colour (0-255) itself, or (``lit``) a normal lit per pixel by ``_phong``. Inlined, so each
    caller's constant ``lit`` leaves one branch in its pixel loop."""
    h, w = zbuf.shape
    row_lo, row_hi, b, m, t, span, e, (zb, dzdx, dzdy) = _setup(tri, h)
    if row_hi < row_lo:
        return
    xb, yb = span[0], span[1]
    d0dx, d0dy, d1dx, d1dy, d2dx, d2dy = _planes(va, b, m, t, e)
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
                c0, c1, c2 = a0 + d0dx * dx, a1 + d1dx * dx, a2 + d2dx * dx
                if lit:
                    c0, c1, c2 = _phong(c0, c1, c2, ambient, lights, material)
                color[row, i, 0] = _byte(c0)
                color[row, i, 1] = _byte(c1)
                color[row, i, 2] = _byte(c2)


@_jit
def _fill_gouraud(color: np.ndarray, zbuf: np.ndarray, tri: np.ndarray,
                  vertex_colors: np.ndarray) -> None:
    """One triangle ``tri (3, 3)`` interpolating ``vertex_colors (3, 3)`` (0-255)."""
    # Unlit: the lighting arguments are never read; views of the right types, not copies.
    _fill_interpolated(color, zbuf, tri, vertex_colors, False, vertex_colors[0],
                       vertex_colors[:0], vertex_colors)


@_jit
def _fill_phong(color: np.ndarray, zbuf: np.ndarray, tri: np.ndarray,
                vertex_normals: np.ndarray, ambient: np.ndarray, lights: np.ndarray,
                material: np.ndarray) -> None:
    """One triangle ``tri (3, 3)``, each pixel lit from the interpolated ``vertex_normals``."""
    _fill_interpolated(color, zbuf, tri, vertex_normals, True, ambient, lights, material)


# --- The fill kernels: one per shading model, over the faces of an indexed mesh ------------
# ``screen (V, 3)`` points, ``faces (F, 3) int32``; each face is gathered, culled (kept if
# counter-clockwise seen from +z) and filled. Each returns how many faces have a non-finite
# screen coordinate (they are not drawn). Lighting arguments: ``ambient (3,)``,
# ``lights (L, 6)`` (unit direction towards the light, colour), ``material (3, 3)`` rows ka,
# kd, ks; the view vector is (0, 0, 1).


@_kernel
def flat_kernel(color: np.ndarray, zbuf: np.ndarray, screen: np.ndarray, view: np.ndarray,
                faces: np.ndarray, ambient: np.ndarray, lights: np.ndarray,
                material: np.ndarray) -> int:
    """Each front face in one colour, lit by its normal taken in ``view (V, 3)`` space (the
    same vertices as ``screen``; may be the same array)."""
    tri = np.empty((3, 3))
    tv = np.empty((3, 3))
    dropped = 0
    for f in range(faces.shape[0]):
        drawn, bad = _face(screen, faces, f, tri)
        dropped += bad
        if drawn:
            _gather(view, faces, f, tv)
            nx, ny, nz = _cross(tv)
            r, g, b = _phong(nx, ny, nz, ambient, lights, material)
            _fill_flat(color, zbuf, tri, _byte(r), _byte(g), _byte(b))
    return dropped


@_kernel
def gouraud_kernel(color: np.ndarray, zbuf: np.ndarray, screen: np.ndarray,
                   faces: np.ndarray, vertex_colors: np.ndarray) -> int:
    """Each front face interpolating ``vertex_colors (V, 3)`` (0-255)."""
    tri = np.empty((3, 3))
    vt = np.empty((3, 3))
    dropped = 0
    for f in range(faces.shape[0]):
        drawn, bad = _face(screen, faces, f, tri)
        dropped += bad
        if drawn and _gather(vertex_colors, faces, f, vt):
            _fill_gouraud(color, zbuf, tri, vt)
    return dropped


@_kernel
def phong_kernel(color: np.ndarray, zbuf: np.ndarray, screen: np.ndarray, faces: np.ndarray,
                 vertex_normals: np.ndarray, ambient: np.ndarray, lights: np.ndarray,
                 material: np.ndarray) -> int:
    """Each front face lit per pixel from the interpolated ``vertex_normals (V, 3)``."""
    tri = np.empty((3, 3))
    vt = np.empty((3, 3))
    dropped = 0
    for f in range(faces.shape[0]):
        drawn, bad = _face(screen, faces, f, tri)
        dropped += bad
        if drawn and _gather(vertex_normals, faces, f, vt):
            _fill_phong(color, zbuf, tri, vt, ambient, lights, material)
    return dropped
