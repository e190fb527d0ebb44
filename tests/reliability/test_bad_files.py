"""Bad files and paths: missing, unreadable or corrupt meshes and scripts, outputs that cannot be
written, a disk that fills up mid-write — clear errors, the documented exit codes, and nothing
half-written left behind.

The tests run as root, so ``chmod`` cannot make a folder unwritable; instead an output goes
under a regular file (``file/sub``: ENOTDIR) or onto a path that is a folder (EISDIR), and a full
disk is simulated by making the file write raise ENOSPC halfway.
"""

from __future__ import annotations

import errno
import io
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import moviola
from moviola import cli
from moviola.console import echoed
from moviola.output import files, images
from reliability.subprocesses import assert_clean_failure, run_cli

DATA = Path(__file__).resolve().parent.parent / "data"
STILL = "box 0 20 0 10 10 10 save out.png"
ANIMATION = "screen 20 20 frames 3 basename a sphere 10 10 0 5 save still.png"


def script(folder: Path, text: str, name: str = "s.mdl") -> Path:
    path = folder / name
    path.write_text(text)
    return path


def leftovers(folder: Path) -> list[Path]:
    return sorted(folder.rglob("*.part"))


@pytest.mark.parametrize("mesh, message", [
    ("nothere", "mesh file 'nothere' not found"),
    ("corrupt.ply", "corrupt or unreadable PLY file"),
    ("corrupt.off", "corrupt or unreadable OFF file"),
    ("not_a_mesh.stl", "not_a_mesh.stl"),
    ("bad_index.obj", "bad_index.obj: corrupt or unreadable OBJ file"),
    ("empty.obj", "the mesh is empty"),
    ("points_only.obj", "points_only.obj"),
    ("folder.obj", "folder.obj"),
    ("dangling.obj", "mesh file 'dangling.obj' not found"),
])
def test_bad_meshes_are_errors_at_the_mesh_command(tmp_path: Path, mesh: str,
                                                    message: str) -> None:
    for name in ("corrupt.ply", "corrupt.off", "not_a_mesh.stl", "bad_index.obj", "empty.obj",
                 "points_only.obj"):
        shutil.copy(DATA / name, tmp_path / name)
    (tmp_path / "folder.obj").mkdir()
    (tmp_path / "dangling.obj").symlink_to(tmp_path / "gone" / "x.obj")
    path = script(tmp_path, f"box 0 20 0 10 10 10\nmesh :{mesh}\nsave out.png\n")
    out = run_cli("render", path, "-o", tmp_path / "out")
    assert_clean_failure(out, cli.EXIT_DATAERR)
    assert f"{path}:2:" in out.stderr and message in out.stderr, out.stderr
    assert not (tmp_path / "out").exists()  # checked before anything is drawn


def test_missing_and_unreadable_scripts(tmp_path: Path) -> None:
    (tmp_path / "folder.mdl").mkdir()
    (tmp_path / "dangling.mdl").symlink_to(tmp_path / "gone.mdl")
    for name in ("nope.mdl", "folder.mdl", "dangling.mdl"):
        for command in ("render", "check"):
            out = run_cli(command, tmp_path / name)
            assert_clean_failure(out, cli.EXIT_NOINPUT)
            assert echoed(tmp_path / name) in out.stderr  # named (80 characters at most)


def test_a_script_that_is_not_utf8_is_an_error_at_its_line_and_column(tmp_path: Path) -> None:
    path = tmp_path / "latin1.mdl"
    path.write_bytes("box 0 20 0 10 10 10\n// caf\xe9\nsave out.png\n".encode("latin-1"))
    out = run_cli("render", path, "-o", tmp_path)
    assert_clean_failure(out, cli.EXIT_DATAERR)
    assert f"{echoed(path)}:2:7: error: the file is not UTF-8 text" in out.stderr, out.stderr


@pytest.mark.parametrize("output", ["blocker/sub", "blocker"])
def test_output_folder_under_a_regular_file(tmp_path: Path, output: str) -> None:
    (tmp_path / "blocker").write_text("a regular file")
    path = script(tmp_path, STILL)
    out = run_cli("render", path, "-o", tmp_path / output)
    assert_clean_failure(out, cli.EXIT_CANTCREAT)
    assert f"{echoed(tmp_path / 'blocker')} is a file, not a folder" in out.stderr
    assert (tmp_path / "blocker").read_text() == "a regular file"


def test_saving_onto_a_folder_names_the_file_and_leaves_no_temp(tmp_path: Path) -> None:
    (tmp_path / "out" / "out.png").mkdir(parents=True)
    out = run_cli("render", script(tmp_path, STILL), "-o", tmp_path / "out")
    assert_clean_failure(out, cli.EXIT_CANTCREAT)
    assert out.stderr.splitlines()[0].endswith(f": {echoed(tmp_path / 'out' / 'out.png')}"), (
        out.stderr)
    assert leftovers(tmp_path) == []


class FullDisk(io.RawIOBase):
    """A file that takes ``room`` bytes and then fails with ENOSPC, as a full disk does."""

    def __init__(self, real: io.BufferedWriter, room: int) -> None:
        self.real, self.room = real, room

    def writable(self) -> bool:
        return True

    def write(self, data: object) -> int:
        chunk = bytes(data)[: self.room]  # type: ignore[call-overload]
        self.real.write(chunk)
        self.room -= len(chunk)
        if self.room <= 0:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return len(chunk)

    def fileno(self) -> int:
        return self.real.fileno()

    def close(self) -> None:
        self.real.close()
        super().close()


@pytest.fixture
def full_disk(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every file ``atomic_open`` opens fills up after 100 bytes."""
    real_fdopen = os.fdopen

    def fdopen(fd: int, mode: str = "r", *args: object, **kw: object) -> object:
        handle = real_fdopen(fd, mode, *args, **kw)  # type: ignore[call-overload]
        return FullDisk(handle, 100) if "w" in mode else handle

    monkeypatch.setattr(files.os, "fdopen", fdopen)


@pytest.mark.usefixtures("full_disk")
def test_disk_full_mid_write_keeps_the_old_file_and_leaves_no_temp(tmp_path: Path) -> None:
    target = tmp_path / "out.png"
    target.write_bytes(b"the previous render")
    with pytest.raises(OSError) as caught, files.atomic_open(target) as fh:
        fh.write(b"x" * 1000)
    assert caught.value.errno == errno.ENOSPC and caught.value.filename == str(target)
    assert target.read_bytes() == b"the previous render"
    assert leftovers(tmp_path) == []


@pytest.mark.usefixtures("full_disk")
def test_disk_full_through_the_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = script(tmp_path, STILL)
    code = cli.main(["render", str(path), "-o", str(tmp_path / "out"), "--no-color"])
    err = capsys.readouterr().err
    assert code == cli.EXIT_CANTCREAT, err
    assert "cannot write output: No space left on device" in err
    assert echoed(tmp_path / "out" / "out.png") in err and "Traceback" not in err
    assert not (tmp_path / "out" / "out.png").exists() and leftovers(tmp_path) == []


def test_disk_full_on_the_gif_keeps_every_frame(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    real = files.atomic_open

    def gif_fails(path: str | Path, *args: int, **kwargs: Path | None) -> object:
        if str(path).endswith(".gif"):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        return real(path, *args, **kwargs)

    monkeypatch.setattr(files, "atomic_open", gif_fails)
    path = script(tmp_path, ANIMATION)
    code = cli.main(["render", str(path), "-o", str(tmp_path), "--workers", "1", "--no-color"])
    assert code == cli.EXIT_CANTCREAT, capsys.readouterr().err
    frames = sorted((tmp_path / "anim").glob("*.png"))
    assert [p.name for p in frames] == ["a000.png", "a001.png", "a002.png"]
    for frame in frames:
        with Image.open(frame) as im:
            im.load()
    assert not (tmp_path / "a.gif").exists() and leftovers(tmp_path) == []


def test_outputs_are_ordinary_files(tmp_path: Path) -> None:
    """mkstemp makes 0600 files; a render's outputs get the mode open() would give them."""
    old = os.umask(0o022)
    try:
        path = images.write_image(np.array([[[1, 2, 3]]], np.uint8), tmp_path / "a.png")
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o644


def test_the_api_without_an_output_folder_writes_nothing(tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    moviola.render_source(ANIMATION + " display", steps=8)
    moviola.render_source(STILL, steps=8)
    assert list(tmp_path.iterdir()) == []
