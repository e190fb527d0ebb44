"""The mesh cache: a large mesh file read a second time gives exactly the arrays its bytes
read as, from an entry found by their digest; an entry is never trusted (a broken one is
read again and rewritten), lives only in a folder private to the user, and ``off`` turns the
cache off."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from moviola import assets, mesh_cache
from moviola.geometry.meshes import MeshError, read_model
from moviola.mesh_cache import MeshCache


def _grid_obj(n: int, materials: bool = False) -> str:
    """An ``n`` x ``n`` grid of quads (two triangles each), with texture coordinates and two
    materials on alternate rows if ``materials``."""
    lines = ["mtllib look.mtl"] if materials else []
    lines += [f"v {x} {y} {(x * y) % 7}" for y in range(n + 1) for x in range(n + 1)]
    lines += [f"vt {x / n} {y / n}" for y in range(n + 1) for x in range(n + 1)]
    for y in range(n):
        if materials:
            lines.append(f"usemtl {'red' if y % 2 else 'blue'}")
        for x in range(n):
            a = y * (n + 1) + x + 1
            corners = (a, a + 1, a + n + 2, a + n + 1)
            lines.append("f " + " ".join(f"{c}/{c}" for c in corners))
    return "\n".join(lines) + "\n"


def _same(got: assets.Asset, want: assets.Asset) -> None:
    assert got.digest == want.digest
    assert got.mesh is not None and want.mesh is not None
    np.testing.assert_array_equal(got.mesh.vertices, want.mesh.vertices)
    np.testing.assert_array_equal(got.mesh.faces, want.mesh.faces)
    assert got.mesh.faces.dtype == want.mesh.faces.dtype == np.int32
    assert not got.mesh.vertices.flags.writeable and not got.mesh.faces.flags.writeable
    assert (got.skin is None) == (want.skin is None)
    if got.skin is not None and want.skin is not None:
        np.testing.assert_array_equal(got.skin.face_group, want.skin.face_group)
        np.testing.assert_array_equal(got.skin.uv, want.skin.uv)
        assert [(g.name, g.color, g.texture) for g in got.skin.groups] == [
            (g.name, g.color, g.texture) for g in want.skin.groups]
    assert got.notes == want.notes


@pytest.fixture
def small_files_cached(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every file goes through the cache, however small (the tests' files are)."""
    monkeypatch.setattr(assets, "MIN_BYTES", 0)


def _load(path: Path, cache: MeshCache | None) -> assets.Asset:
    return assets.Loader(None, 1 << 24, None, cache).mesh(str(path))


@settings(max_examples=15, deadline=None)
@given(st.integers(1, 12), st.booleans(), st.sampled_from([".obj", ".ply", ".stl", ".off"]))
def test_a_second_load_gives_the_arrays_a_first_read_gives(
        tmp_path_factory: pytest.TempPathFactory, n: int, materials: bool, suffix: str) -> None:
    folder = tmp_path_factory.mktemp("mesh")
    path = folder / "grid.obj"
    path.write_text(_grid_obj(n, materials))
    (folder / "look.mtl").write_text("newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n")
    if suffix != ".obj":  # the same triangles in another format, written by trimesh
        import trimesh

        _, mesh, _ = read_model(path)
        path = folder / f"grid{suffix}"
        trimesh.Trimesh(mesh.vertices, mesh.faces, process=False).export(path)
    cache = MeshCache(folder / "cache")
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(assets, "MIN_BYTES", 0)
        uncached = _load(path, None)
        first, second = _load(path, cache), _load(path, cache)
    assert len(list((folder / "cache").iterdir())) == 1
    _same(first, uncached)
    _same(second, uncached)


def test_an_edited_file_is_read_again(tmp_path: Path, small_files_cached: None) -> None:
    path = tmp_path / "grid.obj"
    cache = MeshCache(tmp_path / "cache")
    path.write_text(_grid_obj(2))
    assert len(_load(path, cache).mesh.faces) == 8  # type: ignore[union-attr]
    path.write_text(_grid_obj(3))
    assert len(_load(path, cache).mesh.faces) == 18  # type: ignore[union-attr]
    assert len(list((tmp_path / "cache").iterdir())) == 2


def _entry(tmp_path: Path) -> Path:
    (entry,) = (tmp_path / "cache").iterdir()
    return entry


@pytest.mark.parametrize("damage", ["truncated", "garbage", "empty", "nan", "index",
                                    "another file's", "a longer count"])
def test_a_broken_entry_is_ignored_and_written_again(tmp_path: Path, small_files_cached: None,
                                                     damage: str) -> None:
    path = tmp_path / "grid.obj"
    path.write_text(_grid_obj(3))
    cache = MeshCache(tmp_path / "cache")
    want = _load(path, None)
    _load(path, cache)
    entry = _entry(tmp_path)
    data = entry.read_bytes()
    head_end = data.index(b"\n", data.index(b"\n") + 1) + 1
    if damage == "truncated":
        data = data[:-5]
    elif damage == "garbage":
        data = os.urandom(len(data))
    elif damage == "empty":
        data = b""
    elif damage == "nan":  # the first vertex's x
        data = data[:head_end] + np.float64("nan").tobytes() + data[head_end + 8:]
    elif damage == "index":  # the first face's first corner, past the last vertex
        faces_at = head_end + 16 * 8 * 3
        data = data[:faces_at] + np.int32(10_000).tobytes() + data[faces_at + 4:]
    elif damage == "another file's":
        data = data.replace(entry.stem[:10].encode(), b"0" * 10, 1)
    else:
        data = data.replace(b'"faces": 18', b'"faces": 19', 1)
    entry.write_bytes(data)
    _same(_load(path, cache), want)
    assert _entry(tmp_path).read_bytes() != data  # written again, whole
    _same(_load(path, cache), want)


def test_a_folder_others_may_use_is_not_used(tmp_path: Path, small_files_cached: None) -> None:
    path = tmp_path / "grid.obj"
    path.write_text(_grid_obj(2))
    folder = tmp_path / "cache"
    folder.mkdir(mode=0o755)
    folder.chmod(0o755)
    _load(path, MeshCache(folder))
    assert list(folder.iterdir()) == []
    link = tmp_path / "link"
    link.symlink_to(folder)
    folder.chmod(0o700)
    _load(path, MeshCache(link))
    assert list(folder.iterdir()) == []


def test_a_new_folder_is_made_private(tmp_path: Path, small_files_cached: None) -> None:
    path = tmp_path / "grid.obj"
    path.write_text(_grid_obj(2))
    _load(path, MeshCache(tmp_path / "a" / "cache"))
    assert (tmp_path / "a" / "cache").stat().st_mode & 0o777 == 0o700
    assert _entry(tmp_path / "a").stat().st_mode & 0o077 == 0


def test_a_small_file_is_not_kept(tmp_path: Path) -> None:
    path = tmp_path / "grid.obj"
    path.write_text(_grid_obj(2))
    _load(path, MeshCache(tmp_path / "cache"))
    assert not (tmp_path / "cache").exists()


def test_the_limit_holds_for_a_cached_mesh(tmp_path: Path, small_files_cached: None) -> None:
    path = tmp_path / "grid.obj"
    path.write_text(_grid_obj(3))
    cache = MeshCache(tmp_path / "cache")
    _load(path, cache)
    with pytest.raises(MeshError, match="18 triangles is more than the limit of 10"):
        assets.Loader(10, 1 << 24, None, cache).mesh(str(path))


def test_where_the_environment_puts_it(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("MOVIOLA_MESH_CACHE", "off")
    assert MeshCache.from_environment() is None
    monkeypatch.setenv("MOVIOLA_MESH_CACHE", str(tmp_path / "here"))
    assert MeshCache.from_environment() == MeshCache(tmp_path / "here")
    monkeypatch.delenv("MOVIOLA_MESH_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert MeshCache.from_environment() == MeshCache(tmp_path / "xdg" / "moviola" / "meshes")
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert MeshCache.from_environment() == MeshCache(Path.home() / ".cache" / "moviola" /
                                                     "meshes")
    assert mesh_cache.MIN_BYTES == 1 << 20
