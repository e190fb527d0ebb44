"""--size keeps the script's framing: the whole picture, scaled, letterboxed when the aspect
differs (project issue "Experience, round 2", item 1)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from PIL import Image

from moviola.api import render_source
from moviola.render import camera
from reliability.subprocesses import run_cli

# A box whose front face covers world x, y in [100, 400): the script's screen is 500 x 500.
BOX = "constants white 0 1 0 0 1 0 0 1 0\nbox white 100 400 0 300 300 50\n"


def lit(image: np.ndarray) -> tuple[int, int, int, int]:
    """Bounding box (x0, y0, x1, y1) of the lit pixels, y up from the bottom row."""
    rows, cols = np.nonzero(image.any(axis=2))
    h = image.shape[0]
    return int(cols.min()), int(h - 1 - rows.max()), int(cols.max()), int(h - 1 - rows.min())


def test_the_script_size_is_unchanged() -> None:
    assert lit(render_source(BOX).image) == (100, 100, 399, 399)


@pytest.mark.parametrize(("size", "box"), [
    ((100, 100), (20, 20, 79, 79)),      # a fifth: [100, 400) * 0.2
    ((1000, 1000), (200, 200, 799, 799)),
    ((200, 100), (70, 20, 129, 79)),     # letterboxed: scale 0.2, 50 px bands left and right
    ((100, 300), (20, 120, 79, 179)),    # pillarboxed: 100 px bands below and above
])
def test_size_scales_about_the_centre(size: tuple[int, int],
                                      box: tuple[int, int, int, int]) -> None:
    image = render_source(BOX, size=size).image
    assert image.shape == (size[1], size[0], 3)
    assert lit(image) == box


def test_perspective_keeps_the_aim_at_the_centre_and_scales_the_picture() -> None:
    script = "camera 0 0 500 0 0 0\n" + BOX.replace("100 400 0 300 300 50",
                                                     "-100 100 0 200 200 50")
    full = lit(render_source(script).image)
    half = lit(render_source(script, size=(250, 250)).image)
    assert abs(full[0] + full[2] - 499) <= 1  # centred on the canvas
    assert abs(half[0] + half[2] - 249) <= 1
    assert abs((half[2] - half[0]) - (full[2] - full[0]) / 2) <= 1.5


@given(w=st.integers(1, 4000), h=st.integers(1, 4000),
       cw=st.integers(1, 4000), ch=st.integers(1, 4000))
def test_framing_fits_and_centres(w: int, h: int, cw: int, ch: int) -> None:
    s, ox, oy = camera.framing((w, h), (cw, ch))
    assert ox >= -1e-9 and oy >= -1e-9  # the picture is never cropped
    assert abs(2 * ox + s * w - cw) < 1e-6 and abs(2 * oy + s * h - ch) < 1e-6  # centred
    assert min(abs(s * w - cw), abs(s * h - ch)) < 1e-6  # and as large as fits


@pytest.mark.parametrize(("quality", "size"), [("low", (250, 250)), ("medium", (500, 500)),
                                               ("high", (1000, 1000))])
def test_quality_presets_scale_the_whole_picture(quality: str, size: tuple[int, int]) -> None:
    image = render_source(BOX, quality=quality).image
    assert image.shape == (size[1], size[0], 3)
    s = size[0] / 500
    assert lit(image) == (round(100 * s), round(100 * s), round(400 * s) - 1, round(400 * s) - 1)


def test_quality_on_the_command_line(tmp_path: Path) -> None:
    script = tmp_path / "box.mdl"
    script.write_text(BOX + "save box.png\n")
    assert run_cli("render", script, "-o", tmp_path, "-q", "low").returncode == 0
    with Image.open(tmp_path / "box.png") as im:
        assert im.size == (250, 250)
    assert run_cli("render", script, "-o", tmp_path, "-q", "low", "--size", "40x40",
                   "--quiet").stderr == ""
    with Image.open(tmp_path / "box.png") as im:
        assert im.size == (40, 40)  # --size wins over the preset
    old_habit = run_cli("render", "-q", script)
    assert old_habit.returncode == 2
    assert "-q is --quality, as in manim; to print only errors use --quiet" in old_habit.stderr
