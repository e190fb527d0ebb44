"""The fills of indexed meshes (one pass over the faces: cull, light, fill) against the twins.

Finite meshes: every pixel written is one the naive half-open fill gives some front face
(``naive.naive_mesh``), with the largest z; flat colours are ``lighting.shade`` of the winning
face's normal. Hostile coordinates (NaN, infinities, 1e300): the count of dropped faces, no
write off the canvas, and a mesh drawn at once equals its faces drawn one by one. Wireframes
equal the segments kernel on the front faces' edges (that kernel is tested against the naive
line in ``test_lines``).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from moviola.render import _kernels, lighting, primitives
from moviola.render.canvas import Canvas
from naive import naive_mesh, naive_mesh_counts
from render.drawing import assert_guards_clean, face_normals, guarded_canvas, lit, tolerance

SCENE = lighting.scene_of([40, 50, 60], [[0.48, 0.6, 0.64], [-0.6, 0.0, 0.8]],
                          [[255.0, 200, 180], [40.0, 80, 120]])
MATERIAL = np.array([[0.2, 0.3, 0.4], [0.5, 0.6, 0.4], [0.7, 0.3, 0.5]])
W, H = 24, 20
MODES = ["wireframe", "flat", "gouraud", "phong"]


def draw(canvas: Canvas, mode: str, points: np.ndarray, faces: np.ndarray,
         counts: np.ndarray | None = None) -> int:
    """The mesh in ``mode``, normals as the rasterizer takes them; returns the dropped faces
    (and adds to ``counts``, if given)."""
    with np.errstate(all="ignore"):
        if mode == "wireframe":
            return primitives.draw_wireframe(canvas, points, faces, np.array([255, 255, 255]),
                                         counts)
        if mode == "flat":
            return primitives.fill_flat(canvas, points, points, faces, SCENE, MATERIAL, counts)
        normals = lighting.vertex_normals(points, faces)
        if mode == "gouraud":
            colors = lighting.shade(normals, SCENE, MATERIAL)
            return primitives.fill_gouraud(canvas, points, faces, colors, counts)
        return primitives.fill_phong(canvas, points, faces, normals, SCENE, MATERIAL, counts)


def _numpy_vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The NumPy formulation the kernel replaces (np.add.at per corner)."""
    per_face = face_normals(vertices[faces])
    sums = np.zeros_like(vertices)
    for corner in range(3):
        np.add.at(sums, faces[:, corner], per_face)
    lengths = np.sqrt((sums * sums).sum(axis=1))
    ok = lengths > 0.0
    out = np.zeros_like(sums)
    out[:, 2] = 1.0
    out[ok] = sums[ok] / lengths[ok, None]
    return out


# Finite coordinates on a 2**-20 grid: no subnormal-sized slivers whose slopes overflow (there
# the naive twin, in Python floats, has no answer to compare with).
finite = st.one_of(st.floats(-8, 32).map(lambda v: round(v * 2**20) / 2**20),
                   st.integers(-4, 30).map(float))
hostile = st.one_of(st.floats(-8, 32), st.integers(-4, 30).map(float),
                    st.sampled_from([np.nan, np.inf, -np.inf, 1e300, -1e300, 0.5]))


@st.composite
def meshes(draw: st.DrawFn, coordinate: st.SearchStrategy[float] = hostile
           ) -> tuple[np.ndarray, np.ndarray]:
    n = draw(st.integers(3, 9))
    points = np.array(draw(st.lists(st.tuples(coordinate, coordinate, coordinate),
                                    min_size=n, max_size=n)), dtype=np.float64)
    faces = np.array(draw(st.lists(st.tuples(*[st.integers(0, n - 1)] * 3), min_size=1,
                                   max_size=12)), dtype=np.int32)
    return points, faces


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
@settings(max_examples=60, deadline=None)
@given(mesh=meshes(finite))
def test_fills_match_the_naive_mesh(mode: str, mesh: tuple[np.ndarray, np.ndarray]) -> None:
    points, faces = mesh
    canvas = Canvas(W, H)
    assert draw(canvas, mode, points, faces) == 0
    covering = {p: zs for p, zs in naive_mesh(points.tolist(), faces.tolist()).items()
                if 0 <= p[0] < W and 0 <= p[1] < H}
    assert lit(canvas) == set(covering)
    colors = lighting.shade(face_normals(points[faces]), SCENE, MATERIAL)
    for (x, y), zs in covering.items():
        tols = [tolerance(points[faces[f]].tolist(), points[faces[f], 2].tolist()) for _, f in zs]
        (z, f), tol = max(zip(zs, tols, strict=True), key=lambda item: item[0][0])
        got = canvas.zbuf[H - 1 - y, x]
        assert abs(got - z) <= tol
        unambiguous = all(z - other > tol + t for (other, g), t in zip(zs, tols, strict=True)
                          if g != f)
        if mode == "flat" and unambiguous:
            assert canvas.color[H - 1 - y, x].tolist() == colors[f].astype(np.uint8).tolist()


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
@settings(max_examples=60, deadline=None)
@given(mesh=meshes(finite))
def test_counts_match_the_naive_count(mode: str, mesh: tuple[np.ndarray, np.ndarray]) -> None:
    """Faces drawn, culled, non-finite and pixels written; z all equal, so that every covering
    of a pixel passes the z-test (ties go to the later face) whatever the rounding."""
    points, faces = mesh
    points[:, 2] = 3.0
    counts = primitives.new_counts()
    draw(Canvas(W, H), mode, points, faces, counts)
    assert tuple(counts[:4]) == naive_mesh_counts(points.tolist(), faces.tolist(), W, H)
    assert counts[4] == 0


def test_counts_must_be_a_five_slot_int64_array() -> None:
    points = np.array([[0.0, 0, 0], [4, 0, 0], [0, 4, 0]])
    for bad in (np.zeros(5), np.zeros(4, np.int64), np.zeros(10, np.int64)[::2]):
        with pytest.raises(ValueError, match="counts"):
            draw(Canvas(W, H), "flat", points, np.array([[0, 1, 2]]), bad)


@pytest.mark.parametrize("mode", MODES)
@settings(max_examples=60, deadline=None)
@given(mesh=meshes())
def test_hostile_meshes_draw_face_by_face_and_count_what_they_drop(
        mode: str, mesh: tuple[np.ndarray, np.ndarray]) -> None:
    points, faces = mesh
    canvas, color_big, zbuf_big = guarded_canvas(W, H)
    counts = primitives.new_counts()
    dropped = draw(canvas, mode, points, faces, counts)
    assert_guards_clean(color_big, zbuf_big)
    finite = np.isfinite(points[faces]).all(axis=(1, 2))
    assert dropped == counts[2] == int((~finite).sum())
    front = _front(points[faces])
    assert counts[:2].tolist() == [int((finite & front).sum()), int((finite & ~front).sum())]
    assert counts[4] == 0
    one_by_one, single_counts = Canvas(W, H), primitives.new_counts()
    with np.errstate(all="ignore"):
        normals = lighting.vertex_normals(points, faces)
        colors = lighting.shade(normals, SCENE, MATERIAL)
    for face in faces:
        single = face[None]
        if mode == "gouraud":  # the vertex normals of the whole mesh, not of the one face
            primitives.fill_gouraud(one_by_one, points, single, colors, single_counts)
        elif mode == "phong":
            primitives.fill_phong(one_by_one, points, single, normals, SCENE, MATERIAL,
                              single_counts)
        else:
            draw(one_by_one, mode, points, single, single_counts)
    assert single_counts.tolist() == counts.tolist()
    np.testing.assert_array_equal(canvas.color, one_by_one.color)
    np.testing.assert_array_equal(canvas.zbuf, one_by_one.zbuf)


def _front(tris: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore", over="ignore"):
        a, b = tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]
        return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0] > 0


@settings(max_examples=60, deadline=None)
@given(mesh=meshes())
def test_wireframe_is_the_edges_of_the_front_faces(mesh: tuple[np.ndarray, np.ndarray]) -> None:
    points, faces = mesh
    got, want = Canvas(W, H), Canvas(W, H)
    got_counts, want_counts = primitives.new_counts(), primitives.new_counts()
    draw(got, "wireframe", points, faces, got_counts)
    tris = points[faces]
    edges = tris[_front(tris)][:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2, 3)
    primitives.draw_segments(want, edges, np.array([255, 255, 255], np.uint8), want_counts)
    assert got_counts[3] == want_counts[3]  # the same pixels written, overdraw included
    np.testing.assert_array_equal(got.color, want.color)
    np.testing.assert_array_equal(got.zbuf, want.zbuf)


@settings(max_examples=60, deadline=None)
@given(mesh=meshes())
def test_vertex_normals_kernel_is_bit_identical_to_numpy(
        mesh: tuple[np.ndarray, np.ndarray]) -> None:
    points, faces = mesh
    with np.errstate(all="ignore"):
        expected = _numpy_vertex_normals(points, faces)
        got = lighting.vertex_normals(points, faces)
    np.testing.assert_array_equal(got, expected)


def test_flat_normal_is_taken_in_view_space_not_screen_space() -> None:
    screen = np.array([[2.0, 2, 0], [20, 2, 0], [2, 18, 0]])
    view = screen.copy()
    view[:, 2] = [0.0, 0.0, 10.0]  # tilted in view space: lit differently
    faces = np.array([[0, 1, 2]], dtype=np.int32)
    flat, tilted = Canvas(W, H), Canvas(W, H)
    primitives.fill_flat(flat, screen, screen, faces, SCENE, MATERIAL)
    primitives.fill_flat(tilted, screen, view, faces, SCENE, MATERIAL)
    expected = lighting.shade(face_normals(view[faces]), SCENE, MATERIAL)
    assert tilted.color[H - 1 - 3, 3].tolist() == expected.astype(np.uint8)[0].tolist()
    assert flat.color[H - 1 - 3, 3].tolist() != tilted.color[H - 1 - 3, 3].tolist()


@pytest.mark.parametrize("mode", MODES)
def test_faces_with_bad_indices_are_skipped_not_read(mode: str) -> None:
    points = np.array([[0.0, 0, 0], [10, 0, 0], [0, 10, 0]])
    faces = np.array([[0, 1, 2], [0, 1, 3], [-1, 1, 2], [0, 2**30, 1]], dtype=np.int32)
    canvas, only_good = Canvas(W, H), Canvas(W, H)
    colors = np.full((3, 3), 99.0)
    if mode == "wireframe":  # straight to the kernels: the wrappers leave indices to them
        assert _kernels.wireframe_kernel(canvas.color, canvas.zbuf, points, faces,
                                         np.array([1, 2, 3], np.uint8)) == 0
    elif mode == "flat":
        assert _kernels.flat_kernel(canvas.color, canvas.zbuf, points, points, faces,
                                    SCENE.ambient, SCENE.lights, MATERIAL) == 0
    elif mode == "gouraud":
        assert _kernels.gouraud_kernel(canvas.color, canvas.zbuf, points, faces, colors) == 0
    else:
        assert _kernels.phong_kernel(canvas.color, canvas.zbuf, points, faces, points,
                                     SCENE.ambient, SCENE.lights, MATERIAL) == 0
    if mode == "gouraud":
        primitives.fill_gouraud(only_good, points, faces[:1], colors)
    elif mode == "phong":
        primitives.fill_phong(only_good, points, faces[:1], points, SCENE, MATERIAL)
    elif mode == "wireframe":
        primitives.draw_wireframe(only_good, points, faces[:1], np.array([1, 2, 3]))
    else:
        draw(only_good, mode, points, faces[:1])
    np.testing.assert_array_equal(canvas.color, only_good.color)


def test_vertex_normals_reject_bad_indices() -> None:
    with pytest.raises(IndexError):
        lighting.vertex_normals(np.zeros((3, 3)), np.array([[0, 1, 3]]))
