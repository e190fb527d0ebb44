"""Pass 3: frames are pure functions of (program, frame); files land where MDL.md says."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import run_job
from moviola import engine
from moviola.compiler import compile_source
from moviola.errors import RenderError
from moviola.output import paths
from moviola.settings import RenderSettings

SPIN = """
frames 6 basename spin
push move 50 50 0 rotate y 360 k rotate x 30
torus 0 0 0 8 25
pop
vary k 0 5 0 1
"""


def _settings(tmp_path: Path, **kw: object) -> RenderSettings:
    return replace(RenderSettings(output_dir=tmp_path, steps=20, quiet=True), **kw)  # type: ignore[arg-type]


def test_still_draws_a_lit_box(tmp_path: Path) -> None:
    program = compile_source("screen 20 20\nbox 5 15 0 10 10 10\nsave b.png")
    result = run_job.render(program, _settings(tmp_path))
    image = result.frames[0]
    assert result.written == [tmp_path / "b.png"]
    assert image.shape == (20, 20, 3)
    # The box covers x 5..14, y 5..14 (world); its front face is lit, the rest stays black.
    lit = image.any(axis=2)
    assert lit[20 - 15 : 20 - 5, 5:15].all()
    assert lit.sum() == 100


def test_fresh_canvas_every_frame(tmp_path: Path) -> None:
    program = compile_source(SPIN)
    serial = run_job.render(program, _settings(tmp_path, workers=1, write_files=False))
    again = engine.render_frame(program, 3, _settings(tmp_path))
    assert np.array_equal(serial.frames[3], again.image)
    assert not np.array_equal(serial.frames[0], serial.frames[1])


def test_parallel_and_serial_give_identical_bytes(tmp_path: Path) -> None:
    program = compile_source(SPIN)
    a, b = tmp_path / "a", tmp_path / "b"
    run_job.render(program, _settings(a, workers=1))
    run_job.render(program, _settings(b, workers=2))
    names = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    assert Path("spin.gif") in names and Path("anim/spin005.png") in names
    for name in names:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def test_a_rerun_keeps_current_frames_and_renders_the_missing(tmp_path: Path) -> None:
    program = compile_source(SPIN)
    full, part = tmp_path / "full", tmp_path / "part"
    run_job.render(program, _settings(full, workers=1))
    run_job.render(program, _settings(part, workers=1))
    for i in (2, 4):
        (part / "anim" / f"spin00{i}.png").unlink()
    (part / "spin.gif").unlink()
    kept = part / "anim" / "spin000.png"
    stamp = kept.stat().st_mtime_ns, kept.stat().st_ino
    result = run_job.render(program, _settings(part, workers=1))
    assert (kept.stat().st_mtime_ns, kept.stat().st_ino) == stamp
    assert result.reused == [0, 1, 3, 5]
    for p in full.rglob("*.*"):
        assert p.read_bytes() == (part / p.relative_to(full)).read_bytes(), p


def test_frame_names_grow_digits_past_1000() -> None:
    program = compile_source("frames 1001 basename f vary k 0 1000 0 1 move 0 0 0 k")
    assert paths.frame_path(program, RenderSettings(), 7).name == "f0007.png"
    small = compile_source("frames 1000 basename f vary k 0 999 0 1 move 0 0 0 k")
    assert paths.frame_path(small, RenderSettings(), 7).name == "f007.png"


def test_save_inside_an_animation_is_numbered(tmp_path: Path) -> None:
    program = compile_source("frames 2 basename g vary k 0 1 0 1 move 0 0 0 k save pic.png")
    result = run_job.render(program, _settings(tmp_path, workers=1))
    assert tmp_path / "pic000.png" in result.written
    assert tmp_path / "pic001.png" in result.written


def test_mp4_without_its_extra_is_refused_before_drawing(tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib.util

    from moviola.diagnostics import CompileError
    from moviola.preflight import check as preflight

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "imageio_ffmpeg" else real(name, *a))
    program = compile_source("frames 2 basename a\nsphere 250 250 0 50\n")
    with pytest.raises(CompileError, match="MP4 output needs the mp4 extra"):
        preflight(program, RenderSettings(output_dir=tmp_path, format="mp4"))
    preflight(program, RenderSettings(output_dir=tmp_path, format="gif"))  # others go on
    assert list(tmp_path.iterdir()) == []


def test_an_animation_with_files_is_read_back_not_held(tmp_path: Path) -> None:
    program = compile_source(SPIN)
    held = run_job.render(program, _settings(tmp_path / "none", write_files=False))
    lazy = run_job.render(program, _settings(tmp_path / "files"))
    assert len(lazy.frames) == len(held.frames) == 6
    assert lazy.frames._kept == {}  # type: ignore[attr-defined]
    for a, b in zip(lazy.frames, held.frames, strict=True):
        assert np.array_equal(a, b)
    assert np.array_equal(lazy.frames[-1], held.frames[5])


def test_a_cluster_without_its_extra_says_how_to_install_it(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)  # as if not installed
    program = compile_source(SPIN)
    with pytest.raises(RenderError, match=r"pip install -e '\.\[cluster\]' in a checkout, "
                       r"or pip install 'moviola\[cluster\]'"):
        run_job.render(program, _settings(tmp_path), cluster="local:2")
    assert not (tmp_path / "anim").exists() or not list((tmp_path / "anim").iterdir())


def test_a_bad_local_cluster_size_is_refused(tmp_path: Path) -> None:
    program = compile_source(SPIN)
    with pytest.raises(RenderError, match="expected local:N"):
        run_job.render(program, _settings(tmp_path), cluster="local:zero")
