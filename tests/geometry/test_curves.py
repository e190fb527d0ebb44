"""Curves: shapes of the edge arrays, exact endpoints, tangents, and Bézier properties."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from moviola.geometry.curves import (
    bezier,
    circle,
    hermite,
    hermite_coefficients,
    qbezier,
)

num = st.floats(-1e3, 1e3, allow_nan=False)
pt2 = st.tuples(num, num)
steps_st = st.integers(1, 200)


def assert_connected(edges: np.ndarray, steps: int) -> None:
    assert edges.shape == (steps, 2, 3)
    assert edges.dtype == np.float64
    np.testing.assert_array_equal(edges[1:, 0], edges[:-1, 1])


def naive_bezier(ctrl: list[tuple[float, float]], t: float) -> np.ndarray:
    """De Casteljau: repeated linear interpolation, the obviously-correct construction."""
    pts = [np.array([x, y, 0.0]) for x, y in ctrl]
    while len(pts) > 1:
        pts = [(1 - t) * a + t * b for a, b in zip(pts[:-1], pts[1:], strict=True)]
    return pts[0]


def test_circle_literal_quarter_points() -> None:
    edges = circle((10.0, 20.0, 5.0), 2.0, 4)
    assert_connected(edges, 4)
    starts = edges[:, 0]
    np.testing.assert_allclose(
        starts, [[12, 20, 5], [10, 22, 5], [8, 20, 5], [10, 18, 5]], atol=1e-12
    )
    np.testing.assert_array_equal(edges[-1, 1], edges[0, 0])


@given(st.tuples(num, num, num), st.floats(0, 500), steps_st)
def test_circle_closed_on_radius_and_plane(
    c: tuple[float, float, float], r: float, steps: int
) -> None:
    edges = circle(c, r, steps)
    assert_connected(edges, steps)
    np.testing.assert_array_equal(edges[-1, 1], edges[0, 0])  # closed exactly
    pts = edges[:, 0]
    assert np.all(pts[:, 2] == c[2])
    dist = np.hypot(pts[:, 0] - c[0], pts[:, 1] - c[1])
    np.testing.assert_allclose(dist, r, rtol=1e-9, atol=1e-9)


def test_hermite_coefficients_literal() -> None:
    # f(t) = t: p0 = 0, p1 = 1, r0 = r1 = 1 → a = b = 0, c = 1, d = 0 (in x).
    coeffs = hermite_coefficients((0, 0), (1, 0), (1, 0), (1, 0))
    np.testing.assert_array_equal(coeffs[:, 0], [0, 0, 1, 0])
    np.testing.assert_array_equal(coeffs[:, 2], [0, 0, 0, 0])


@given(pt2, pt2, pt2, pt2, steps_st)
def test_hermite_ends_and_tangents(
    p0: tuple[float, float], p1: tuple[float, float],
    r0: tuple[float, float], r1: tuple[float, float], steps: int,
) -> None:
    edges = hermite(p0, p1, r0, r1, steps)
    assert_connected(edges, steps)
    assert edges[0, 0].tolist() == [p0[0], p0[1], 0.0]
    assert edges[-1, 1].tolist() == [p1[0], p1[1], 0.0]
    a, b, c, d = hermite_coefficients(p0, p1, r0, r1)
    np.testing.assert_allclose(c, [r0[0], r0[1], 0], atol=1e-9)  # f'(0) = c
    np.testing.assert_allclose(3 * a + 2 * b + c, [r1[0], r1[1], 0], atol=1e-6)  # f'(1)
    np.testing.assert_allclose(a + b + c + d, [p1[0], p1[1], 0], atol=1e-6)
    np.testing.assert_array_equal(edges[:, :, 2], 0.0)


def test_hermite_derivative_by_finite_difference() -> None:
    edges = hermite((0, 0), (100, 50), (300, -20), (-40, 80), 10_000)
    h = 1.0 / 10_000
    first, last = edges[0], edges[-1]
    np.testing.assert_allclose((first[1] - first[0]) / h, [300, -20, 0], rtol=0, atol=0.5)
    np.testing.assert_allclose((last[1] - last[0]) / h, [-40, 80, 0], rtol=0, atol=0.5)


@given(pt2, pt2, pt2, pt2, steps_st)
def test_bezier_ends_tangent_and_de_casteljau(
    p0: tuple[float, float], p1: tuple[float, float],
    p2: tuple[float, float], p3: tuple[float, float], steps: int,
) -> None:
    edges = bezier(p0, p1, p2, p3, steps)
    assert_connected(edges, steps)
    assert edges[0, 0].tolist() == [p0[0], p0[1], 0.0]
    assert edges[-1, 1].tolist() == [p3[0], p3[1], 0.0]
    k = steps // 2
    np.testing.assert_allclose(
        edges[k, 0], naive_bezier([p0, p1, p2, p3], k / steps), rtol=1e-9, atol=1e-7
    )


@given(pt2, st.lists(st.floats(-2, 3), min_size=4, max_size=4), pt2, steps_st)
def test_degenerate_bezier_stays_on_its_line(
    origin: tuple[float, float], params: list[float], direction: tuple[float, float], steps: int
) -> None:
    o, d = np.array(origin), np.array(direction)
    ctrl = [tuple(o + s * d) for s in params]
    edges = bezier(*ctrl, steps)  # type: ignore[arg-type]
    pts = edges.reshape(-1, 3)[:, :2] - o
    # 2-D cross product with the direction: zero on the line (relative to the sizes involved).
    cross = pts[:, 0] * d[1] - pts[:, 1] * d[0]
    scale = (1 + np.abs(o).max() + np.abs(d).max()) ** 2 * 10
    assert np.all(np.abs(cross) <= 1e-9 * scale)


@given(pt2, pt2, pt2, steps_st)
def test_qbezier_ends_tangent_and_de_casteljau(
    p0: tuple[float, float], p1: tuple[float, float], p2: tuple[float, float], steps: int
) -> None:
    edges = qbezier(p0, p1, p2, steps)
    assert_connected(edges, steps)
    assert edges[0, 0].tolist() == [p0[0], p0[1], 0.0]
    assert edges[-1, 1].tolist() == [p2[0], p2[1], 0.0]
    k = (steps + 1) // 3
    np.testing.assert_allclose(
        edges[k, 0], naive_bezier([p0, p1, p2], k / steps), rtol=1e-9, atol=1e-7
    )


def test_qbezier_midpoint_literal() -> None:
    edges = qbezier((0, 0), (2, 4), (4, 0), 2)
    assert edges[0, 1].tolist() == [2.0, 2.0, 0.0]


@pytest.mark.parametrize("steps", [0, -3, 2.5])
def test_bad_steps_rejected(steps: float) -> None:
    with pytest.raises(ValueError):
        circle((0, 0, 0), 1, steps)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        bezier((0, 0), (1, 1), (2, 2), (3, 3), steps)  # type: ignore[arg-type]


def test_bezier_symmetric_arch() -> None:
    # Segment lengths of a symmetric arch are symmetric (same t-spacing at both ends).
    edges = bezier((0, 0), (0, 100), (100, 100), (100, 0), 8)
    lengths = np.linalg.norm(edges[:, 1] - edges[:, 0], axis=1)
    np.testing.assert_allclose(lengths, lengths[::-1], rtol=1e-12)
    # Longer than the chord, shorter than the control polygon (convexity of the Bézier).
    assert 100 < lengths.sum() < 300
