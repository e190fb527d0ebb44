"""What the analyzer and animation passes compute: defaults, lights, knob tables."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from moviola.compiler import CompileError, compile_file, compile_source
from moviola.compiler.animation import Segment, ease, segment_values
from moviola.program import ops


def test_notes_worked_table() -> None:
    program = compile_source("frames 11 basename a\nvary k 0 10 0 1\nvary x 3 6 1 0")
    table = program.knobs.values[:, [program.knobs.names.index(n) for n in ("k", "x")]]
    assert np.allclose(table[:, 0], np.arange(11) / 10, atol=1e-9)
    expected_x = [1, 1, 1, 1, 2 / 3, 1 / 3, 0, 0, 0, 0, 0]
    assert np.allclose(table[:, 1], expected_x, atol=1e-9)


def test_hold_between_ranges_and_later_line_wins() -> None:
    program = compile_source("frames 10 basename a\nvary k 2 3 5 6\nvary k 6 7 0 1\n"
                             "vary k 3 3 9 9")
    k = program.knobs.values[:, 0]
    assert k.tolist() == [5, 5, 5, 9, 9, 9, 0, 1, 1, 1]


def test_easings() -> None:
    t = np.array([0.0, 0.5, 1.0])
    assert ease("ease_in", t).tolist() == [0, 0.25, 1]
    assert ease("ease_out", t).tolist() == [0, 0.75, 1]
    assert ease("ease_in_out", t).tolist() == [0, 0.5, 1]
    assert ease("linear", t).tolist() == [0, 0.5, 1]


def naive_value(segments: list[Segment], frame: int) -> float:
    """The rule as MDL.md states it, one frame at a time."""
    covering = [s for s in segments if s.start <= frame <= s.end]
    if covering:
        s = covering[-1]
        if s.start == s.end:
            return s.v1
        return s.v0 + (s.v1 - s.v0) * (frame - s.start) / (s.end - s.start)
    ended = [s for s in segments if s.end < frame]
    if ended:
        return max(ended, key=lambda s: s.end).v1  # max keeps the earlier line on ties
    return min(segments, key=lambda s: s.start).v0


@st.composite
def segment_lists(draw: st.DrawFn) -> tuple[int, list[Segment]]:
    frames = draw(st.integers(1, 30))
    segs = []
    for _ in range(draw(st.integers(1, 5))):
        a, b = sorted(draw(st.lists(st.integers(0, frames - 1), min_size=2, max_size=2)))
        v = draw(st.lists(st.floats(-100, 100), min_size=2, max_size=2))
        segs.append(Segment(a, b, v[0], v[1]))
    return frames, segs


@given(segment_lists())
def test_segment_values_match_the_stated_rule(case: tuple[int, list[Segment]]) -> None:
    frames, segs = case
    got = segment_values(segs, frames)
    ends = sorted({s.end for s in segs})
    for f in range(frames):
        tied = sum(s.end == max((e for e in ends if e < f), default=-1) for s in segs) > 1
        if not tied:  # ties of two ranges ending on one frame: either V1 is defensible
            assert got[f] == pytest.approx(naive_value(segs, f), abs=1e-9)


def test_set_setknobs_and_tween() -> None:
    program = compile_source(
        "frames 5 basename a\nsetknobs 2\nset a 0\nsave_knobs p\nset a 4\nsave_knobs q\n"
        "tween 0 4 p q\nmove 1 1 1 a\nmove 1 1 1 b")
    names = program.knobs.names
    a = program.knobs.values[:, names.index("a")]
    b = program.knobs.values[:, names.index("b")]
    assert a.tolist() == [0, 1, 2, 3, 4]
    assert b.tolist() == [2, 2, 2, 2, 2]


def test_defaults() -> None:
    program = compile_source("sphere 1 2 3 4")
    assert program.lights == (ops.DEFAULT_LIGHT,)
    assert program.ambient == ops.DEFAULT_AMBIENT
    assert (program.width, program.height, program.frames) == (500, 500, 1)
    assert program.basename is None and program.camera is None
    (sphere,) = program.ops
    assert isinstance(sphere, ops.Sphere) and sphere.material == ops.DEFAULT_MATERIAL


def test_constants_grouped_by_channel() -> None:
    program = compile_source("constants c 1 2 3 4 5 6 7 8 9\nbox c 0 0 0 1 1 1")
    (box,) = program.ops
    assert isinstance(box, ops.Box)
    assert box.material == ops.Material("c", (1, 4, 7), (2, 5, 8), (3, 6, 9))


def test_material_in_effect_follows_script_order() -> None:
    program = compile_source("sphere c 0 0 0 1\nconstants c 1 1 1 1 1 1 1 1 1\n"
                             "constants c 2 2 2 2 2 2 2 2 2\nsphere c 0 0 0 1")
    first, second = program.ops
    assert isinstance(first, ops.Sphere) and first.material.ka == (1, 1, 1)
    assert isinstance(second, ops.Sphere) and second.material.ka == (2, 2, 2)


def test_lights() -> None:
    program = compile_source("light key 0 0 2 255 0 0\nlight 10 20 30 0 3 4")
    key, unnamed = program.lights
    assert key == ops.Light("key", (0, 0, 1), (255, 0, 0))
    assert unnamed.color == (10, 20, 30) and unnamed.direction == pytest.approx((0, 0.6, 0.8))
    assert not program.warnings



@pytest.mark.parametrize(("line", "color", "direction"), [
    # Named, colour first, the second triple a position no colour can be (1000 > 255, −50 < 0).
    ("light lamp 255 255 255 125 1000 1000", (255, 255, 255), (125, 1000, 1000)),
    ("light lamp 245 245 240 250 400 -50", (245, 245, 240), (250, 400, -50)),
    ("light l1 100 25 25 -100 -100 -100", (100, 25, 25), (-100, -100, -100)),
    # Both triples could be colours: the named form's own order stands.
    ("light l1 0 255 255 250 50 51", (250, 50, 51), (0, 255, 255)),
    # A first triple that is no colour (600 > 255) stays a direction.
    ("light red 250 600 0 255 0 0", (255, 0, 0), (250, 600, 0)),
    # Unnamed, direction first: the first triple cannot be a colour, the second can.
    ("light 250 600 -10 255 0 0", (255, 0, 0), (250, 600, -10)),
    ("light 0 200 0 -100 0 1", (0, 200, 0), (-100, 0, 1)),
])
def test_light_triples_read_by_what_they_can_be(line: str, color: tuple[float, ...],
                                                direction: tuple[float, ...]) -> None:
    (light,) = compile_source(line).lights
    norm = math.sqrt(sum(v * v for v in direction))
    assert light.color == color
    assert light.direction == pytest.approx(tuple(v / norm for v in direction))

def test_scene_fields_and_camera() -> None:
    program = compile_source("screen 320 200\nambient 1 2 3\ncamera 0 0 500 0 0 100\n"
                             "frames 3\nbasename spin\nsphere 0 0 0 1\nsave a\ndisplay")
    assert (program.width, program.height, program.frames) == (320, 200, 3)
    assert program.basename == "spin" and program.ambient == (1, 2, 3)
    assert program.camera == ops.Camera((0, 0, 500), (0, 0, 100), 400.0)
    assert [type(op) for op in program.ops] == [ops.Sphere, ops.Save, ops.Display]
    save = program.ops[1]
    assert isinstance(save, ops.Save) and save.path == "a.png"
    assert math.isclose(compile_source("camera 3 4 0 0 0 0 focal 7").camera.focal, 7)  # type: ignore[union-attr]


def test_shading_spellings() -> None:
    program = compile_source("shading goroud shading raytrace shading WIREFRAME")
    assert [op.mode for op in program.ops if isinstance(op, ops.SetShading)] == [
        "gouraud", "phong", "wireframe"]
    assert len(program.warnings) == 2


def test_mesh_paths(tmp_path: Path) -> None:
    (tmp_path / "scripts").mkdir()
    (tmp_path / "scripts" / "local.obj").write_text("v 0 0 0\n")
    (tmp_path / "shared.stl").write_text("solid\n")
    script = tmp_path / "scripts" / "s.mdl"
    script.write_text(f"mesh :local\nmesh :shared.stl\nmesh :{tmp_path / 'shared.stl'}\n")
    program = compile_file(script, cwd=tmp_path)
    paths = [op.path for op in program.ops if isinstance(op, ops.Mesh)]
    assert paths == [str((tmp_path / "scripts" / "local.obj").resolve()),
                     str((tmp_path / "shared.stl").resolve()),
                     str((tmp_path / "shared.stl").resolve())]
    script.write_text("mesh :gone\n")
    with pytest.raises(CompileError) as err:
        compile_file(script, cwd=tmp_path)
    hint = err.value.diagnostics[0].hint or ""
    assert str(tmp_path / "scripts" / "gone.obj") in hint and str(tmp_path / "gone.obj") in hint


def test_compile_file_errors(tmp_path: Path) -> None:
    with pytest.raises(CompileError) as missing:
        compile_file(tmp_path / "nope.mdl")
    assert missing.value.diagnostics[0].span is None
    bad = tmp_path / "bad.mdl"
    bad.write_bytes(b"push\n\xff\xfe pop\n")
    with pytest.raises(CompileError) as err:
        compile_file(bad)
    assert "UTF-8" in str(err.value)


def test_error_rendering_has_source_and_caret() -> None:
    with pytest.raises(CompileError) as err:
        compile_source("push\nsphre 1 2 3 4\n", "s.mdl")
    text = str(err.value)
    assert "s.mdl:2:1: error: unknown command 'sphre'" in text
    assert "sphre 1 2 3 4" in text and "^~~~~" in text and "did you mean 'sphere'?" in text


def test_frame_limit_is_configurable() -> None:
    assert compile_source("frames 20 basename a", max_frames=20).frames == 20
    with pytest.raises(CompileError):
        compile_source("frames 21 basename a", max_frames=20)
    with pytest.raises(CompileError):
        compile_source("screen 100 100", max_pixels=9999)
