"""The lighting equation at literal values, clamping, several lights, face and vertex normals."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from moviola.program import ops
from moviola.render.canvas import Canvas
from moviola.render.lighting import (
    LightingScene,
    material_array,
    scene_from,
    shade,
    vertex_normals,
)
from moviola.render.primitives import fill_phong
from render.drawing import face_normals

MATERIAL = np.array([[0.1, 0.2, 0.3],   # ka
                     [0.5, 0.5, 0.5],   # kd
                     [1.0, 0.5, 0.25]])  # ks


def one_light(direction: tuple[float, float, float], color: tuple[float, float, float],
              ambient: tuple[float, float, float] = (10.0, 20.0, 30.0)) -> LightingScene:
    return scene_from([ops.Light("l", direction, color)], ambient)


def test_light_straight_at_the_viewer() -> None:
    # N = L = V: N.L = 1, R = N, R.V = 1.
    scene = one_light((0, 0, 1), (100.0, 100.0, 100.0), (50.0, 50.0, 50.0))
    material = material_array(ops.DEFAULT_MATERIAL)  # ka 0.2, kd 0.5, ks 0.5
    # 50 * 0.2 + 100 * 0.5 * 1 + 100 * 0.5 * 1^4 = 10 + 50 + 50
    assert shade(np.array([[0.0, 0.0, 1.0]]), scene, material).tolist() == [[110.0] * 3]


def test_oblique_light_worked_out_by_hand() -> None:
    # L = (0.6, 0, 0.8), N = (0, 0, 1): N.L = 0.8, R = (-0.6, 0, 0.8), R.V = 0.8, 0.8^4 = 0.4096.
    scene = one_light((0.6, 0.0, 0.8), (100.0, 200.0, 0.0))
    got = shade(np.array([[0.0, 0.0, 5.0]]), scene, MATERIAL)[0]  # length does not matter
    # r: 10*0.1 + 100*0.5*0.8 + 100*1.0*0.4096 = 1 + 40 + 40.96
    # g: 20*0.2 + 200*0.5*0.8 + 200*0.5*0.4096 = 4 + 80 + 40.96
    # b: 30*0.3 + 0 + 0
    assert got == pytest.approx([81.96, 124.96, 9.0], abs=1e-12)


def test_light_behind_the_surface_leaves_ambient() -> None:
    scene = one_light((0, 0, -1), (255.0, 255.0, 255.0))
    assert shade(np.array([[0.0, 0.0, 1.0]]), scene, MATERIAL)[0] == pytest.approx(
        [1.0, 4.0, 9.0])


def test_specular_behind_the_surface_falls_out_of_the_formula() -> None:
    # The stated choice: no extra cut when N.L <= 0. N = (0, 1, 0), L = (0, -0.6, -0.8):
    # N.L = -0.6 (no diffuse), R = 2(-0.6)N - L = (0, -0.6, 0.8), R.V = 0.8 -> 0.4096 ks C.
    scene = one_light((0, -0.6, -0.8), (100.0, 100.0, 100.0))
    got = shade(np.array([[0.0, 1.0, 0.0]]), scene, MATERIAL)[0]
    assert got == pytest.approx([1.0 + 40.96, 4.0 + 20.48, 9.0 + 10.24])


def test_several_coloured_lights_add_up() -> None:
    lights = [ops.Light("red", (0, 0, 1), (200.0, 0.0, 0.0)),
              ops.Light("blue", (0.6, 0, 0.8), (0.0, 0.0, 100.0))]
    scene = scene_from(lights, (0.0, 0.0, 0.0))
    got = shade(np.array([[0.0, 0.0, 1.0]]), scene, MATERIAL)[0]
    # red: 200*0.5*1 + 200*1.0*1 = 300, clamped to 255; blue: 100*0.5*0.8 + 100*0.25*0.4096
    assert got == pytest.approx([255.0, 0.0, 40.0 + 10.24])


def test_clamped_to_0_255() -> None:
    dark = one_light((0, 0, 1), (0.0, 0.0, 0.0), (-1000.0, -1000.0, -1000.0))
    bright = one_light((0, 0, 1), (1e6, 1e6, 1e6))
    normal = np.array([[0.0, 0.0, 1.0]])
    assert shade(normal, dark, MATERIAL).tolist() == [[0.0, 0.0, 0.0]]
    assert shade(normal, bright, MATERIAL).tolist() == [[255.0, 255.0, 255.0]]


def test_zero_normal_is_treated_as_facing_the_viewer() -> None:
    scene = one_light((0.6, 0.0, 0.8), (100.0, 200.0, 0.0))
    zero, up = np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]])
    assert np.array_equal(shade(zero, scene, MATERIAL), shade(up, scene, MATERIAL))


def test_scene_from_normalises_and_packs() -> None:
    scene = scene_from([ops.Light("a", (0, 3, 4), (1, 2, 3)), ops.Light("b", (2, 0, 0), (4, 5, 6))],
                       (7, 8, 9))
    assert scene.light_dirs.tolist() == [[0.0, 0.6, 0.8], [1.0, 0.0, 0.0]]
    assert scene.light_colors.tolist() == [[1, 2, 3], [4, 5, 6]]
    assert scene.ambient.tolist() == [7, 8, 9]
    assert scene.lights.tolist() == [[0.0, 0.6, 0.8, 1, 2, 3], [1.0, 0.0, 0.0, 4, 5, 6]]
    assert scene.lights.flags.c_contiguous and scene.lights.dtype == np.float64
    assert scene_from([], (1, 1, 1)).light_dirs.shape == (0, 3)
    assert scene_from([ops.DEFAULT_LIGHT], ops.DEFAULT_AMBIENT).light_dirs[0] == pytest.approx(
        ops.DEFAULT_LIGHT.direction)


def test_material_array_rows_and_columns() -> None:
    m = material_array(ops.Material("m", (0.1, 0.2, 0.3), (0.4, 0.5, 0.6), (0.7, 0.8, 0.9)))
    assert m.shape == (3, 3) and m.dtype == np.float64
    assert m[1].tolist() == [0.4, 0.5, 0.6] and m[:, 2].tolist() == [0.3, 0.6, 0.9]


unit = st.floats(-1, 1)


@given(st.lists(st.tuples(unit, unit, unit), min_size=1, max_size=20))
def test_shade_matches_the_equation_per_normal(normals: list[tuple[float, float, float]]) -> None:
    scene = scene_from([ops.Light("a", (0.2, 0.5, 0.8), (255, 128, 30)),
                        ops.Light("b", (-0.7, 0.1, 0.3), (20, 60, 200))], (40, 50, 60))
    got = shade(np.array(normals), scene, MATERIAL)
    for n, row in zip(normals, got, strict=True):
        length = math.sqrt(sum(v * v for v in n))
        nv = [v / length for v in n] if length > 0 else [0.0, 0.0, 1.0]
        for c in range(3):
            total = scene.ambient[c] * MATERIAL[0, c]
            for light, color in zip(scene.light_dirs, scene.light_colors, strict=True):
                ndl = sum(a * b for a, b in zip(nv, light, strict=True))
                r = [2 * ndl * a - b for a, b in zip(nv, light, strict=True)]
                total += color[c] * MATERIAL[1, c] * max(ndl, 0.0)
                total += color[c] * MATERIAL[2, c] * max(r[2], 0.0) ** 4
            assert row[c] == pytest.approx(min(max(total, 0.0), 255.0), abs=1e-9)


def test_phong_pixel_is_shade_of_its_normal() -> None:
    scene = one_light((0.6, 0.0, 0.8), (100.0, 200.0, 0.0))
    canvas = Canvas(9, 9)
    points = np.array([[0, 0, 0], [8, 0, 0], [0, 8, 0]], dtype=np.float64)
    faces = np.array([[0, 1, 2]], dtype=np.int32)
    fill_phong(canvas, points, faces, np.tile([0.0, 0.0, 3.0], (3, 1)), scene, MATERIAL)
    assert canvas.color[8, 0].tolist() == [81, 124, 9]  # floor(81.96), floor(124.96), 9


# --- Normals -------------------------------------------------------------------------------


def cube() -> tuple[np.ndarray, np.ndarray]:
    """A closed cube [-1, 1]^3, each face a fan of 4 outward triangles around its centre."""
    corners = [(x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    vertices = [*corners]
    faces = []
    for axis in range(3):
        for side in (-1, 1):
            centre = [0, 0, 0]
            centre[axis] = side
            vertices.append(tuple(centre))
            ring = [i for i, c in enumerate(corners) if c[axis] == side]
            u, v = [k for k in range(3) if k != axis]
            ring.sort(key=lambda i: math.atan2(corners[i][v], corners[i][u]))
            for a, b in zip(ring, ring[1:] + ring[:1], strict=True):
                tri = [len(vertices) - 1, a, b]
                p = np.array([vertices[i] for i in tri], dtype=float)
                if np.dot(np.cross(p[1] - p[0], p[2] - p[0]), centre) < 0:
                    tri = [tri[0], b, a]
                faces.append(tri)
    return np.array(vertices, dtype=np.float64), np.array(faces, dtype=np.int32)


def test_cube_vertex_normals() -> None:
    vertices, faces = cube()
    assert faces.shape == (24, 3)
    normals = vertex_normals(vertices, faces)
    corners = vertices[:8]
    assert np.allclose(normals[:8], corners / math.sqrt(3), atol=1e-15)
    assert np.allclose(normals[8:], vertices[8:], atol=1e-15)  # face centres: the face normal


def test_tetrahedron_vertex_normals_point_away_from_the_centre() -> None:
    vertices = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=np.float64)
    faces = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]], dtype=np.int32)
    outward = np.einsum("ij,ij->i", face_normals(vertices[faces]), vertices[faces].mean(axis=1))
    assert np.all(outward > 0)
    assert np.allclose(vertex_normals(vertices, faces), vertices / math.sqrt(3), atol=1e-15)


def test_vertex_normals_are_area_weighted_and_default_up() -> None:
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 4], [0, -1, 0], [9, 9, 9]],
                        dtype=np.float64)
    # Vertex 0: a unit right triangle in z = 0 (normal +z, |cross| 1) and one in x = 0 with
    # |cross| 4 (normal +x): the sum is (4, 0, 1). Vertex 5 belongs to no face.
    faces = np.array([[0, 1, 2], [0, 3, 4]], dtype=np.int32)
    normals = vertex_normals(vertices, faces)
    assert face_normals(vertices[faces]).tolist() == [[0, 0, 1], [4, 0, 0]]
    assert normals[0] == pytest.approx(np.array([4, 0, 1]) / math.sqrt(17))
    assert normals[5].tolist() == [0.0, 0.0, 1.0]
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0)
