"""The seam between the engine and the writer: ``frames()`` streams finished frames, the writer
turns them into files, whatever the order and the worker count, with the same bytes."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import run_job
from moviola import engine
from moviola.compiler import compile_source
from moviola.output import keys
from moviola.output.writer import Writer
from moviola.settings import RenderSettings

SPIN = """
frames 7 basename spin
push move 20 20 0 rotate y 360 k rotate x 30
torus 0 0 0 4 12
pop
vary k 0 6 0 1
save still.png
"""


def _settings(folder: Path, **kw: object) -> RenderSettings:
    return replace(RenderSettings(output_dir=folder, steps=12), **kw)  # type: ignore[arg-type]


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


@pytest.mark.parametrize("workers", [1, 2])
def test_frames_come_once_each_in_the_order_asked(tmp_path: Path, workers: int) -> None:
    program = compile_source("screen 40 40\n" + SPIN)
    order = [5, 0, 6, 2, 1, 4, 3]
    got = list(engine.frames(program, _settings(tmp_path, workers=workers), None, order))
    assert [f.index for f in got] == order
    for frame in got:
        want = engine.draw(program, frame.index, program.knobs.at(frame.index),
                           _settings(tmp_path))
        assert np.array_equal(frame.image, want.image)
        assert [r.op.path for r in frame.outputs] == ["still.png"]  # type: ignore[attr-defined]
    assert list(tmp_path.iterdir()) == []  # frames() writes nothing


@pytest.mark.parametrize("fmt", ["gif", "apng"])
def test_the_writer_gives_the_same_files_fed_in_any_order(tmp_path: Path, fmt: str) -> None:
    program = compile_source("screen 40 40\n" + SPIN)
    reference = tmp_path / "ref"
    run_job.render(program, _settings(reference, workers=1, format=fmt))
    settings = _settings(tmp_path / "shuffled", format=fmt)
    frames = list(engine.frames(program, settings))
    with Writer(program, settings, {}, 2, keys.frame_keys(program, settings, {})) as writer:
        for i in [3, 6, 0, 1, 5, 2, 4]:
            writer.add(frames[i])
        by_frame, animation = writer.close()
    assert animation == settings.output_dir / ("spin" + (".gif" if fmt == "gif" else ".png"))
    assert list(by_frame) == list(range(7))
    assert _files(settings.output_dir) == _files(reference)


def test_a_writer_left_early_writes_no_animation_and_leaves_no_temp(tmp_path: Path) -> None:
    program = compile_source("screen 40 40\n" + SPIN)
    settings = _settings(tmp_path)
    with pytest.raises(KeyboardInterrupt), Writer(program, settings, {}, 2) as writer:
        for frame in engine.frames(program, settings):
            writer.add(frame)
            if frame.index == 2:
                raise KeyboardInterrupt
    names = set(_files(tmp_path))
    assert "spin.gif" not in names and not any(n.endswith(".part") for n in names)
    assert {"anim/spin000.png", "still000.png"} <= names


def test_current_frames_on_disk_complete_the_animation(tmp_path: Path) -> None:
    program = compile_source("screen 40 40\n" + SPIN)
    settings = _settings(tmp_path, workers=1)
    run_job.render(program, settings)
    reference = _files(tmp_path)
    (tmp_path / "anim" / "spin003.png").unlink()
    (tmp_path / "spin.gif").unlink()
    frame_keys = keys.frame_keys(program, settings, {})
    current = keys.current_frames(program, settings, frame_keys, range(7))
    assert current == {0, 1, 2, 4, 5, 6}
    with Writer(program, settings, {}, 1, frame_keys, current, [3]) as writer:
        for frame in engine.frames(program, settings, None, [3]):
            writer.add(frame)
        by_frame, animation = writer.close()
    assert by_frame == {3: (tmp_path / "still003.png", tmp_path / "anim" / "spin003.png")}
    assert animation == tmp_path / "spin.gif"
    assert _files(tmp_path) == reference


def test_serial_frames_stream_one_at_a_time(tmp_path: Path,
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    """On one worker a frame is handed on before the next is drawn, so the writer has its
    files on disk as the render goes (what a rerun keeps after a Ctrl-C)."""
    program = compile_source("screen 40 40\n" + SPIN)
    drawn: list[int] = []
    real = engine.render_frame

    def counting(program, index, settings, assets=None, canvas=None):  # type: ignore[no-untyped-def]
        drawn.append(index)
        return real(program, index, settings, assets, canvas)

    monkeypatch.setattr(engine, "render_frame", counting)
    stream = engine.frames(program, _settings(tmp_path, workers=1))
    first = next(stream)
    assert first.index == 0 and drawn == [0]
    stream.close()
