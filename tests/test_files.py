"""Atomic writes: a file is replaced whole or not at all, with the mode ``open()`` would give it,
and the process umask is never read (reading it means setting it: a race between threads)."""

from __future__ import annotations

import os
import stat
from collections.abc import Iterator
from pathlib import Path

import pytest

from moviola.compiler import compile_source
from moviola.output import files
from moviola.settings import RenderSettings
from run_job import render

ANIMATION = ("screen 12 10 frames 5 basename a vary k 0 4 0 1 move 2 0 0 k "
             "sphere 5 5 0 3 save s.ppm")


@pytest.fixture
def umask_027(monkeypatch: pytest.MonkeyPatch) -> Iterator[int]:
    """The process umask is 027 for the test, and any call of ``os.umask`` fails it."""
    real = os.umask
    old = real(0o027)

    def no_umask(mask: int) -> int:
        raise AssertionError(f"os.umask({mask:#o}) called: it changes the process umask")

    monkeypatch.setattr(os, "umask", no_umask)
    yield 0o027
    monkeypatch.undo()
    assert real(old) == 0o027  # nobody changed it meanwhile


def _modes(folder: Path) -> dict[str, int]:
    return {str(p.relative_to(folder)): stat.S_IMODE(p.stat().st_mode)
            for p in folder.rglob("*") if p.is_file()}


@pytest.mark.parametrize(("fmt", "workers"), [("gif", 1), ("gif", 2), ("apng", 2), ("mp4", 2)])
def test_every_output_gets_0666_less_the_umask(tmp_path: Path, umask_027: int, fmt: str,
                                               workers: int) -> None:
    program = compile_source(ANIMATION)
    render(program, RenderSettings(output_dir=tmp_path, steps=8, workers=workers, format=fmt))
    modes = _modes(tmp_path)
    suffix = {"gif": ".gif", "apng": ".png", "mp4": ".mp4"}[fmt]
    assert {"a" + suffix, "s000.ppm", "s004.ppm", "anim/a000.png", "anim/a004.png"} <= set(modes)
    assert set(modes.values()) == {0o666 & ~umask_027}


def test_replacing_keeps_nothing_of_the_old_file_but_its_name(tmp_path: Path,
                                                                umask_027: int) -> None:
    target = tmp_path / "out.bin"
    target.write_bytes(b"old contents, longer than the new")
    os.chmod(target, 0o600)
    files.write_atomic(target, b"new")
    assert target.read_bytes() == b"new"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert list(tmp_path.iterdir()) == [target]


def test_an_outside_writer_that_fails_leaves_nothing(tmp_path: Path) -> None:
    target = tmp_path / "sub" / "movie.mp4"
    with pytest.raises(OSError) as caught, files.atomic_path(target, suffix=".mp4") as tmp:
        assert tmp.parent == target.parent and tmp.name.endswith(".mp4") and tmp.exists()
        tmp.write_bytes(b"half a movie")
        raise OSError(28, "No space left on device")
    assert caught.value.filename == str(target)
    assert list(target.parent.iterdir()) == []


def test_an_unwritable_folder_names_the_target(tmp_path: Path) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    with pytest.raises(OSError) as caught:
        files.write_atomic(blocker / "out.png", b"x")
    assert caught.value.filename == str(blocker / "out.png")
