"""Build-up: one picture per drawing command, each the scene as it stands after it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from moviola import engine, preflight
from moviola.compiler import compile_file, compile_source
from moviola.renderers import ray_traced
from moviola.settings import RenderSettings
from moviola.teach import steps
from moviola.teach.excerpts import excerpts

ROOT = Path(__file__).resolve().parents[2]
SETTINGS = RenderSettings(write_files=False, quiet=True)


def _build(program: object, frame: int = 0, source: str | None = None) -> list[np.ndarray]:
    assets = preflight.check(program, SETTINGS)  # type: ignore[arg-type]
    return list(steps.build_up(program, SETTINGS, assets, frame, source))  # type: ignore[arg-type]


def test_the_robot_is_built_one_command_at_a_time() -> None:
    script = ROOT / "examples" / "06_robot.mdl"
    program = compile_file(script)
    frames = _build(program, source=script.read_text())
    drawing = steps.drawing_steps(program)
    assert len(frames) == len(drawing) == 9
    full = engine.render_frame(program, 0, SETTINGS).image
    h = full.shape[0]
    assert all(f.shape[0] > h and f.shape[1] == full.shape[1] for f in frames)
    assert np.array_equal(frames[-1][:h], full)  # the last step is the whole picture
    before = np.zeros_like(full)
    for k, frame in enumerate(frames):
        cut = steps.cut(program, drawing[k] + 1)
        assert np.array_equal(frame[:h], engine.draw(cut, 0, {}, SETTINGS).image)
        drawn = frame[:h].any(axis=-1)
        assert (drawn >= before.any(axis=-1)).all()  # a step adds, none erases
        assert not np.array_equal(frame[:h], before)  # and each shows something new
        before = frame[:h]
        band = frame[h:]
        assert len(np.unique(band.reshape(-1, 3), axis=0)) > 2  # the caption is written


def test_captions_name_the_step_the_line_and_the_command() -> None:
    source = "screen 100 100\npush move 50 50 0 box 0 0 0 10 10 10 pop // a box\nsphere 5 5 0 4\n"
    program = compile_source(source)
    texts = excerpts(source, program)
    drawing = steps.drawing_steps(program)
    assert [steps.caption(program, k + 1, 2, i, texts) for k, i in enumerate(drawing)] == [
        "step 1 of 2 · line 2: box 0 0 0 10 10 10", "step 2 of 2 · line 3: sphere 5 5 0 4"]


def test_after_a_clear_the_build_up_shows_what_is_drawn_since() -> None:
    program = compile_source("screen 50 50\nbox 0 50 0 50 50 1\nclear\nsphere 25 25 0 5\n")
    frames = _build(program)
    assert frames[0][:50].all(axis=-1).sum() > 2000
    assert frames[1][:50].any(axis=-1).sum() < 100  # only the small sphere


def test_a_ray_traced_frame_is_traced_at_every_step() -> None:
    program = compile_source("screen 60 60\nsphere 20 30 0 10\nshading raytrace\n"
                             "sphere 40 30 0 10\n")
    first = steps.cut(program, 1)
    assert ray_traced(program) and ray_traced(first)
    frames = _build(program)
    whole = engine.render_frame(program, 0, SETTINGS).image
    assert np.array_equal(frames[-1][:60], whole)
    assert np.array_equal(frames[0][:60, :30], whole[:, :30])


def test_an_animations_chosen_frame_is_built() -> None:
    program = compile_source("frames 3 basename b\nvary k 0 2 0 1\nmove 100 0 0 k\n"
                             "sphere 250 250 0 50\nbox 0 500 0 20 20 20\n")
    frames = _build(program, frame=2)
    assert len(frames) == 2
    assert np.array_equal(frames[-1][:500], engine.render_frame(program, 2, SETTINGS).image)


def test_until_line_keeps_the_lines_up_to_it() -> None:
    program = compile_source("screen 50 50\nbox 0 50 0 10 10 1\n\nsphere 25 25 0 5\n"
                             "box 40 10 0 10 10 1\n")
    assert len(steps.drawing_steps(steps.until_line(program, 3))) == 1
    assert len(steps.drawing_steps(steps.until_line(program, 4))) == 2
    assert steps.until_line(program, 99).ops == program.ops


def test_a_command_is_quoted_up_to_the_next_one_on_its_line() -> None:
    source = "push move 1 2 3 box 1 2 3 4 5 6 pop # c\nsphere\t0 0 0 10 // s\n"
    program = compile_source(source)
    texts = excerpts(source, program)
    assert [texts[k] for k in range(len(program.ops))] == [
        "push", "move 1 2 3", "box 1 2 3 4 5 6", "pop", "sphere 0 0 0 10"]
