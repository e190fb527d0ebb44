"""Honest flags: what a format cannot honour is a warning saying what is done instead
(project issue "Experience, round 2", item 4), through the CLI and the API alike."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

import moviola
from moviola.compiler import compile_source
from moviola.output import caveats
from moviola.output.images import gif_delay_cs
from moviola.settings import RenderSettings
from reliability.subprocesses import run_cli

ANIMATION = "frames 3\nbasename spin\nvary k 0 2 0 1\nrotate y 90 k\nbox 200 300 0 100 100 100\n"
STILL = "box 200 300 0 100 100 100\nsave still.png\n"


def messages(script: str, chosen: set[str], **settings: object) -> list[str]:
    program = compile_source(script)
    return [d.message for d in caveats.notes(program, RenderSettings(**settings), chosen)]


def test_the_defaults_are_honoured_silently() -> None:
    assert messages(ANIMATION, set()) == []
    assert messages(STILL, set()) == []


@given(st.floats(0.5, 200))
def test_a_gif_rate_that_is_not_whole_hundredths_says_what_plays(fps: float) -> None:
    found = messages(ANIMATION, {"fps"}, fps=fps)
    plays = 100 / gif_delay_cs(fps)
    honest = abs(plays - fps) <= 1e-9 * fps
    assert any("plays at" in m for m in found) != honest
    if not honest:
        assert f"{plays:.4g} fps" in found[0]


def test_fps_7_says_7_14() -> None:
    assert messages(ANIMATION, {"fps"}, fps=7.0) == [
        "GIF delays are whole hundredths of a second: 7 fps plays at 7.143 fps "
        "(14/100 s a frame)"]


def test_a_gif_faster_than_50_fps_warns_of_viewers() -> None:
    assert any("10/100 s" in m for m in messages(ANIMATION, {"fps"}, fps=100.0))


@pytest.mark.parametrize("fmt", ["apng", "webp"])
def test_millisecond_formats(fmt: str) -> None:
    assert messages(ANIMATION, {"fps"}, fps=100.0, format=fmt) == []
    assert messages(ANIMATION, {"fps"}, fps=7.0, format=fmt) == [
        f"{fmt.upper()} delays are whole milliseconds: 7 fps plays at 6.993 fps (143 ms a frame)"]


def test_mp4_pads_odd_sizes() -> None:
    assert messages(ANIMATION, set(), format="mp4", size=(100, 100)) == []
    assert messages(ANIMATION, set(), format="mp4", size=(101, 51)) == [
        "MP4 (H.264) needs even sizes: the 101x51 frames are padded to 102x52 with a black "
        "column or row"]


def test_an_animation_format_on_a_still(tmp_path: Path) -> None:
    script = tmp_path / "still.mdl"
    script.write_text(STILL)
    out = run_cli("render", script, "-o", tmp_path, "--format", "gif", "--fps", "3")
    assert out.returncode == 0, out.stderr
    assert "warning: --format gif is for animations; this script is a still" in out.stderr
    assert "warning: --fps has no effect on a still" in out.stderr
    assert (tmp_path / "still.png").is_file() and not list(tmp_path.glob("*.gif"))
    plain = run_cli("render", script, "-o", tmp_path)
    assert "warning" not in plain.stderr, plain.stderr


def test_the_cli_prints_the_gif_rate(tmp_path: Path) -> None:
    script = tmp_path / "spin.mdl"
    script.write_text(ANIMATION)
    out = run_cli("render", script, "-o", tmp_path, "--fps", "7", "--steps", "8")
    assert out.returncode == 0, out.stderr
    assert "7 fps plays at 7.143 fps" in out.stderr
    assert "rendered 3 frames in" in out.stderr


def test_the_api_returns_the_notes_with_the_warnings() -> None:
    result = moviola.render_source(ANIMATION, fps=7, steps=8)
    assert any("plays at 7.143 fps" in d.message for d in result.warnings)
    assert not moviola.render_source(ANIMATION, steps=8).warnings
