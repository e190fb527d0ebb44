"""Output naming: ``-o`` as a folder, a file or a frame pattern; --background, --transparent.

Driven through the CLI as a subprocess and through the API, with pictures read back."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from PIL import Image

import moviola
from moviola.output import naming
from reliability.subprocesses import assert_clean_failure, run_cli

STILL = """screen 40 30
constants red 0.3 0.3 0.3 1 0 0 0 0 0
sphere red 20 15 0 8
save a.png
"""
ANIMATION = """screen 40 30
frames 3 basename spin
vary k 0 2 0 1
move 8 0 0 k
box 4 20 0 6 6 6
"""


def pixels(path: Path, mode: str = "RGB") -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert(mode))


def script(tmp_path: Path, text: str, name: str = "s.mdl") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_still_goes_exactly_to_the_named_file(tmp_path: Path) -> None:
    out = run_cli("render", script(tmp_path, STILL), "-o", tmp_path / "out" / "pic.jpg",
                  "--quiet")
    assert out.returncode == 0, out.stderr
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["pic.jpg"]
    with Image.open(tmp_path / "out" / "pic.jpg") as im:
        assert im.format == "JPEG" and im.size == (40, 30)


def test_still_without_save_writes_its_picture_to_the_name(tmp_path: Path) -> None:
    out = run_cli("render", script(tmp_path, STILL.replace("save a.png\n", "")), "-o",
                  tmp_path / "pic.png", "--quiet")
    assert out.returncode == 0, out.stderr
    image = pixels(tmp_path / "pic.png")
    assert image[14, 20].tolist() != [0, 0, 0] and image[0, 0].tolist() == [0, 0, 0]


def test_animation_file_by_suffix(tmp_path: Path) -> None:
    out = run_cli("render", script(tmp_path, ANIMATION), "-o", tmp_path / "movie.webp",
                  "--quiet")
    assert out.returncode == 0, out.stderr
    with Image.open(tmp_path / "movie.webp") as im:
        assert im.format == "WEBP" and im.n_frames == 3
    assert (tmp_path / "anim" / "spin002.png").is_file()
    assert not (tmp_path / "spin.gif").exists()


def test_pattern_names_the_frames_and_the_animation_sits_beside(tmp_path: Path) -> None:
    out = run_cli("render", script(tmp_path, ANIMATION), "-o",
                  tmp_path / "out" / "frame_##.png")
    assert out.returncode == 0, out.stderr
    names = sorted(p.name for p in (tmp_path / "out").iterdir() if p.name[0] != ".")
    assert names == ["frame_00.png", "frame_01.png", "frame_02.png", "spin.gif"]
    assert "wrote 3 frames" in out.stderr
    frames = [pixels(tmp_path / "out" / n) for n in names[:3]]
    assert not np.array_equal(frames[0], frames[2])  # the box moved: real frames, in order
    again = run_cli("render", script(tmp_path, ANIMATION), "-o",
                    tmp_path / "out" / "frame_##.png", "--format", "frames")
    assert "kept 3 frames" in again.stderr  # the frame keys are found under the pattern


def test_pattern_widens_for_many_frames() -> None:
    assert naming.expand("f_#.png", 7, 10) == "f_7.png"
    assert naming.expand("f_#.png", 7, 12) == "f_07.png"
    assert naming.expand("f_####.png", 123, 200) == "f_0123.png"


@given(st.integers(1, 5), st.integers(1, 100_000))
def test_expand_matches_a_twin(width: int, frames: int) -> None:
    index = frames - 1
    digits = max(width, len(str(index)))
    assert naming.expand("a" + "#" * width + ".png", index, frames) == (
        "a" + str(index).rjust(digits, "0") + ".png")


@pytest.mark.parametrize(("args", "message"), [
    (["x.mp4", "--format", "gif"], "--format gif conflicts with -o x.mp4 (.mp4 is mp4)"),
    (["x.jpg"], "an animation cannot be written as .jpg"),
    (["a#b/f.png"], "may only be in the file name"),
    (["f##x##.png"], "one run of '#'"),
    (["f##.gif"], "end the pattern with .png"),
    (["x.mp3"], "x.mp3: Moviola writes no .mp3 file; give a folder, a still (.png"),
])
def test_bad_names_exit_2(tmp_path: Path, args: list[str], message: str) -> None:
    out = run_cli("render", script(tmp_path, ANIMATION), "-o", tmp_path / args[0], *args[1:])
    assert_clean_failure(out, 2)
    assert message in out.stderr
    assert not any(p.suffix in (".png", ".gif", ".mp4") for p in tmp_path.rglob("*"))
    assert not (tmp_path / "x.mp3").exists()


def test_still_cannot_be_an_mp4(tmp_path: Path) -> None:
    out = run_cli("render", script(tmp_path, STILL), "-o", tmp_path / "x.mp4")
    assert_clean_failure(out, 2)
    assert "a still cannot be written as .mp4" in out.stderr


def test_background_and_transparent_through_the_cli(tmp_path: Path) -> None:
    out = run_cli("render", script(tmp_path, STILL), "-o", tmp_path / "p.png",
                  "--background", "0,0,255", "--transparent", "--quiet")
    assert out.returncode == 0, out.stderr
    rgba = pixels(tmp_path / "p.png", "RGBA")
    assert rgba[0, 0].tolist() == [0, 0, 255, 0]  # the background: blue, alpha 0
    assert rgba[14, 20, 3] == 255 and rgba[14, 20, 0] > rgba[14, 20, 2]  # the red sphere
    bad = run_cli("render", script(tmp_path, STILL), "--background", "1,2,300")
    assert_clean_failure(bad, 2)


def test_transparent_warns_for_formats_without_alpha(tmp_path: Path) -> None:
    out = run_cli("render", script(tmp_path, STILL), "-o", tmp_path / "p.bmp",
                  "--transparent", "--background", "9,9,9")
    assert out.returncode == 0, out.stderr
    assert "BMP files have no alpha" in out.stderr
    assert pixels(tmp_path / "p.bmp")[0, 0].tolist() == [9, 9, 9]


def test_api_output_names_background_and_transparency(tmp_path: Path) -> None:
    result = moviola.render_source(ANIMATION, tmp_path / "m.png", background=(10, 20, 30),
                                   transparent=True)
    with Image.open(tmp_path / "m.png") as im:  # .png for an animation: APNG
        assert im.n_frames == 3
        assert np.asarray(im.convert("RGBA"))[0, 0].tolist() == [10, 20, 30, 0]
    assert result.frames[0][0, 0].tolist() == [10, 20, 30]
    moviola.render_source(ANIMATION, tmp_path / "p" / "f_###.png", format="frames")
    assert sorted(p.name for p in (tmp_path / "p").iterdir()) == [
        "f_000.png", "f_001.png", "f_002.png"]
    with pytest.raises(naming.NamingError, match="conflicts"):
        moviola.render_source(ANIMATION, tmp_path / "m.gif", format="webp")


def test_background_changes_the_frame_key(tmp_path: Path) -> None:
    moviola.render_source(ANIMATION, tmp_path)
    first = pixels(tmp_path / "anim" / "spin000.png")
    moviola.render_source(ANIMATION, tmp_path, background=(0, 255, 0))
    second = pixels(tmp_path / "anim" / "spin000.png")
    assert first[0, 0].tolist() == [0, 0, 0] and second[0, 0].tolist() == [0, 255, 0]
    mask = (first != 0).any(axis=2)  # what was drawn is unchanged
    assert mask.any() and np.array_equal(first[mask], second[mask])


@pytest.mark.parametrize("shading", ["flat", "raytrace"])
def test_background_fills_where_nothing_is_drawn(shading: str) -> None:
    text = f"screen 30 20\nshading {shading}\nsphere 15 10 0 6\ndisplay\n"
    plain = moviola.render_source(text, aa=2).frames[0]
    tinted = moviola.render_source(text, aa=2, background=(200, 100, 50)).frames[0]
    empty = (plain == 0).all(axis=2)
    assert empty[0, 0] and not empty[10, 15]
    assert (tinted[empty] == [200, 100, 50]).all()
    assert np.array_equal(tinted[10, 15], plain[10, 15])  # the sphere's middle is unchanged
