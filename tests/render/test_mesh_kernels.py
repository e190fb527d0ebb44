"""The indexed-mesh kernels (one pass over faces: cull, light, fill) against the batched path.

The reference is what the rasterizer did before: gather ``points[faces]`` into ``(F, 3, 3)``,
keep the counter-clockwise triangles, light them in NumPy (``lighting.shade``) and fill them
with the batched kernels. Both must give the same bytes in every pixel and the same count of
faces dropped for non-finite coordinates, including for hostile coordinates.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from moviola.render import _kernels, lighting, raster
from moviola.render.canvas import Canvas

SCENE = lighting.scene_from([], [40, 50, 60])
SCENE = lighting.LightingScene(SCENE.ambient, np.array([[0.48, 0.6, 0.64], [-0.6, 0.0, 0.8]]),
                               np.array([[255.0, 200, 180], [40.0, 80, 120]]))
MATERIAL = np.array([[0.2, 0.3, 0.4], [0.5, 0.6, 0.4], [0.7, 0.3, 0.5]])
W, H = 24, 20


def _front(tris: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore", over="ignore"):  # hostile coordinates: inf - inf
        a, b = tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]
        return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0] > 0


def _reference(mode: str, points: np.ndarray, faces: np.ndarray) -> tuple[Canvas, int]:
    canvas = Canvas(W, H)
    tris = points[faces]
    dropped = int(len(tris) - np.isfinite(tris).all(axis=(1, 2)).sum())
    keep = _front(tris)
    with np.errstate(all="ignore"):
        if mode == "wireframe":
            edges = tris[keep][:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2, 3)
            raster.draw_segments(canvas, edges, np.array([255, 255, 255], np.uint8))
        elif mode == "flat":
            colors = lighting.shade(lighting.face_normals(tris[keep]), SCENE, MATERIAL)
            raster.fill_flat(canvas, tris[keep], colors)
        else:
            normals = _numpy_vertex_normals(points, faces)[faces][keep]
            if mode == "gouraud":
                colors = lighting.shade(normals.reshape(-1, 3), SCENE, MATERIAL)
                raster.fill_gouraud(canvas, tris[keep], colors.reshape(normals.shape))
            else:
                raster.fill_phong(canvas, tris[keep], normals, SCENE, MATERIAL)
    return canvas, dropped


def _indexed(mode: str, points: np.ndarray, faces: np.ndarray) -> tuple[Canvas, int]:
    canvas = Canvas(W, H)
    with np.errstate(all="ignore"):
        if mode == "wireframe":
            return canvas, raster.mesh_wireframe(canvas, points, faces,
                                                 np.array([255, 255, 255], np.uint8))
        if mode == "flat":
            return canvas, raster.mesh_flat(canvas, points, points, faces, SCENE, MATERIAL)
        normals = lighting.vertex_normals(points, faces)
        if mode == "gouraud":
            colors = lighting.shade(normals, SCENE, MATERIAL)
            return canvas, raster.mesh_gouraud(canvas, points, faces, colors)
        return canvas, raster.mesh_phong(canvas, points, faces, normals, SCENE, MATERIAL)


def _numpy_vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The NumPy formulation the kernel replaces (np.add.at per corner)."""
    per_face = lighting.face_normals(vertices[faces])
    sums = np.zeros_like(vertices)
    for corner in range(3):
        np.add.at(sums, faces[:, corner], per_face)
    lengths = np.sqrt((sums * sums).sum(axis=1))
    ok = lengths > 0.0
    out = np.zeros_like(sums)
    out[:, 2] = 1.0
    out[ok] = sums[ok] / lengths[ok, None]
    return out


coordinate = st.one_of(st.floats(-8, 32, allow_nan=False), st.integers(-4, 30).map(float),
                       st.sampled_from([np.nan, np.inf, -np.inf, 1e300, -1e300, 0.5]))


@st.composite
def meshes(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray]:
    n = draw(st.integers(3, 9))
    points = np.array(draw(st.lists(st.tuples(coordinate, coordinate, coordinate),
                                    min_size=n, max_size=n)), dtype=np.float64)
    faces = np.array(draw(st.lists(st.tuples(*[st.integers(0, n - 1)] * 3), min_size=1,
                                   max_size=12)), dtype=np.int32)
    return points, faces


@pytest.mark.parametrize("mode", ["wireframe", "flat", "gouraud", "phong"])
@settings(max_examples=60, deadline=None)
@given(mesh=meshes())
def test_indexed_kernels_match_the_batched_path(mode: str,
                                                mesh: tuple[np.ndarray, np.ndarray]) -> None:
    points, faces = mesh
    ref, ref_dropped = _reference(mode, points, faces)
    got, got_dropped = _indexed(mode, points, faces)
    assert got_dropped == ref_dropped
    np.testing.assert_array_equal(got.color, ref.color)
    np.testing.assert_array_equal(got.zbuf, ref.zbuf)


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
    raster.mesh_flat(flat, screen, screen, faces, SCENE, MATERIAL)
    raster.mesh_flat(tilted, screen, view, faces, SCENE, MATERIAL)
    expected = lighting.shade(lighting.face_normals(view[faces]), SCENE, MATERIAL)
    assert tilted.color[H - 1 - 3, 3].tolist() == expected.astype(np.uint8)[0].tolist()
    assert flat.color[H - 1 - 3, 3].tolist() != tilted.color[H - 1 - 3, 3].tolist()


def test_faces_with_bad_indices_are_skipped_not_read() -> None:
    points = np.array([[0.0, 0, 0], [10, 0, 0], [0, 10, 0]])
    faces = np.array([[0, 1, 2], [0, 1, 3], [-1, 1, 2], [0, 2**30, 1]], dtype=np.int32)
    canvas = Canvas(W, H)
    assert raster.mesh_flat(canvas, points, points, faces, SCENE, MATERIAL) == 0
    only_good = Canvas(W, H)
    raster.mesh_flat(only_good, points, points, faces[:1], SCENE, MATERIAL)
    np.testing.assert_array_equal(canvas.color, only_good.color)
    for kernel_call in (
        lambda c: _kernels.mesh_gouraud_kernel(c.color, c.zbuf, points, faces, points),
        lambda c: _kernels.mesh_phong_kernel(c.color, c.zbuf, points, faces, points,
                                             SCENE.ambient, SCENE.light_dirs,
                                             SCENE.light_colors, MATERIAL),
        lambda c: _kernels.mesh_wire_kernel(c.color, c.zbuf, points, faces, 1, 2, 3),
    ):
        kernel_call(Canvas(W, H))  # must not crash or read out of bounds


def test_vertex_normals_reject_bad_indices() -> None:
    with pytest.raises(IndexError):
        lighting.vertex_normals(np.zeros((3, 3)), np.array([[0, 1, 3]]))


@pytest.mark.parametrize("call", [
    lambda c: raster.mesh_flat(c, np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((1, 3), int),
                               SCENE, MATERIAL),
    lambda c: raster.mesh_flat(c, np.zeros((3, 3)), np.zeros((4, 3)), np.zeros((1, 3), int),
                               SCENE, MATERIAL),
    lambda c: raster.mesh_gouraud(c, np.zeros((3, 3)), np.zeros((1, 3), int), np.zeros((2, 3))),
    lambda c: raster.mesh_phong(c, np.zeros((3, 3)), np.zeros((1, 2), int), np.zeros((3, 3)),
                                SCENE, MATERIAL),
])
def test_mesh_shapes_are_checked(call: object) -> None:
    with pytest.raises(ValueError):
        call(Canvas(4, 4))  # type: ignore[operator]
