"""What the analyzer and animation passes compute: defaults, lights, knob tables."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from moviola.compiler import CompileError, compile_file, compile_source
from moviola.compiler.knobs import EASINGS, Segment, ease, resolve_easing, segment_values
from moviola.program import ops
from naive import NAIVE_EASINGS, naive_ease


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


def test_easings_at_known_values() -> None:
    t = np.array([0.0, 0.25, 0.5, 1.0])
    # MDL.md: ease_in, ease_out, ease_in_out are the cubic ones.
    assert ease("cubic_in", t).tolist() == [0, 1 / 64, 0.125, 1]
    assert ease("cubic_out", t).tolist() == [0, 37 / 64, 0.875, 1]
    assert ease("cubic_in_out", t).tolist() == [0, 1 / 16, 0.5, 1]
    assert ease("quad_in_out", t).tolist() == [0, 0.125, 0.5, 1]
    assert ease("linear", t).tolist() == [0, 0.25, 0.5, 1]
    assert ease("sine_out", np.array([1 / 3]))[0] == pytest.approx(0.5)
    assert ease("expo_in", np.array([0.5]))[0] == pytest.approx(1 / 32)
    assert ease("circ_out", np.array([0.4]))[0] == pytest.approx(0.8)
    # bounce_out's parabolas meet at 1/2.75, 2/2.75, 2.5/2.75 with the values 1, 0.75, 0.9375.
    knots = np.array([1 / 2.75, 2 / 2.75, 2.5 / 2.75, 1.5 / 2.75, 2.25 / 2.75, 2.625 / 2.75])
    assert ease("bounce_out", knots) == pytest.approx([1, 1, 1, 0.75, 0.9375, 0.984375])
    # back overshoots: below 0 early for back_in, above 1 late for back_out (by ~10%).
    assert ease("back_in", np.array([0.3]))[0] < 0 < 1 < ease("back_out", np.array([0.7]))[0]
    assert ease("back_out", np.linspace(0, 1, 1001)).max() == pytest.approx(1.1, abs=0.005)
    assert ease("elastic_out", np.linspace(0, 1, 1001)).max() > 1


@pytest.mark.parametrize("name", sorted(EASINGS))
def test_every_easing_starts_at_0_ends_at_1_and_mirrors(name: str) -> None:
    assert ease(name, np.array([0.0, 1.0])) == pytest.approx([0, 1], abs=1e-12)
    if name.endswith("_in_out"):
        assert ease(name, np.array([0.5]))[0] == pytest.approx(0.5, abs=1e-12)
    if name.endswith("_in") and not name.endswith("_in_out"):
        t = np.linspace(0, 1, 101)
        out = ease(name.removesuffix("_in") + "_out", t)
        assert out == pytest.approx(1 - ease(name, 1 - t), abs=1e-12)


@given(st.sampled_from(sorted(NAIVE_EASINGS)), st.lists(st.floats(0, 1), min_size=1))
def test_easings_match_their_scalar_twins(name: str, ts: list[float]) -> None:
    got = ease(name, np.array(ts))
    assert got.tolist() == pytest.approx([naive_ease(name, t) for t in ts], abs=1e-12)


def test_the_twins_cover_every_easing() -> None:
    assert set(NAIVE_EASINGS) == set(EASINGS)
    assert len(EASINGS) == 31  # linear and ten families times in, out, in_out


@pytest.mark.parametrize(("written", "canonical"), [
    ("linear", "linear"), ("LINEAR", "linear"),
    ("ease_in", "cubic_in"), ("ease_out", "cubic_out"), ("ease_in_out", "cubic_in_out"),
    ("EASE_IN", "cubic_in"), ("easein", "cubic_in"), ("ease-in-out", "cubic_in_out"),
    ("easeInOut", "cubic_in_out"), ("ease", "cubic_in_out"),
    ("quad_in", "quad_in"), ("quadratic", "quad_in_out"), ("quadratic_out", "quad_out"),
    ("sine", "sine_in_out"), ("sin", "sine_in_out"), ("sinusoidal_in", "sine_in"),
    ("sin_out", "sine_out"), ("exponential", "expo_in_out"), ("expo_in", "expo_in"),
    ("circular_out", "circ_out"), ("elastic", "elastic_in_out"), ("Bounce_Out", "bounce_out"),
    ("easeInOutSine", "sine_in_out"), ("easeOutBack", "back_out"), ("in_quart", "quart_in"),
    ("quintic-in-out", "quint_in_out"), ("cubic", "cubic_in_out"),
    ("ease_", "cubic_in_out"), ("smoth", None), ("bounce_ot", None), ("in_sideways", None),
    ("", None),
])
def test_resolve_easing(written: str, canonical: str | None) -> None:
    assert resolve_easing(written) == canonical


FAMILY_WORDS = {"quad": ["quad", "quadratic"], "cubic": ["cubic"], "quart": ["quart", "quartic"],
                "quint": ["quint", "quintic"], "sine": ["sine", "sin", "sinusoidal"],
                "expo": ["expo", "exponential"], "circ": ["circ", "circular"], "back": ["back"],
                "elastic": ["elastic"], "bounce": ["bounce"]}


@given(st.sampled_from(sorted(FAMILY_WORDS)), st.sampled_from(["in", "out", "in_out"]),
       st.data())
def test_every_spelling_of_an_easing_resolves_to_it(family: str, direction: str,
                                                    data: st.DataObject) -> None:
    sep = data.draw(st.sampled_from(["_", "-", ""]))
    word = data.draw(st.sampled_from(FAMILY_WORDS[family]))
    parts = [word, *direction.split("_")]
    if data.draw(st.booleans()):  # the direction first, as easings.net names them
        parts = [*direction.split("_"), word]
    if data.draw(st.booleans()):
        parts = ["ease", *parts]
    text = sep.join(parts)
    text = "".join(data.draw(st.sampled_from([c.lower(), c.upper()])) for c in text)
    assert resolve_easing(text) == f"{family}_{direction}"


def test_every_canonical_name_resolves_to_itself() -> None:
    assert all(resolve_easing(name) == name for name in EASINGS)


def test_vary_uses_the_written_easing() -> None:
    program = compile_source("frames 5 basename a\nvary k 0 4 0 1 QUADRATIC\n"
                             "vary j 0 4 0 1 ease_in\nvary i 0 4 0 1 wobbly\n"
                             "move 1 1 1 k move 1 1 1 j move 1 1 1 i")
    values = {n: program.knobs.values[:, i] for i, n in enumerate(program.knobs.names)}
    assert values["k"].tolist() == [0, 0.125, 0.5, 0.875, 1]
    assert values["j"].tolist() == [0, 1 / 64, 0.125, 27 / 64, 1]
    assert values["i"].tolist() == [0, 0.25, 0.5, 0.75, 1]  # unknown: linear, with a warning
    (warning,) = program.warnings
    assert "unknown easing 'wobbly'" in warning.message and not warning.is_error


def test_an_easing_may_be_two_words_and_tweens_ease_too() -> None:
    program = compile_source("frames 5 basename a\nvary k 0 4 0 1 quad   in\n"
                             "vary j 0 4 0 1 Bounce OUT\nset q 0 save_knobs lo set q 1\n"
                             "save_knobs hi tween 0 4 lo hi quadratic in\n"
                             "vary w 0 4 0 1 wobbly out\n"
                             "move 1 1 1 k move 1 1 1 j move 1 1 1 q move 1 1 1 w")
    values = {n: program.knobs.values[:, i] for i, n in enumerate(program.knobs.names)}
    t = np.linspace(0, 1, 5)
    assert np.allclose(values["k"], t * t)
    assert np.allclose(values["j"], ease("bounce_out", t))
    assert np.allclose(values["q"], t * t)
    (warning,) = program.warnings
    assert "unknown easing 'wobbly out'" in warning.message
    assert warning.span is not None and (warning.span.line, warning.span.col) == (6, 16)


def test_a_direction_word_on_the_next_line_is_not_an_easing() -> None:
    with pytest.raises(CompileError, match="3:1: error: unknown command 'inout'"):
        compile_source("frames 5 basename a\nvary k 0 4 0 1 sine\ninout")


def naive_value(segments: list[Segment], frame: int) -> float:
    """The rule as MDL.md states it, one frame at a time."""
    covering = [s for s in segments if s.start <= frame <= s.end]
    if covering:
        s = covering[-1]
        if s.start == s.end:
            return s.v1
        t = (frame - s.start) / (s.end - s.start)
        return s.v0 + (s.v1 - s.v0) * naive_ease(s.easing, t)
    ended = [s for s in segments if s.end < frame]
    if ended:
        return max(ended, key=lambda s: s.end).v1  # max keeps the earlier line on ties
    return min(segments, key=lambda s: s.start).v0


@st.composite
def segment_lists(draw: st.DrawFn) -> tuple[int, list[Segment]]:
    frames = draw(st.integers(1, 30))
    segs = []
    for _ in range(draw(st.integers(1, 5))):
        # Ranges may reach outside 0..frames-1 (MDL.md: a warning; the frames outside drop).
        a, b = sorted(draw(st.lists(st.integers(-10, frames + 10), min_size=2, max_size=2)))
        v = draw(st.lists(st.floats(-100, 100), min_size=2, max_size=2))
        segs.append(Segment(a, b, v[0], v[1], draw(st.sampled_from(sorted(EASINGS)))))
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
    assert sphere == ops.Solid("sphere", ops.DEFAULT_MATERIAL, (1, 2, 3, 4))


def test_constants_grouped_by_channel() -> None:
    program = compile_source("constants c 1 2 3 4 5 6 7 8 9\nbox c 0 0 0 1 1 1")
    (box,) = program.ops
    assert isinstance(box, ops.Solid) and box.kind == "box"
    assert box.material == ops.Material("c", (1, 4, 7), (2, 5, 8), (3, 6, 9))


def test_material_in_effect_follows_script_order() -> None:
    program = compile_source("sphere c 0 0 0 1\nconstants c 1 1 1 1 1 1 1 1 1\n"
                             "constants c 2 2 2 2 2 2 2 2 2\nsphere c 0 0 0 1")
    first, second = program.ops
    assert isinstance(first, ops.Solid) and first.material.ka == (1, 1, 1)
    assert isinstance(second, ops.Solid) and second.material.ka == (2, 2, 2)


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
    assert [type(op) for op in program.ops] == [ops.Solid, ops.Save, ops.Display]
    save = program.ops[1]
    assert isinstance(save, ops.Save) and save.path == "a.png"
    assert math.isclose(compile_source("camera 3 4 0 0 0 0 focal 7").camera.focal, 7)  # type: ignore[union-attr]


def test_shading_spellings() -> None:
    program = compile_source("shading goroud shading raytrace shading WIREFRAME")
    assert [op.mode for op in program.ops if isinstance(op, ops.SetShading)] == [
        "gouraud", "raytrace", "wireframe"]
    assert len(program.warnings) == 1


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


def test_a_mesh_name_in_another_case_is_found_with_a_warning(tmp_path: Path) -> None:
    (tmp_path / "obj").mkdir()
    (tmp_path / "obj" / "legkirby.obj").write_text("v 0 0 0\n")
    (tmp_path / "Twin.obj").write_text("v 0 0 0\n")
    (tmp_path / "TWIN.obj").write_text("v 0 0 0\n")
    script = tmp_path / "s.mdl"
    script.write_text("mesh :legKirby.obj\nmesh :legkirby\n")
    program = compile_file(script, cwd=tmp_path)
    paths = [op.path for op in program.ops if isinstance(op, ops.Mesh)]
    assert paths == [str((tmp_path / "obj" / "legkirby.obj").resolve())] * 2
    (warning,) = program.warnings  # only the first name needed the other case
    assert warning.span is not None and warning.span.line == 1
    assert "found as 'legkirby.obj'" in warning.message
    script.write_text("mesh :twin\n")  # two files differ only in case: which one is meant?
    with pytest.raises(CompileError, match="mesh file 'twin' not found"):
        compile_file(script, cwd=tmp_path)


def test_a_light_without_direction_is_left_out_with_a_warning() -> None:
    program = compile_source("light dead 0 0 0 255 0 0 light lamp 0 1 0 0 255 0")
    assert [light.name for light in program.lights] == ["lamp"]
    (warning,) = program.warnings
    assert "light direction is (0, 0, 0)" in warning.message and not warning.is_error


def test_mesh_lookup_order_and_the_places_tried(tmp_path: Path) -> None:
    script_dir, cwd, extra = tmp_path / "s", tmp_path / "c", tmp_path / "lib"
    order = [script_dir, cwd, *(script_dir / sub for sub in ("obj", "objs", "models",
                                                              "meshes", "mesh")),
             *(cwd / sub for sub in ("obj", "objs", "models", "meshes", "mesh")), extra]
    script = script_dir / "scene.mdl"
    for folder in order:
        folder.mkdir(parents=True, exist_ok=True)
    script.write_text("mesh :teapot\n")
    with pytest.raises(CompileError) as err:
        compile_file(script, cwd=cwd, mesh_path=[extra])
    (diag,) = err.value.diagnostics
    tried = (diag.hint or "").removeprefix("tried: ").split(", ")
    assert tried == [str(folder / "teapot.obj") for folder in order]
    # Each place wins over every later one: fill them from the last to the first.
    for folder in reversed(order):
        (folder / "teapot.obj").write_text("v 0 0 0\n")
        (mesh,) = compile_file(script, cwd=cwd, mesh_path=[extra]).ops
        assert isinstance(mesh, ops.Mesh)
        assert mesh.path == str((folder / "teapot.obj").resolve())


def test_undefined_names_are_warnings_with_defaults() -> None:
    program = compile_source("save_coord_system base\nbox white 0 0 0 1 1 1 bse\n"
                             "sphere white 0 0 0 1 nowhere\nline red 0 0 0 1 1 1\n")
    box, sphere, line = program.ops[1:]
    assert isinstance(box, ops.Solid) and isinstance(sphere, ops.Solid)
    assert (box.kind, sphere.kind) == ("box", "sphere")
    assert isinstance(line, ops.Line)
    assert box.material == sphere.material == ops.DEFAULT_MATERIAL
    assert box.coords is None and sphere.coords is None  # the stack top
    messages = [(w.span.line if w.span else 0, w.message, w.hint) for w in program.warnings]
    assert messages == [  # one warning a name, at its first use
        (2, "undefined constants 'white'; the default material is used", None),
        (2, "undefined coordinate system 'bse'; the stack top is used", "did you mean 'base'?"),
        (3, "undefined coordinate system 'nowhere'; the stack top is used", None),
        (4, "undefined constants 'red'; the default material is used", None)]


def test_save_with_no_image_extension_writes_png() -> None:
    program = compile_source("save face.mdl save face save face.PPM")
    assert [op.path for op in program.ops if isinstance(op, ops.Save)] == [
        "face.mdl.png", "face.png", "face.PPM"]
    (warning,) = program.warnings
    assert warning.message == "'.mdl' is no image format; writing a PNG, 'face.mdl.png'"


def test_ranges_past_the_frames_are_cut_not_refused() -> None:
    program = compile_source("frames 50 basename a\nvary k 0 50 0 1\nvary j -5 4 0 9\n"
                             "vary i 9 3 5 6\nmove 1 1 1 i move 1 1 1 j move 1 1 1 k")
    values = {n: program.knobs.values[:, c] for c, n in enumerate(program.knobs.names)}
    assert values["k"] == pytest.approx(np.arange(50) / 50)  # the 0..50 ramp, frames 0..49
    assert values["j"][:6] == pytest.approx([5, 6, 7, 8, 9, 9])
    assert values["i"].tolist() == [0] * 50  # backwards: no effect
    assert [w.span.line for w in program.warnings if w.span] == [2, 3, 4]
    assert not any(w.is_error for w in program.warnings)


def test_tween_with_missing_lists_has_no_effect() -> None:
    program = compile_source("frames 3 basename a\nset k 2\nsave_knobs p\n"
                             "tween 0 2 p q\ntween 0 2 r p\nmove 1 1 1 k")
    assert program.knobs.values[:, 0].tolist() == [2, 2, 2]
    assert [w.message.split(";")[0] for w in program.warnings] == [
        "undefined knob list 'q'", "undefined knob list 'r'"]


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


def test_mesh_path_flag_and_keyword(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from moviola import cli, render_file

    first, second, third = (tmp_path / name for name in ("a", "b", "c"))
    for folder in (first, second, third):
        folder.mkdir()
    (third / "tri.obj").write_text("v 0 0 0\nv 100 0 0\nv 0 100 0\nf 1 2 3\n")
    script = tmp_path / "s" / "scene.mdl"
    script.parent.mkdir()
    script.write_text("screen 120 120 mesh :tri\n")
    assert cli.main(["check", str(script)]) == cli.EXIT_DATAERR
    assert f"{third / 'tri.obj'}" not in capsys.readouterr().err
    joined = f"{first}{os.pathsep}{second}"
    assert cli.main(["check", str(script), "--mesh-path", joined,
                     "--mesh-path", str(third)]) == cli.EXIT_OK
    image = render_file(script, mesh_path=[first, third]).image
    assert image[109, 10].any() and not image[10, 109].any()  # row 0 is the top row


def test_tween_ranges_follow_the_vary_rules() -> None:
    program = compile_source("frames 4 basename a\nset k 0 save_knobs p\nset k 8 save_knobs q\n"
                             "tween 0 8 p q\nmove 1 1 1 k")
    assert program.knobs.values[:, 0].tolist() == [0, 1, 2, 3]  # the 0..8 ramp, cut to 0..3
    (warning,) = program.warnings
    assert warning.message.startswith("tween range 0..8 reaches outside the frames 0..3")
    with pytest.raises(CompileError) as err:
        compile_source("set k 0 save_knobs p\ntween 0 3 p p\nmove 1 1 1 k")
    assert [d.message.split(":")[0] for d in err.value.diagnostics] == ["tween without frames"]
