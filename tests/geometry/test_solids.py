"""Solids: counts, closedness, outward winding, MDL placement, smooth normals, caching."""

from __future__ import annotations

import typing
from collections import Counter

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from moviola.geometry import solids
from moviola.geometry.solids import TriMesh, box, cone, cylinder, pyramid, sphere, torus
from moviola.geometry.transforms import rotate, translate

num = st.floats(-500, 500, allow_nan=False)
vec3 = st.tuples(num, num, num)
size = st.floats(0.5, 300)
steps_st = st.integers(3, 24)


def face_normals(mesh: TriMesh) -> np.ndarray:
    """Unnormalised ``(F, 3)``: (p1 − p0) × (p2 − p0)."""
    tris = mesh.triangles()
    return np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])


def weld(mesh: TriMesh) -> np.ndarray:
    """Faces re-indexed so vertices at the same position (to 1e-9 relative) share an index."""
    scale = max(1.0, float(np.abs(mesh.vertices).max()))
    keys = np.round(mesh.vertices / scale, 9)
    _, inverse = np.unique(keys, axis=0, return_inverse=True)
    return inverse.reshape(-1)[mesh.faces]


def assert_closed(faces: np.ndarray) -> None:
    """Every undirected edge is used by exactly two faces, once in each direction."""
    directed = Counter()
    for f in faces.tolist():
        for k in range(3):
            directed[(f[k], f[(k + 1) % 3])] += 1
    assert all(n == 1 for n in directed.values()), "an edge is used twice in one direction"
    assert all((b, a) in directed for a, b in directed), "an edge has no opposite partner"


def assert_outward_convex(mesh: TriMesh, inside: np.ndarray) -> None:
    """Each face plane has the interior point strictly behind it."""
    n = face_normals(mesh)
    lengths = np.linalg.norm(n, axis=1)
    assert np.all(lengths > 0), "degenerate triangle"
    offset = mesh.triangles().mean(axis=1) - inside
    assert np.all(np.einsum("ij,ij->i", n / lengths[:, None], offset) > 0)


def assert_bbox(mesh: TriMesh, lo: list[float], hi: list[float], tol: float = 1e-9) -> None:
    np.testing.assert_allclose(mesh.vertices.min(axis=0), lo, atol=tol * (1 + np.abs(lo).max()))
    np.testing.assert_allclose(mesh.vertices.max(axis=0), hi, atol=tol * (1 + np.abs(hi).max()))


def test_trimesh_shapes_and_validation() -> None:
    mesh = TriMesh(np.zeros((3, 3)), np.array([[0, 1, 2]]))
    assert mesh.faces.dtype == np.int32
    assert mesh.triangles().shape == (1, 3, 3)
    with pytest.raises(ValueError):
        TriMesh(np.zeros((3, 2)), np.array([[0, 1, 2]]))
    with pytest.raises(ValueError):
        TriMesh(np.zeros((3, 3)), np.array([[0, 1, 3]]))


def test_trimesh_transformed_moves_vertices_only() -> None:
    mesh = box((0, 0, 0), (1, 1, 1))
    moved = mesh.transformed(translate(10, 0, 0) @ rotate("z", 90))
    assert moved.faces is mesh.faces
    # The box spans y in [-1, 0]; rotating z by 90° maps (x, y) to (-y, x): x' in [0, 1].
    np.testing.assert_allclose([moved.vertices[:, 0].min(), moved.vertices[:, 0].max()], [10, 11])
    np.testing.assert_allclose(moved.triangles(), moved.vertices[mesh.faces])


# --- sphere ---------------------------------------------------------------------------------


def test_sphere_counts_at_default_steps() -> None:
    mesh = sphere((0, 0, 0), 1)
    assert mesh.faces.shape == (19_800, 3)
    assert mesh.vertices.shape == (2 + 99 * 100, 3)


@given(vec3, size, steps_st)
def test_sphere_closed_outward_and_placed(c: tuple[float, float, float], r: float,
                                          steps: int) -> None:
    mesh = sphere(c, r, steps)
    assert len(mesh.faces) == steps * (2 * steps - 2)
    assert_closed(mesh.faces)  # closed without welding: one vertex per pole, welded seam
    assert_outward_convex(mesh, np.array(c))
    np.testing.assert_allclose(np.linalg.norm(mesh.vertices - c, axis=1), r, rtol=1e-9)
    # Poles at x ± r, exactly on the x axis through the centre.
    np.testing.assert_allclose(mesh.vertices[0], [c[0] + r, c[1], c[2]], rtol=1e-12)
    np.testing.assert_allclose(mesh.vertices[-1], [c[0] - r, c[1], c[2]], rtol=1e-12)
    assert mesh.vertices[:, 0].max() == mesh.vertices[0, 0]


def test_sphere_vertex_normals_are_smooth_everywhere() -> None:
    mesh = sphere((5, -3, 2), 10, 40)
    n = face_normals(mesh)
    vertex_n = np.zeros_like(mesh.vertices)
    for k in range(3):
        np.add.at(vertex_n, mesh.faces[:, k], n)
    vertex_n /= np.linalg.norm(vertex_n, axis=1)[:, None]
    radial = (mesh.vertices - [5, -3, 2]) / 10
    assert np.all(np.einsum("ij,ij->i", vertex_n, radial) > 0.995)  # seam and poles included


def test_sphere_negative_radius_is_still_outward() -> None:
    mesh = sphere((0, 0, 0), -20, 8)
    assert_outward_convex(mesh, np.zeros(3))


# --- torus ----------------------------------------------------------------------------------


@given(vec3, st.floats(0.5, 40), st.floats(50, 200), steps_st)
def test_torus_closed_outward_and_extents(c: tuple[float, float, float], tube: float,
                                          ring: float, steps: int) -> None:
    mesh = torus(c, tube, ring, steps)
    assert len(mesh.faces) == 2 * steps * steps
    assert len(mesh.vertices) == steps * steps
    assert_closed(mesh.faces)
    # Each ring step is a convex slab of tube between two cross-sections; the mean of the
    # centres of the cross-sections through a face's vertices is strictly inside that slab.
    local = mesh.vertices - c
    radial = local * [1, 0, 1]
    core = ring * radial / np.linalg.norm(radial, axis=1)[:, None]
    inside = core[mesh.faces].mean(axis=1)
    centroid = local[mesh.faces].mean(axis=1)
    n = face_normals(mesh)
    assert np.all(np.einsum("ij,ij->i", n, centroid - inside) > 0)
    rr = ring + tube
    lo, hi = np.array(c) - [rr, tube, rr], np.array(c) + [rr, tube, rr]
    assert np.all(mesh.vertices >= lo - 1e-9 * (1 + abs(lo).max()))
    assert np.all(mesh.vertices <= hi + 1e-9 * (1 + abs(hi).max()))


def test_torus_extents_literal_and_ring_in_xz() -> None:
    mesh = torus((0, 0, 0), 10, 100, 8)  # 8 steps hits φ, θ = 0, 90°, …: extremes exactly
    assert_bbox(mesh, [-110, -10, -110], [110, 10, 110])
    # Seen edge-on from +z: the untransformed torus is only 2r tall.
    assert np.ptp(mesh.vertices[:, 1]) == pytest.approx(20)


def test_torus_negative_radii_keep_shape_and_winding() -> None:
    a, b = torus((0, 0, 0), -10, -100, 12), torus((0, 0, 0), 10, 100, 12)
    np.testing.assert_allclose(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.faces, b.faces)


# --- box, pyramid ---------------------------------------------------------------------------


def test_box_literal_mdl_corner_semantics() -> None:
    mesh = box((10, 20, 30), (4, 5, 6))
    assert mesh.faces.shape == (12, 3)
    assert mesh.vertices.shape == (24, 3)
    assert len(np.unique(mesh.faces)) == 24  # no vertex shared between faces
    assert_bbox(mesh, [10, 15, 24], [14, 20, 30])
    assert_outward_convex(mesh, np.array([12, 17.5, 27]))
    assert_closed(weld(mesh))


@given(vec3, st.tuples(size, size, size))
def test_box_random(corner: tuple[float, float, float], dims: tuple[float, float, float]) -> None:
    mesh = box(corner, dims)
    w, h, d = dims
    inside = np.array(corner) + [w / 2, -h / 2, -d / 2]
    assert_outward_convex(mesh, inside)
    assert_closed(weld(mesh))


def test_box_negative_size_is_still_outward() -> None:
    mesh = box((0, 0, 0), (-4, 5, 6))
    assert_bbox(mesh, [-4, -5, -6], [0, 0, 0])
    assert_outward_convex(mesh, np.array([-2, -2.5, -3]))


def test_box_front_face_is_counter_clockwise_from_viewer() -> None:
    # Exactly two triangles face +z (the front), as the MDL culling rule needs.
    n = face_normals(box((0, 0, 0), (1, 1, 1)))
    assert int((n[:, 2] > 0).sum()) == 2


def test_pyramid_literal() -> None:
    mesh = pyramid((0, 0, 0), 10, 20)
    assert mesh.faces.shape == (6, 3)
    assert mesh.vertices.shape == (16, 3)
    assert_bbox(mesh, [-5, 0, -5], [5, 20, 5])
    assert_outward_convex(mesh, np.array([0, 5, 0]))
    assert_closed(weld(mesh))
    bottom = face_normals(mesh)[-2:]
    assert np.all(bottom[:, 1] < 0) and np.allclose(bottom[:, [0, 2]], 0)


@given(vec3, size, size)
def test_pyramid_random(base: tuple[float, float, float], side: float, height: float) -> None:
    mesh = pyramid(base, side, height)
    assert_outward_convex(mesh, np.array(base) + [0, height / 4, 0])
    assert_closed(weld(mesh))


# --- cylinder, cone -------------------------------------------------------------------------


@given(vec3, size, size, steps_st)
def test_cylinder_random(base: tuple[float, float, float], r: float, h: float,
                         steps: int) -> None:
    mesh = cylinder(base, r, h, steps)
    assert len(mesh.faces) == 4 * steps
    assert len(mesh.vertices) == 4 * steps + 2
    assert_outward_convex(mesh, np.array(base) + [0, h / 2, 0])
    assert_closed(weld(mesh))
    b = np.array(base)
    assert mesh.vertices[:, 1].min() == pytest.approx(b[1])
    assert mesh.vertices[:, 1].max() == pytest.approx(b[1] + h)
    radial = np.hypot(mesh.vertices[:, 0] - b[0], mesh.vertices[:, 2] - b[2])
    assert radial.max() == pytest.approx(r)


def test_cylinder_side_smooth_caps_hard() -> None:
    steps = 10
    mesh = cylinder((0, 0, 0), 1, 2, steps)
    side, caps = mesh.faces[: 2 * steps], mesh.faces[2 * steps:]
    assert not set(side.ravel().tolist()) & set(caps.ravel().tolist())
    assert_closed(weld(mesh))


@given(vec3, size, size, steps_st)
def test_cone_random(base: tuple[float, float, float], r: float, h: float, steps: int) -> None:
    mesh = cone(base, r, h, steps)
    assert len(mesh.faces) == 2 * steps
    assert_outward_convex(mesh, np.array(base) + [0, h / 4, 0])
    assert_closed(weld(mesh))
    apex = mesh.vertices[mesh.vertices[:, 1].argmax()]
    np.testing.assert_allclose(apex, np.array(base) + [0, h, 0], atol=1e-9 * (1 + abs(apex).max()))


def test_cone_negative_height_points_down_and_stays_outward() -> None:
    mesh = cone((0, 0, 0), 5, -10, 12)
    assert mesh.vertices[:, 1].min() == -10
    assert_outward_convex(mesh, np.array([0, -2.5, 0]))


@pytest.mark.parametrize("steps", [0, 2, 7.5])
def test_bad_steps_rejected(steps: float) -> None:
    with pytest.raises(ValueError):
        sphere((0, 0, 0), 1, steps)  # type: ignore[arg-type]


# --- shared meshes --------------------------------------------------------------------------


def test_unit_tessellation_read_only() -> None:
    v1, f1 = solids._unit_sphere(12)
    assert not v1.flags.writeable and not f1.flags.writeable
    with pytest.raises(ValueError):
        v1[0, 0] = 3.0


def test_callers_cannot_mutate_what_another_mesh_shares() -> None:
    first = sphere((0, 0, 0), 2, 12)
    before = first.vertices.copy()
    first.vertices[:] = 99.0  # the caller's own copy
    with pytest.raises(ValueError):
        first.faces[0, 0] = 1  # read-only: the interpreter shares a solid between frames
    again = sphere((0, 0, 0), 2, 12)
    np.testing.assert_array_equal(again.vertices, before)
    np.testing.assert_array_equal(again.faces, solids._unit_sphere(12)[1])
    for make in (lambda: torus((0, 0, 0), 1, 5, 12), lambda: cylinder((0, 0, 0), 1, 2, 12),
                 lambda: cone((0, 0, 0), 1, 2, 12), lambda: box((0, 0, 0), (1, 2, 3)),
                 lambda: pyramid((0, 0, 0), 1, 2)):
        a, b = make(), make()
        assert a.vertices is not b.vertices
        np.testing.assert_array_equal(a.vertices, b.vertices)
        np.testing.assert_array_equal(a.faces, b.faces)
        assert not a.faces.flags.writeable


# --- the registry (the flat numbers of an ops.Solid) ------------------------------------------


@pytest.mark.parametrize(("kind", "numbers", "direct"), [
    ("sphere", (1, 2, 3, 4), lambda: sphere((1, 2, 3), 4, 10)),
    ("torus", (1, 2, 3, 4, 5), lambda: torus((1, 2, 3), 4, 5, 10)),
    ("box", (1, 2, 3, 4, 5, 6), lambda: box((1, 2, 3), (4, 5, 6))),
    ("cylinder", (1, 2, 3, 4, 5), lambda: cylinder((1, 2, 3), 4, 5, 10)),
    ("cone", (1, 2, 3, 4, 5), lambda: cone((1, 2, 3), 4, 5, 10)),
    ("pyramid", (1, 2, 3, 4, 5), lambda: pyramid((1, 2, 3), 4, 5)),
])
def test_the_registry_unpacks_the_numbers_in_mdl_order(kind: str, numbers: tuple[float, ...],
                                                        direct: typing.Any) -> None:
    made, expected = solids.SOLIDS[kind].mesh(numbers, 10), direct()
    np.testing.assert_array_equal(made.vertices, expected.vertices)
    np.testing.assert_array_equal(made.faces, expected.faces)


def test_the_registry_checks_the_count_and_the_parameters() -> None:
    with pytest.raises(ValueError, match="sphere takes 4 numbers, got 3"):
        solids.SOLIDS["sphere"].mesh((1, 2, 3), 10)
    with pytest.raises(TypeError, match="does not fit"):
        solids.solid("disc", center="x y z", radius="r")(
            lambda centre, radius: box(centre, (1, 1, 1)))
    with pytest.raises(TypeError, match="does not fit"):  # a kind is registered once
        solids.solid("box", corner="x y z", size="w h d")(box)
    assert "disc" not in solids.SOLIDS
