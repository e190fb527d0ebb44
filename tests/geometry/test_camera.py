"""Camera: orthographic identity, the MDL perspective rules, near-plane clipping."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from moviola.program.ops import Camera
from moviola.render.camera import (
    View,
    clip_near,
    clip_segments_near,
    orthographic,
    perspective,
    to_view,
    view_to_screen,
)

num = st.floats(-1e3, 1e3, allow_nan=False)


def to_screen(view: View, pts_world: np.ndarray) -> np.ndarray:
    """World → screen space, as the rasterizer composes the two steps."""
    return view_to_screen(view, to_view(view, pts_world))


def world_to_view(view: View) -> np.ndarray:
    """The view as a ``(4, 4)`` matrix on column points, written from its basis."""
    m = np.eye(4)
    rotation = np.array([view.right, view.up, view.back])
    m[:3, :3], m[:3, 3] = rotation, -rotation @ np.asarray(view.eye)
    return m
vec3 = st.tuples(num, num, num)
NEAR = 1.0


def make_camera(eye: tuple[float, float, float], aim: tuple[float, float, float]) -> Camera:
    return Camera(eye, aim, float(np.linalg.norm(np.subtract(aim, eye))))


def tri_normal(tris: np.ndarray) -> np.ndarray:
    return np.cross(tris[..., 1, :] - tris[..., 0, :], tris[..., 2, :] - tris[..., 0, :])


def tri_area(tris: np.ndarray) -> float:
    return float(0.5 * np.linalg.norm(tri_normal(tris), axis=-1).sum())


def clip_soup(tris_view: np.ndarray, near: float) -> np.ndarray:
    """``clip_near`` of triangles ``(n, 3, 3)`` as a mesh of their own: pieces ``(m, 3, 3)``."""
    tris = np.asarray(tris_view, dtype=np.float64).reshape(-1, 3, 3)
    faces = np.arange(3 * len(tris), dtype=np.int32).reshape(-1, 3)
    clip = clip_near(tris.reshape(-1, 3), faces, near)
    pieces: np.ndarray = clip.vertices_view[clip.faces]
    return pieces


def naive_clip_area(tri: np.ndarray, near: float) -> float:
    """Textbook Sutherland–Hodgman on one polygon, then the area of the fanned result."""
    out: list[np.ndarray] = []
    for k in range(3):
        cur, nxt = tri[k], tri[(k + 1) % 3]
        cur_in, nxt_in = -cur[2] >= near, -nxt[2] >= near
        if cur_in:
            out.append(cur)
        if cur_in != nxt_in:
            t = (near + cur[2]) / (cur[2] - nxt[2])
            out.append(cur + t * (nxt - cur))
    if len(out) < 3:
        return 0.0
    fan = np.array([[out[0], out[i], out[i + 1]] for i in range(1, len(out) - 1)])
    return tri_area(fan)


# --- orthographic -----------------------------------------------------------------------------


@given(arrays(np.float64, st.tuples(st.integers(0, 5), st.just(3), st.just(3)), elements=num))
def test_orthographic_is_identity(tris_world: np.ndarray) -> None:
    view = orthographic(500, 400)
    assert not view.perspective
    np.testing.assert_array_equal(to_screen(view, tris_world), tris_world)
    np.testing.assert_array_equal(to_view(view, tris_world), tris_world)


# --- perspective ------------------------------------------------------------------------------


def test_aim_lands_at_centre_and_one_unit_is_one_pixel() -> None:
    view = perspective(make_camera((250, 250, 600), (250, 250, 100)), 500, 400)
    np.testing.assert_allclose(to_screen(view, np.array([250.0, 250, 100]))[:2], [250, 200])
    right = to_screen(view, np.array([251.0, 250, 100]))
    np.testing.assert_allclose(right[:2], [251, 200])
    up = to_screen(view, np.array([250.0, 251, 100]))
    np.testing.assert_allclose(up[:2], [250, 201])


def test_depth_larger_is_nearer() -> None:
    view = perspective(make_camera((0, 0, 100), (0, 0, 0)), 100, 100)
    z = to_screen(view, np.array([[0.0, 0, 50], [0, 0, 0], [0, 0, -100]]))[:, 2]
    assert z[0] > z[1] > z[2] > 0
    np.testing.assert_allclose(z, [1 / 50, 1 / 100, 1 / 200])


def test_far_point_is_scaled_by_focal_over_depth() -> None:
    view = perspective(Camera((0, 0, 100), (0, 0, 0), 50.0), 200, 200)
    # depth 200, offset 10 → 10 · 50 / 200 = 2.5 pixels right of centre.
    np.testing.assert_allclose(to_screen(view, np.array([10.0, 0, -100]))[:2], [102.5, 100])


@given(vec3, vec3, st.integers(1, 1000), st.integers(1, 1000))
def test_perspective_properties(eye: tuple[float, float, float], aim: tuple[float, float, float],
                                width: int, height: int) -> None:
    assume(np.linalg.norm(np.subtract(aim, eye)) > 1.0)
    view = perspective(make_camera(eye, aim), width, height)
    aim_screen = to_screen(view, np.array(aim))
    np.testing.assert_allclose(aim_screen[:2], [width / 2, height / 2], atol=1e-6)
    # One world unit along the view's right/up axes at the aim's depth is one pixel.
    for axis, delta in ((view.right, [1, 0]), (view.up, [0, 1])):
        moved = to_screen(view, np.array(aim) + np.array(axis))
        np.testing.assert_allclose(moved[:2] - aim_screen[:2], delta, atol=1e-6)
    # The view basis is orthonormal and right-handed; the matrix agrees with to_view.
    basis = np.array([view.right, view.up, view.back])
    np.testing.assert_allclose(basis @ basis.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(np.cross(view.right, view.up), view.back, atol=1e-12)
    assert view.right[1] == pytest.approx(0, abs=1e-12)  # no roll: "up +y"
    p = np.array([[1.0, 2.0, 3.0]])
    m = world_to_view(view)
    np.testing.assert_allclose(to_view(view, p)[0], (m @ [1, 2, 3, 1])[:3], atol=1e-9)


def test_looking_straight_down_keeps_x_right() -> None:
    view = perspective(make_camera((0, 100, 0), (0, 0, 0)), 100, 100)
    assert view.right == pytest.approx((1, 0, 0))
    assert view.up == pytest.approx((0, 0, -1))
    up_view = perspective(make_camera((0, -100, 0), (0, 0, 0)), 100, 100)
    assert up_view.right == pytest.approx((1, 0, 0))
    assert up_view.up == pytest.approx((0, 0, 1))


def test_bad_cameras_rejected() -> None:
    with pytest.raises(ValueError):
        perspective(Camera((1, 2, 3), (1, 2, 3), 1.0), 10, 10)
    with pytest.raises(ValueError):
        perspective(Camera((0, 0, 1), (0, 0, 0), 0.0), 10, 10)


@given(vec3, vec3, st.floats(0, 1))
def test_screen_space_is_projective(a: tuple[float, float, float],
                                    b: tuple[float, float, float], t: float) -> None:
    # With z = 1/d a 3-D segment stays a straight segment in screen x, y, z, so depths
    # interpolated linearly across a projected triangle are exact.
    view = perspective(make_camera((0, 0, 2000), (0, 0, 0)), 500, 500)
    pa, pb = np.array(a), np.array(b)
    screen = to_screen(view, np.array([pa, pb, pa + t * (pb - pa)]))
    u, w = screen[1] - screen[0], screen[2] - screen[0]
    scale = np.abs(screen).max() + 1
    np.testing.assert_allclose(np.cross(u, w), 0, atol=1e-9 * scale * scale)


# --- clipping ---------------------------------------------------------------------------------


def test_triangle_behind_the_eye_is_removed() -> None:
    view = perspective(make_camera((0, 0, 100), (0, 0, 0)), 100, 100)
    tris_world = np.array([[[0.0, 0, 200], [10, 0, 200], [0, 10, 200]],  # behind the eye
                           [[0.0, 0, 0], [10, 0, 0], [0, 10, 0]]])  # in front
    clipped = clip_soup(to_view(view, tris_world), NEAR)
    assert clipped.shape == (1, 3, 3)
    np.testing.assert_array_equal(clipped[0], to_view(view, tris_world[1]))
    edges = clip_segments_near(to_view(view, tris_world[:, :2]), NEAR)
    assert edges.shape == (1, 2, 3)


def test_clip_literal_one_and_two_vertices_in_front() -> None:
    one_in = np.array([[[0.0, 0, -3], [4, 0, 1], [0, 4, 1]]])  # d = 3, −1, −1
    out = clip_soup(one_in, NEAR)
    assert out.shape == (1, 3, 3)
    np.testing.assert_allclose(out[0], [[0, 0, -3], [2, 0, -1], [0, 2, -1]])
    two_in = np.array([[[0.0, 0, 1], [4, 0, -3], [0, 4, -3]]])  # d = −1, 3, 3
    out = clip_soup(two_in, NEAR)
    assert out.shape == (2, 3, 3)
    assert np.all(-out[..., 2] >= NEAR)
    assert tri_area(out) == pytest.approx(tri_area(two_in[0]) * (1 - 0.25), rel=1e-12)
    assert np.all(np.einsum("ij,j->i", tri_normal(out), tri_normal(two_in[0])) > 0)


triangles = arrays(np.float64, st.tuples(st.integers(1, 8), st.just(3), st.just(3)),
                   elements=st.floats(-50, 50))


@given(triangles, st.floats(0.1, 10))
def test_clip_near_properties(tris_view: np.ndarray, near: float) -> None:
    normals = tri_normal(tris_view)
    out = clip_soup(tris_view, near)
    assert out.ndim == 3 and out.shape[1:] == (3, 3)
    assert np.all(-out[..., 2] >= near)
    expected = sum(naive_clip_area(t, near) for t in tris_view)
    assert tri_area(out) == pytest.approx(expected, rel=1e-7, abs=1e-7)
    # The triangles wholly in front come first, then the pieces of those crossing the plane,
    # in input order; pieces lie in their triangle's plane and keep its winding.
    counts = [(-t[:, 2] >= near).sum() for t in tris_view]
    source = [k for k, c in enumerate(counts) if c == 3] + [
        k for k, c in enumerate(counts) if c in (1, 2) for _ in range(c)]
    assert len(source) == len(out)
    for piece, k in zip(out, source, strict=True):
        if np.linalg.norm(normals[k]) < 1e-3:
            continue  # a degenerate triangle has no plane or winding to keep
        n = normals[k] / np.linalg.norm(normals[k])
        np.testing.assert_allclose((piece - tris_view[k, 0]) @ n, 0, atol=1e-6)
        piece_n = tri_normal(piece)
        if np.linalg.norm(piece_n) > 1e-6:
            assert piece_n @ n > 0


@given(arrays(np.float64, st.tuples(st.integers(1, 8), st.just(2), st.just(3)),
              elements=st.floats(-50, 50)), st.floats(0.1, 10))
def test_clip_segments_properties(edges_view: np.ndarray, near: float) -> None:
    out = clip_segments_near(edges_view, near)
    inside = -edges_view[..., 2] >= near
    kept = edges_view[inside.any(axis=1)]
    assert out.shape == kept.shape
    assert np.all(-out[..., 2] >= near)
    for seg, orig in zip(out, kept, strict=True):
        direction = orig[1] - orig[0]
        tol = 1e-7 * (1 + direction @ direction)
        # Each clipped end lies on the original segment, and the direction is unchanged.
        for end in seg:
            rel = end - orig[0]
            np.testing.assert_allclose(np.cross(rel, direction), 0, atol=tol)
        assert (seg[1] - seg[0]) @ direction >= -1e-9


def test_view_to_screen_of_view_points_matches_to_screen() -> None:
    view = perspective(make_camera((10, 20, 300), (0, 0, 0)), 320, 240)
    pts = np.array([[1.0, 2, 3], [-5, 7, 11]])
    np.testing.assert_allclose(view_to_screen(view, to_view(view, pts)), to_screen(view, pts))


def test_clipping_huge_coordinates_warns_nothing() -> None:
    """Overflow there is expected (ends near ±1e308) and handled (a non-finite point is
    dropped by the rasterizer); NumPy must not warn (the suite turns warnings into errors)."""
    vertices = np.array([[0.0, 0.0, -1e308], [0.0, 0.0, 1e308], [1.0, 0.0, -1.0]])
    out = clip_near(vertices, np.array([[0, 1, 2]]), 1.0).vertices_view
    depth = -out[3:, 2]  # the new vertices, on the plane or non-finite
    assert out.shape[1] == 3 and np.all(depth[np.isfinite(depth)] >= 1.0)
