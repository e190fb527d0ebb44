"""Lines (the course's midpoint algorithm, integer decision variable ``d = 2A + B``):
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
"""

from __future__ import annotations

import math

import numpy as np

from moviola.render._kernels.jit import _COORD_LIMIT, _MAX_COORD, _clampf, _jit, _kernel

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

