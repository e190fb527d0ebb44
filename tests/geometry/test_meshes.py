"""Mesh files: the four formats, fanning of polygons, winding kept, and every error path."""

from __future__ import annotations

import shutil
import struct
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from moviola.geometry.meshes import MeshError, load_mesh
from moviola.geometry.solids import TriMesh

DATA = Path(__file__).resolve().parent.parent / "data"
TETRA_FILES = ["tetrahedron.obj", "tetrahedron.ply", "tetrahedron.stl"]  # OFF: square_pyramid


def normals(mesh: TriMesh) -> np.ndarray:
    tris = mesh.triangles()
    return np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])


def canonical_triangles(mesh: TriMesh) -> set[tuple[tuple[float, ...], ...]]:
    """Triangles as point tuples, rotated to start at their smallest point (winding kept)."""
    out = set()
    for tri in mesh.triangles().tolist():
        k = tri.index(min(tri))
        out.add(tuple(tuple(p) for p in tri[k:] + tri[:k]))
    return out


def assert_closed_outward(mesh: TriMesh) -> None:
    edges = [(f[k], f[(k + 1) % 3]) for f in mesh.faces.tolist() for k in range(3)]
    assert len(set(edges)) == len(edges)
    assert all((b, a) in set(edges) for a, b in edges)
    centre = mesh.vertices.mean(axis=0)
    offset = mesh.triangles().mean(axis=1) - centre
    assert np.all(np.einsum("ij,ij->i", normals(mesh), offset) > 0)


@pytest.mark.parametrize("name", TETRA_FILES)
def test_tetrahedron_in_every_format(name: str) -> None:
    mesh = load_mesh(DATA / name)
    assert mesh.vertices.shape == (4, 3) and mesh.vertices.dtype == np.float64
    assert mesh.faces.shape == (4, 3) and mesh.faces.dtype == np.int32
    assert_closed_outward(mesh)  # STL corners welded into shared vertices
    assert canonical_triangles(mesh) == canonical_triangles(load_mesh(DATA / "tetrahedron.obj"))


def test_obj_keeps_file_order_and_winding() -> None:
    mesh = load_mesh(str(DATA / "tetrahedron.obj"))
    np.testing.assert_array_equal(mesh.vertices, [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    np.testing.assert_array_equal(mesh.faces, [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def test_quad_and_pentagon_are_fanned() -> None:
    mesh = load_mesh(DATA / "quad.obj")
    assert len(mesh.faces) == 2 + 3
    n = normals(mesh)
    assert np.all(n[:, 2] > 0) and np.allclose(n[:, :2], 0)  # winding of the polygons kept
    def cross(u: tuple[int, int], v: tuple[int, int]) -> int:  # z of the 2-D cross product
        return u[0] * v[1] - u[1] * v[0]

    pentagon_area = 0.5 * abs(cross((2, 0), (3, 1)) + cross((3, 1), (1, 2))
                              + cross((1, 2), (-1, 1)))
    assert 0.5 * n[:, 2].sum() == pytest.approx(1 + pentagon_area)
    assert set(mesh.faces[:2].ravel().tolist()) == {0, 1, 2, 3}


def test_off_with_a_quad_face() -> None:
    mesh = load_mesh(DATA / "square_pyramid.off")
    assert mesh.faces.shape == (6, 3)
    assert_closed_outward(mesh)


def test_loaded_arrays_are_read_only() -> None:
    mesh = load_mesh(DATA / "tetrahedron.ply")
    with pytest.raises(ValueError):
        mesh.vertices[0, 0] = 5.0
    with pytest.raises(ValueError):
        mesh.faces[0, 0] = 1


def test_binary_stl_and_uppercase_extension(tmp_path: Path) -> None:
    tris = load_mesh(DATA / "tetrahedron.obj").triangles()
    body = b"".join(struct.pack("<12fH", 0, 0, 0, *t.ravel().tolist(), 0) for t in tris)
    path = tmp_path / "TET.STL"
    path.write_bytes(b"\0" * 80 + struct.pack("<I", len(tris)) + body)
    mesh = load_mesh(path)
    assert mesh.vertices.shape == (4, 3)
    assert_closed_outward(mesh)
    shutil.copy(DATA / "quad.obj", tmp_path / "QUAD.OBJ")
    assert len(load_mesh(tmp_path / "QUAD.OBJ").faces) == 5


def test_max_triangles() -> None:
    assert len(load_mesh(DATA / "tetrahedron.obj", max_triangles=4).faces) == 4
    with pytest.raises(MeshError, match="more than the limit of 3"):
        load_mesh(DATA / "tetrahedron.obj", max_triangles=3)


@pytest.mark.parametrize(("name", "message"), [
    ("missing.obj", "file not found"),
    ("corrupt.ply", "corrupt or unreadable PLY"),
    ("corrupt.off", "corrupt or unreadable OFF"),
    ("bad_index.obj", "OBJ"),
    ("empty.obj", "empty"),
    ("points_only.obj", "empty"),
    ("not_a_mesh.stl", "empty"),
    ("tetrahedron.gltf", "unsupported mesh format"),
    ("tetrahedron", "no extension"),
])
def test_errors_are_one_line_mesh_errors(name: str, message: str) -> None:
    with pytest.raises(MeshError, match=message) as info:
        load_mesh(DATA / name)
    text = str(info.value)
    assert "\n" not in text and name in text


def test_folder_and_non_finite_coordinates(tmp_path: Path) -> None:
    (tmp_path / "models.obj").mkdir()
    with pytest.raises(MeshError, match="folder"):
        load_mesh(tmp_path / "models.obj")
    path = tmp_path / "nan.obj"
    path.write_text("v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(MeshError, match="finite"):
        load_mesh(path)


@settings(max_examples=60)
@given(st.binary(max_size=400), st.sampled_from([".obj", ".stl", ".ply", ".off"]))
def test_arbitrary_bytes_never_leak_a_trimesh_exception(data: bytes, suffix: str) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"fuzz{suffix}"
        path.write_bytes(data)
        try:
            mesh = load_mesh(path)
        except MeshError as exc:
            assert "\n" not in str(exc)
        else:
            assert mesh.faces.shape[1] == 3 and len(mesh.faces) > 0


@settings(max_examples=60)
@given(st.sampled_from(["ply\nformat ascii 1.0\nelement vertex 3\n", "OFF\n3 1 0\n", "v 1 2\n",
                        "solid s\nfacet normal 0 0 1\nouter loop\n", "f 1 2 3\nv 0 0 0\n"]),
       st.text(alphabet="0123456789 .-+eE\nfv/#", max_size=200),
       st.sampled_from([".obj", ".stl", ".ply", ".off"]))
def test_almost_valid_text_never_leaks_a_trimesh_exception(head: str, tail: str,
                                                           suffix: str) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"fuzz{suffix}"
        path.write_text(head + tail)
        try:
            mesh = load_mesh(path)
        except MeshError as exc:
            assert "\n" not in str(exc)
        else:
            assert np.all(np.isfinite(mesh.vertices))
            assert mesh.faces.min() >= 0 and mesh.faces.max() < len(mesh.vertices)
