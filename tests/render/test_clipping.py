"""Near-plane clipping of indexed meshes, and the one fill path every mesh then takes.

The reference is ``naive.naive_clip_near`` (Sutherland–Hodgman on one triangle, in Python
floats), projected by hand and filled by the naive half-open fill: a clipped mesh must light
exactly the pixels its naive pieces light, with their depth and flat colour.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from moviola.program import ops
from moviola.render import camera, lighting
from moviola.render.canvas import Canvas
from moviola.render.rasterizer import NEAR, Rasterizer
from naive import naive_clip_near, naive_mesh
from render.drawing import face_normals, lit, tolerance

W, H, FOCAL = 24, 20, 12.0
VIEW = camera.View(W, H, perspective=True, focal=FOCAL)  # the eye at the origin: world = view
SCENE = lighting.scene_of([40, 50, 60], [[0.48, 0.6, 0.64], [-0.6, 0.0, 0.8]],
                          [[255.0, 200, 180], [40.0, 80, 120]])
MATERIAL = ops.Material("m", (0.2, 0.3, 0.4), (0.5, 0.6, 0.4), (0.7, 0.3, 0.5))
MODES: list[ops.ShadingMode] = ["wireframe", "flat", "gouraud", "phong"]

grid = st.integers(-160, 160).map(lambda v: v / 8)
depth = st.integers(-40 * 8, 4 * 8).map(lambda v: v / 8)  # d = -z from -4 to 40: some behind


@st.composite
def meshes_view(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray]:
    n = draw(st.integers(3, 8))
    points = np.array(draw(st.lists(st.tuples(grid, grid, depth), min_size=n, max_size=n)))
    faces = np.array(draw(st.lists(st.tuples(*[st.integers(0, n - 1)] * 3), min_size=1,
                                   max_size=10)), dtype=np.int32)
    return points, faces


def project(p: list[float]) -> tuple[float, float, float]:
    """The perspective rule of ``camera``, written out: x, y scaled by F / d, z = 1 / d."""
    inv = -1.0 / p[2]
    return (W / 2 + FOCAL * p[0] * inv, H / 2 + FOCAL * p[1] * inv, inv)


def naive_pieces(points: np.ndarray, faces: np.ndarray) -> list[list[list[float]]]:
    """The naive clip of every face, the faces wholly in front first (the rasterizer's order)."""
    tris = [[points[i].tolist() for i in face] for face in faces]
    in_front = [all(-v[2] >= NEAR for v in tri) for tri in tris]
    kept = [tri for tri, whole in zip(tris, in_front, strict=True) if whole]
    cut = [piece for tri, whole in zip(tris, in_front, strict=True) if not whole
           for piece in naive_clip_near(tri, NEAR)]
    return [[list(v) for v in piece] for piece in kept + cut]


def render(points: np.ndarray, faces: np.ndarray, mode: ops.ShadingMode) -> Canvas:
    renderer = Rasterizer(Canvas(W, H), VIEW, SCENE)
    renderer.draw_mesh(points, faces, MATERIAL, mode)
    assert renderer.dropped == 0
    return renderer.canvas


@settings(max_examples=80, deadline=None)
@given(mesh=meshes_view())
def test_clip_near_is_the_naive_clip_face_by_face(mesh: tuple[np.ndarray, np.ndarray]) -> None:
    points, faces = mesh
    clip = camera.clip_near(points, faces, NEAR)
    got = clip.vertices_view[clip.faces].tolist()
    assert got == naive_pieces(points, faces)  # bit for bit, pieces and vertex order
    assert np.all(-clip.vertices_view[len(points):, 2] == NEAR)
    # New vertices interpolate per-vertex attributes with the same fraction as positions.
    extended = clip.extend(points)
    np.testing.assert_array_equal(extended[:, :2], clip.vertices_view[:, :2])
    np.testing.assert_array_equal(extended[:len(points)], points)


@settings(max_examples=80, deadline=None)
@given(mesh=meshes_view())
def test_clipped_meshes_fill_exactly_like_the_naive_clipped_triangles(
        mesh: tuple[np.ndarray, np.ndarray]) -> None:
    points, faces = mesh
    canvas = render(points, faces, "flat")
    pieces_view = naive_pieces(points, faces)
    pieces_screen = [[list(project(v)) for v in piece] for piece in pieces_view]
    soup = [v for piece in pieces_screen for v in piece]
    covering = {p: zs for p, zs in
                naive_mesh(soup, [[3 * k, 3 * k + 1, 3 * k + 2] for k in range(len(pieces_view))]
                           ).items() if 0 <= p[0] < W and 0 <= p[1] < H}
    assert lit(canvas) == set(covering)
    if not covering:
        return
    colors = lighting.shade(face_normals(np.array(pieces_view)), SCENE,
                            lighting.material_array(MATERIAL)).astype(np.uint8)
    for (x, y), zs in covering.items():
        tols = [tolerance(pieces_screen[f], [v[2] for v in pieces_screen[f]]) for _, f in zs]
        (z, f), tol = max(zip(zs, tols, strict=True), key=lambda item: item[0][0])
        assert abs(canvas.zbuf[H - 1 - y, x] - z) <= tol
        if all(z - other > tol + t for (other, g), t in zip(zs, tols, strict=True) if g != f):
            assert canvas.color[H - 1 - y, x].tolist() == colors[f].tolist()


@pytest.mark.parametrize("mode", ["gouraud", "phong"])
@settings(max_examples=30, deadline=None)
@given(mesh=meshes_view())
def test_smooth_modes_light_the_pixels_of_the_flat_fill(
        mode: ops.ShadingMode, mesh: tuple[np.ndarray, np.ndarray]) -> None:
    """Clipped, Gouraud and Phong cover what flat covers, with the same depths."""
    points, faces = mesh
    flat, got = render(points, faces, "flat"), render(points, faces, mode)
    np.testing.assert_array_equal(got.zbuf, flat.zbuf)


@pytest.mark.parametrize("mode", MODES)
def test_faces_in_front_draw_the_same_whether_or_not_the_mesh_is_clipped(
        mode: ops.ShadingMode) -> None:
    """A vertex behind the eye that no face uses sends the mesh through clipping: the faces
    in front, and their normals, are untouched by it."""
    points = np.array([[-8.0, -6, -10], [9, -5, -12], [1, 8, -14], [-7, 7, -9], [0, 0, 5]])
    faces = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int32)
    unclipped = render(points[:4], faces, mode)
    clipped = render(points, faces, mode)
    assert lit(unclipped)
    np.testing.assert_array_equal(clipped.color, unclipped.color)
    np.testing.assert_array_equal(clipped.zbuf, unclipped.zbuf)


def test_clipped_smooth_shading_interpolates_the_normals() -> None:
    """A plane through the near plane: every vertex normal is the plane's, so are those of the
    new vertices, and Gouraud and Phong shade it like flat (up to truncation)."""
    points = np.array([[-30.0, -20, 3], [30, -20, 3], [30, 20, -40], [-30, 20, -40]])
    faces = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int32)
    flat = render(points, faces, "flat")
    mask = flat.zbuf != -np.inf
    assert mask.any() and not mask.all()  # the part behind the eye is cut away
    for mode in ("gouraud", "phong"):
        got = render(points, faces, mode)  # type: ignore[arg-type]
        assert np.array_equal(got.zbuf != -np.inf, mask)
        diff = np.abs(got.color[mask].astype(int) - flat.color[mask].astype(int))
        assert diff.max() <= 1
