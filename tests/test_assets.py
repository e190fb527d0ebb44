"""The files a script draws from are read by their contents on every render: an edited mesh
is drawn as it now is, in the same process, and its frames get new keys."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import moviola
from moviola import assets
from moviola.compiler import compile_file

SMALL = "v 0 0 0\nv 100 0 0\nv 0 100 0\nf 1 2 3\n"
LARGE = "v 0 0 0\nv 400 0 0\nv 0 400 0\nf 1 2 3\n"


def _lit(image: np.ndarray) -> int:
    return int(np.count_nonzero(image.any(axis=2)))


def test_an_edited_mesh_is_drawn_as_it_now_is_in_the_same_process(tmp_path: Path) -> None:
    (tmp_path / "tri.obj").write_text(SMALL)
    script = tmp_path / "m.mdl"
    script.write_text("mesh :tri.obj\n")
    before = _lit(moviola.render_file(script).image)
    (tmp_path / "tri.obj").write_text(LARGE)
    after = _lit(moviola.render_file(script).image)
    fresh = tmp_path / "fresh.obj"
    fresh.write_text(LARGE)
    (tmp_path / "f.mdl").write_text("mesh :fresh.obj\n")
    assert before < after == _lit(moviola.render_file(tmp_path / "f.mdl").image)
    assert abs(before - 100 * 101 / 2) < 200  # the small triangle, then the large one


def test_an_edited_mesh_renders_its_frames_again(tmp_path: Path) -> None:
    (tmp_path / "tri.obj").write_text(SMALL)
    script = tmp_path / "m.mdl"
    script.write_text("frames 2 basename m vary k 0 1 0 1 move 0 0 0 k mesh :tri.obj\n")
    out = tmp_path / "out"
    first = moviola.render_file(script, out)
    small = _lit(first.frames[1])  # read back from its frame file, now
    assert first.reused == [] and moviola.render_file(script, out).reused == [0, 1]
    (tmp_path / "tri.obj").write_text(LARGE)
    again = moviola.render_file(script, out)
    assert again.reused == [] and _lit(again.frames[1]) > small


def test_each_file_is_read_once_and_its_digest_is_of_its_bytes(tmp_path: Path) -> None:
    import hashlib

    (tmp_path / "tri.obj").write_text(SMALL)
    script = tmp_path / "m.mdl"
    script.write_text("mesh :tri.obj\nmove 10 0 0\nmesh :tri.obj\n")
    loaded = assets.load(compile_file(script), None)
    assert list(loaded) == [str(tmp_path / "tri.obj")]
    asset = loaded[str(tmp_path / "tri.obj")]
    assert asset.digest == hashlib.sha256(SMALL.encode()).hexdigest()
    assert asset.mesh.faces.tolist() == [[0, 1, 2]] and not asset.mesh.vertices.flags.writeable
