"""Parametric curves as line segments: circle, Hermite, cubic and quadratic Bézier.

Input: the numbers of a curve op (2-D points for the splines, z = 0; a 3-D centre for the circle)
and ``steps``, the number of segments.
Knows: the course notes' parametric forms — the Hermite inverse matrix and the Bézier basis.
Output: ``edges: (steps, 2, 3) float64`` in object space; segment i runs from ``edges[i, 0]`` to
``edges[i, 1]``, consecutive segments share endpoints exactly, and the first and last points are
exactly the curve's given endpoints (for the circle, the last point is exactly the first).

World space is x right, y up, z toward the viewer (see ``transforms``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

# The notes' inverse of [[0,0,0,1],[1,1,1,1],[0,0,1,0],[3,2,1,0]]: maps (P0, P1, R0, R1) to the
# coefficients (a, b, c, d) of f(t) = a t³ + b t² + c t + d.
HERMITE_INVERSE = np.array(
    [[2, -2, 1, 1], [-3, 3, -2, -1], [0, 0, 1, 0], [1, 0, 0, 0]], dtype=np.float64
)
HERMITE_INVERSE.flags.writeable = False


def _point3(p: Sequence[float]) -> np.ndarray:
    """A 2-D or 3-D point as ``(3,) float64`` (z = 0 when not given)."""
    arr = np.asarray(p, dtype=np.float64).ravel()
    if arr.shape == (2,):
        arr = np.append(arr, 0.0)
    if arr.shape != (3,):
        raise ValueError(f"a point needs 2 or 3 coordinates, got {arr.shape[0]}")
    return arr


def _check_steps(steps: int) -> None:
    if int(steps) != steps or steps < 1:
        raise ValueError(f"steps must be a positive integer, got {steps!r}")


def _edges_from_points(pts: np.ndarray) -> np.ndarray:
    """``pts: (steps + 1, 3)`` polyline → ``edges: (steps, 2, 3)``."""
    return np.stack([pts[:-1], pts[1:]], axis=1)


def _power_curve(coeffs: np.ndarray, steps: int) -> np.ndarray:
    """Points of the cubic with ``coeffs: (4, 3)`` rows (a, b, c, d) at t = i / steps."""
    t = np.arange(steps + 1, dtype=np.float64) / steps
    basis = np.stack([t**3, t**2, t, np.ones_like(t)], axis=1)  # (steps + 1, 4)
    pts: np.ndarray = basis @ coeffs
    return pts


def circle(center: Sequence[float], radius: float, steps: int) -> np.ndarray:
    """Closed circle in the plane z = center z: ``edges: (steps, 2, 3)``, counter-clockwise."""
    _check_steps(steps)
    c = _point3(center)
    theta = 2.0 * math.pi * np.arange(steps + 1, dtype=np.float64) / steps
    pts = np.empty((steps + 1, 3), dtype=np.float64)
    pts[:, 0] = c[0] + radius * np.cos(theta)
    pts[:, 1] = c[1] + radius * np.sin(theta)
    pts[:, 2] = c[2]
    pts[-1] = pts[0]  # closed exactly, not to within cos(2π) rounding
    return _edges_from_points(pts)


def _coefficients(matrix: np.ndarray, *given: Sequence[float]) -> np.ndarray:
    """Coefficients ``(4, 3)``: rows a, b, c, d of a t³ + b t² + c t + d, per axis (columns),
    of the cubic that ``matrix: (4, 4)`` makes from the four ``given`` points (or rates)."""
    coeffs: np.ndarray = matrix @ np.stack([_point3(p) for p in given])
    return coeffs


def hermite_coefficients(
    p0: Sequence[float], p1: Sequence[float], r0: Sequence[float], r1: Sequence[float]
) -> np.ndarray:
    """Coefficients ``(4, 3)`` of the Hermite curve (rows a, b, c, d; see ``_coefficients``)."""
    return _coefficients(HERMITE_INVERSE, p0, p1, r0, r1)


def hermite(
    p0: Sequence[float], p1: Sequence[float], r0: Sequence[float], r1: Sequence[float],
    steps: int,
) -> np.ndarray:
    """Hermite curve from p0 to p1 with rates r0, r1 there: ``edges: (steps, 2, 3)``."""
    _check_steps(steps)
    pts = _power_curve(hermite_coefficients(p0, p1, r0, r1), steps)
    pts[0], pts[-1] = _point3(p0), _point3(p1)  # exact ends; a+b+c+d may round
    return _edges_from_points(pts)


def bezier(
    p0: Sequence[float], p1: Sequence[float], p2: Sequence[float], p3: Sequence[float],
    steps: int,
) -> np.ndarray:
    """Cubic Bézier with ends p0, p3 and control points p1, p2: ``edges: (steps, 2, 3)``.

    Evaluated in Bernstein form (a convex combination, so a curve whose points lie on a line
    stays on it, and no point leaves the control points' hull).
    """
    _check_steps(steps)
    t = (np.arange(steps + 1, dtype=np.float64) / steps)[:, None]
    s = 1.0 - t
    ctrl = [_point3(p) for p in (p0, p1, p2, p3)]
    pts = s**3 * ctrl[0] + 3 * t * s**2 * ctrl[1] + 3 * t**2 * s * ctrl[2] + t**3 * ctrl[3]
    pts[0], pts[-1] = ctrl[0], ctrl[3]
    return _edges_from_points(pts)


def qbezier(
    p0: Sequence[float], p1: Sequence[float], p2: Sequence[float], steps: int
) -> np.ndarray:
    """Quadratic Bézier with ends p0, p2 and control point p1: ``edges: (steps, 2, 3)``."""
    _check_steps(steps)
    t = (np.arange(steps + 1, dtype=np.float64) / steps)[:, None]
    s = 1.0 - t
    ctrl = [_point3(p) for p in (p0, p1, p2)]
    pts = s**2 * ctrl[0] + 2 * t * s * ctrl[1] + t**2 * ctrl[2]
    pts[0], pts[-1] = ctrl[0], ctrl[2]
    return _edges_from_points(pts)
