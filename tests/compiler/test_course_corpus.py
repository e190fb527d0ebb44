"""Course fidelity: scripts written the way course scripts are written compile AND render.

``course_corpus/`` holds robots, snowmen, tables, solar systems, spinning tori and animations
with many knobs, with the habits of the students who wrote them: odd spacing, tabs, CR LF line
ends, trailing spaces, several commands a line, a command split over lines, upper-case
commands, ``//`` and ``#`` comments, no final newline, undefined constants, ``vary k 0 50 0 1``
with ``frames 50``, models in an ``obj/`` folder, ``save face.mdl``, easings such as
``quadratic``, ``sine``, ``exponential``, ``elastic``. What the course's engines let pass is a
warning here (MDL.md, Leniency); each script's expected warnings are stated below, and any
other warning fails it.

The scripts in ``NEEDS_PARSER`` use habits the parser does not accept yet (``/* */`` comments,
a closing ``quit``, ``mesh`` without the colon); they are expected to fail until it does.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from moviola.api import render_program
from moviola.compiler import CompileError, compile_file, compile_source

HERE = Path(__file__).parent / "course_corpus"
SCRIPTS = sorted(HERE.glob("*.mdl"))
NEEDS_PARSER: set[str] = set()
PAST_END = "vary range 0..50 reaches outside the frames 0..49"
# (line, text in the message) of every warning a script gives, in order.
WARNINGS: dict[str, list[tuple[int, str]]] = {
    "robot": [(9, "undefined constants 'white'"), (14, "undefined constants 'gray'")],
    "face_save_mdl": [(9, "'.mdl' is no image format; writing a PNG, 'face.mdl.png'")],
    "undefined_coord_system": [(6, "undefined coordinate system 'centr'")],
    "tween_missing_list": [(6, "undefined knob list 'big'; the tween has no effect")],
    "lamp_colour_first": [(2, "light 'lamp' reads as colour first")],
    "sunset_backwards": [(3, "vary range ends before it starts (19 > 0)")],
    "earth_moon_past_end": [(10, "vary range 0..30 reaches outside the frames 0..29")],
    "solar_system": [(32, PAST_END), (33, PAST_END), (34, PAST_END), (35, PAST_END)],
    "quit_at_end": [(5, "everything after 'quit' is ignored")],
}
# Files a script must write (beyond its frames), relative to the output folder.
OUTPUTS = {"face_save_mdl": "face.mdl.png", "clock": "clock.ppm", "solar_system": "solar.gif",
           "teapot_obj_folder": "teapot.png", "table_crlf": "table.png",
           "display_then_save": "display.png", "missing_final_newline": "box.png"}


def _param(path: Path) -> object:
    marks = [pytest.mark.xfail(strict=True, raises=CompileError,
                               reason="a parse-level habit (the parser helper adds it)")]
    return pytest.param(path, id=path.stem, marks=marks if path.stem in NEEDS_PARSER else ())


def test_the_corpus_is_big_and_has_the_habits() -> None:
    assert len(SCRIPTS) >= 40
    raw = {p.stem: p.read_bytes() for p in SCRIPTS}
    assert b"\r\n" in raw["table_crlf"] and b"\t" in raw["snowman"]
    assert not raw["missing_final_newline"].endswith(b"\n")
    assert b" \n" in raw["snowman"] and b"PUSH" in raw["spinning_torus_upper"]
    assert (HERE / "obj" / "teapot.obj").is_file() and not (HERE / "teapot.obj").exists()


@pytest.mark.parametrize("path", [_param(p) for p in SCRIPTS])
def test_course_script_compiles_and_renders(path: Path, tmp_path: Path) -> None:
    # The current folder is elsewhere: meshes must be found from the script's own folder.
    program = compile_file(path, cwd=tmp_path / "cwd")
    got = [(w.span.line if w.span else 0, w.message) for w in program.warnings]
    expected = WARNINGS.get(path.stem, [])
    assert len(got) == len(expected), got
    assert all(line == g_line and text in g_text
               for (line, text), (g_line, g_text) in zip(expected, got, strict=True)), got
    result = render_program(program, tmp_path / "out", steps=8, workers=1)
    assert len(result.frames) == program.frames
    assert all(frame.any() for frame in result.frames), "every frame draws something"
    assert result.written and all(p.is_file() for p in result.written)
    if path.stem in OUTPUTS:
        assert (tmp_path / "out" / OUTPUTS[path.stem]).is_file()


def test_the_off_by_one_vary_is_the_written_ramp_cut_to_the_frames() -> None:
    program = compile_file(HERE / "solar_system.mdl")
    spin = program.knobs.values[:, program.knobs.names.index("spin")]
    assert spin == pytest.approx(np.arange(50) / 50)  # frame 49 is 0.98, not 1


def test_the_easing_names_scripts_use_shape_the_motion() -> None:
    program = compile_file(HERE / "bouncing_ball.mdl")
    height = program.knobs.values[:, program.knobs.names.index("height")]
    # 'quadratic' is quad_in_out: 1 → 0 over frames 0..19, halfway at the middle.
    t = np.arange(20) / 19
    expected = 1 - np.where(t < 0.5, 2 * t * t, 1 - (2 - 2 * t) ** 2 / 2)
    assert height[:20] == pytest.approx(expected)


def _long_script(boxes: int) -> str:
    """A long, messy student script: a city block by block, each with its own push/pop."""
    lines = ["// generated: a very long course script", "frames 3", "basename city",
             "constants concrete 0.2 0.5 0.2 0.2 0.5 0.2 0.2 0.5 0.2",
             "vary sway 0 2 0 1 sine"]
    for i in range(boxes):
        x, z = (i * 37) % 500, -((i * 53) % 400)
        material = "concrete" if i % 3 else "glass"  # glass is never defined
        lines += ["push", f"  move {x} 0 {z}   ", f"\trotate y {i % 90} sway",
                  f"box {material} 0 {20 + i % 200} 0 20 {20 + i % 200} 20", "pop"]
        if i % 50 == 0:
            lines.append(f"# block {i // 50}")
    return "\r\n".join(lines)


def test_a_very_long_script(tmp_path: Path) -> None:
    text = _long_script(1500)
    assert text.count("\n") > 7500
    program = compile_source(text, "city.mdl", cwd=tmp_path)
    assert len(program.ops) == 1500 * 5  # push, move, rotate, box, pop
    (warning,) = program.warnings  # one warning for the undefined name, not 500
    assert "undefined constants 'glass'" in warning.message
    result = render_program(program, steps=4, workers=1)
    assert len(result.frames) == 3 and all(f.any() for f in result.frames)


def test_the_cli_renders_a_script_with_warnings_and_exits_0(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from moviola import cli

    script = HERE / "face_save_mdl.mdl"
    code = cli.main(["--no-color", "render", str(script), "-o", str(tmp_path), "--steps", "8"])
    err = capsys.readouterr().err
    assert code == cli.EXIT_OK
    assert (tmp_path / "face.mdl.png").is_file() and not (tmp_path / "face.mdl").exists()
    location = f"{script}:9:1: warning: '.mdl' is no image format; writing a PNG, 'face.mdl.png'"
    assert location in err and "\n    9 | save face.mdl\n      | ^~~~" in err
