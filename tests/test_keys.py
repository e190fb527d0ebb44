"""Content-addressed frames: a rerun renders exactly the frames whose inputs changed."""

from __future__ import annotations

import threading
from dataclasses import replace
from pathlib import Path

import pytest

import run_job
from moviola import engine, preflight
from moviola.compiler import compile_source
from moviola.output import keys
from moviola.program import ops
from moviola.settings import RenderSettings

# Knob a moves frames 0-3 (and keeps its last value, 1, after), knob b turns frames 4-7.
SCRIPT = """screen 30 30
frames 8 basename k
vary a 0 3 0 1
vary b 4 7 0 1
push move {shift} 0 0 a rotate z 90 b box 5 25 0 10 10 10 pop
"""


def _settings(folder: Path, **kw: object) -> RenderSettings:
    return replace(RenderSettings(output_dir=folder, steps=8, workers=2), **kw)  # type: ignore[arg-type]


def _stamps(folder: Path) -> dict[str, tuple[int, int]]:
    return {p.name: (p.stat().st_ino, p.stat().st_mtime_ns)
            for p in sorted((folder / "anim").glob("*.png"))}


def _keys(program: ops.Program, settings: RenderSettings) -> list[str]:
    return keys.frame_keys(program, settings, preflight.check(program, settings))


@pytest.fixture
def drawn(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """The frames the engine renders, in whatever order the threads do."""
    seen: list[int] = []
    lock = threading.Lock()
    real = engine.render_frame

    def counting(program, index, settings, assets=None, canvas=None):  # type: ignore[no-untyped-def]
        with lock:
            seen.append(index)
        return real(program, index, settings, assets, canvas)

    monkeypatch.setattr(engine, "render_frame", counting)
    return seen


def test_editing_one_vary_range_re_renders_only_its_frames(tmp_path: Path,
                                                           drawn: list[int]) -> None:
    run_job.render(compile_source(SCRIPT.format(shift=10)), _settings(tmp_path))
    before = _stamps(tmp_path)
    drawn.clear()
    # a now runs from 0.5: frames 0-2 change; from frame 3 on it is 1 as before.
    edited = SCRIPT.format(shift=10).replace("vary a 0 3 0 1", "vary a 0 3 0.5 1")
    result = run_job.render(compile_source(edited), _settings(tmp_path))
    assert sorted(drawn) == [0, 1, 2] and result.reused == [3, 4, 5, 6, 7]
    after = _stamps(tmp_path)
    assert [n for n in before if before[n] != after[n]] == ["k000.png", "k001.png", "k002.png"]
    fresh = tmp_path / "fresh"
    run_job.render(compile_source(edited), _settings(fresh))
    for name in [*after, "../k.gif"]:
        assert (tmp_path / "anim" / name).read_bytes() == (fresh / "anim" / name).read_bytes()


def test_an_unchanged_rerun_renders_nothing_and_force_renders_all(tmp_path: Path,
                                                                 drawn: list[int]) -> None:
    program = compile_source(SCRIPT.format(shift=10))
    run_job.render(program, _settings(tmp_path))
    drawn.clear()
    assert run_job.render(program, _settings(tmp_path)).reused == list(range(8))
    assert drawn == []
    run_job.render(program, _settings(tmp_path, force=True))
    assert sorted(drawn) == list(range(8))


def test_damaged_or_foreign_frame_files_are_rendered_again(tmp_path: Path,
                                                           drawn: list[int]) -> None:
    program = compile_source(SCRIPT.format(shift=10))
    run_job.render(program, _settings(tmp_path))
    reference = {p.name: p.read_bytes() for p in (tmp_path / "anim").iterdir()}
    anim = tmp_path / "anim"
    (anim / "k000.png").write_bytes(reference["k000.png"][:-5])  # truncated
    flipped = bytearray(reference["k001.png"])
    flipped[len(flipped) // 2] ^= 1  # one bit in the pixels
    (anim / "k001.png").write_bytes(bytes(flipped))
    (anim / "k002.png").write_bytes(reference["k003.png"])  # another frame's file
    (anim / "k004.png").unlink()
    drawn.clear()
    run_job.render(program, _settings(tmp_path))
    assert sorted(drawn) == [0, 1, 2, 4]
    assert {p.name: p.read_bytes() for p in anim.iterdir()} == reference


def test_keys_change_with_what_changes_pixels_and_only_then() -> None:
    base = SCRIPT.format(shift=10)
    settings = RenderSettings(steps=8)
    k = _keys(compile_source(base), settings)
    # Frames 3 and 4 have the same knob values (a = 1, b = 0): the same pixels, one key.
    assert k[3] == k[4] and len(set(k)) == 7
    # The same commands on other lines, with other spacing and comments: the same keys.
    assert _keys(compile_source("// moved\n\n" + base.replace("  ", " ")),
                           settings) == k
    assert _keys(compile_source(base), replace(settings, steps=9)) != k
    assert _keys(compile_source(base), replace(settings, size=(31, 30))) != k
    assert _keys(compile_source(base.replace("box 5", "box 6")), settings) != k
    assert _keys(compile_source(base), replace(settings, fps=10)) == k
    shaded = _keys(compile_source("shading gouraud\n" + base), settings)
    assert set(shaded).isdisjoint(k)


def test_a_mesh_file_edit_changes_the_keys(tmp_path: Path) -> None:
    mesh = tmp_path / "tri.obj"
    mesh.write_text("v 0 0 0\nv 10 0 0\nv 0 10 0\nf 1 2 3\n")
    script = tmp_path / "m.mdl"
    script.write_text("frames 2 basename m vary k 0 1 0 1 move 0 0 0 k mesh :tri.obj\n")
    from moviola.compiler import compile_file

    before = _keys(compile_file(script), RenderSettings())
    mesh.write_text("v 0 0 0\nv 11 0 0\nv 0 10 0\nf 1 2 3\n")
    assert set(_keys(compile_file(script), RenderSettings())).isdisjoint(before)


def test_stored_key_reads_back_only_an_intact_file_of_the_size(tmp_path: Path) -> None:
    import numpy as np

    from moviola.output import images

    png = keys.with_key(images.encode_png(np.zeros((3, 4, 3), np.uint8)), "abc123")
    path = tmp_path / "f.png"
    path.write_bytes(png)
    assert keys.stored_key(path, (4, 3)) == "abc123"
    assert keys.stored_key(path, (3, 4)) is None
    for cut in (1, 12, len(png) - 13):
        path.write_bytes(png[:-cut])
        assert keys.stored_key(path, (4, 3)) is None, cut
    path.write_bytes(images.encode_png(np.zeros((3, 4, 3), np.uint8)))
    assert keys.stored_key(path, (4, 3)) is None  # no key: not ours, rendered again
    from PIL import Image

    with Image.open(tmp_path / "f.png") as im:  # the chunk is standard PNG text
        im.load()


def test_a_range_renders_its_frames_and_the_gif_once_all_are_there(tmp_path: Path,
                                                                  drawn: list[int]) -> None:
    program = compile_source(SCRIPT.format(shift=10))
    first = run_job.render(program, _settings(tmp_path, frame_range=(2, 5)))
    assert sorted(drawn) == [2, 3, 4] and first.indices == [2, 3, 4]
    assert not (tmp_path / "k.gif").exists() and "5 of its 8 frames" in first.notes[0]
    drawn.clear()
    second = run_job.render(program, _settings(tmp_path, frame_range=(0, 100)))
    assert sorted(drawn) == [0, 1, 5, 6, 7] and second.reused == [2, 3, 4]
    fresh = tmp_path / "fresh"
    run_job.render(program, _settings(fresh))
    assert (tmp_path / "k.gif").read_bytes() == (fresh / "k.gif").read_bytes()


def test_a_range_past_the_end_is_refused_before_drawing(tmp_path: Path) -> None:
    from moviola.diagnostics import CompileError

    program = compile_source(SCRIPT.format(shift=10))
    with pytest.raises(CompileError, match="start at 8, after the animation's last frame"):
        preflight.check(program, _settings(tmp_path, frame_range=(8, 9)))


def test_an_unchanged_animation_file_is_kept_and_a_changed_one_rebuilt(tmp_path: Path) -> None:
    program = compile_source(SCRIPT.format(shift=10))
    run_job.render(program, _settings(tmp_path))
    gif = tmp_path / "k.gif"
    stamp = gif.stat().st_ino, gif.stat().st_mtime_ns
    again = run_job.render(program, _settings(tmp_path))
    assert (gif.stat().st_ino, gif.stat().st_mtime_ns) == stamp and gif not in again.written
    assert again.notes == [f"{gif} is current: kept"]
    reference = gif.read_bytes()
    gif.write_bytes(reference[:-1])  # damaged: rebuilt from the frames
    assert gif in run_job.render(program, _settings(tmp_path)).written
    assert gif.read_bytes() == reference
    slower = run_job.render(program, _settings(tmp_path, fps=10))  # other delays, same frames
    assert gif in slower.written and slower.reused == list(range(8))


def test_every_setting_is_in_the_keys_unless_it_is_named_unseen() -> None:
    """A setting added to RenderSettings changes the keys until someone lists it as unseen."""
    import dataclasses

    names = {f.name for f in dataclasses.fields(RenderSettings)}
    assert names >= keys.UNSEEN_SETTINGS
    program = compile_source(SCRIPT.format(shift=10))
    settings = RenderSettings(steps=8)
    base = _keys(program, settings)
    changed = {"steps": 9, "size": (31, 30), "scale": 2.0, "aa": 2, "max_depth": 2,
               "background": (1, 2, 3), "transparent": True, "view": "depth"}
    assert set(changed) == names - keys.UNSEEN_SETTINGS
    for name, value in changed.items():
        assert set(_keys(program, replace(settings, **{name: value}))).isdisjoint(base), name
