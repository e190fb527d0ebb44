"""Moviola draws what the course's reference engine draws, by the two measures of its README.

The scripts and pictures are copied into ``tests/fidelity/reference/``, so CI needs nothing
outside the repository. When the shared ``../shared/reference/`` beside the repository exists,
its scripts are tested too, each name once: the shared copy wins, so a script dropped or
updated there is what gets tested, and the bundled copy is the fallback.
The measures themselves are tested on tiny literal images first, so they can be trusted to fail.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import moviola
from fidelity.measures import (
    PASS_SHARE,
    flat_pixels,
    interior_share,
    outline_share,
    reference_picture,
    reference_scripts,
)

ROOT = Path(__file__).resolve().parents[2]
BUNDLED = Path(__file__).resolve().parent / "reference"
SHARED = ROOT.parent / "shared" / "reference"
SCRIPTS = reference_scripts([SHARED, BUNDLED])


def _load(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def _square(size: int, lo: int, hi: int, value: int = 200) -> np.ndarray:
    """A ``(size, size, 3)`` black image with rows and columns lo…hi−1 set to ``value``."""
    image = np.zeros((size, size, 3), dtype=np.uint8)
    image[lo:hi, lo:hi] = value
    return image


# --- the measures on literal images -------------------------------------------------------------


def test_flat_pixels_are_those_with_one_colour_around_them() -> None:
    reference = _square(6, 2, 4)
    expected = np.array([
        [1, 1, 1, 1, 1, 1],
        [1, 0, 0, 0, 0, 1],
        [1, 0, 0, 0, 0, 1],
        [1, 0, 0, 0, 0, 1],
        [1, 0, 0, 0, 0, 1],
        [1, 1, 1, 1, 1, 1],
    ], dtype=bool)
    np.testing.assert_array_equal(flat_pixels(reference), expected)


def test_interior_allows_two_levels_and_ignores_edges() -> None:
    reference = _square(12, 3, 9, value=100)
    assert interior_share(reference, reference) == 1.0
    assert interior_share(_square(12, 3, 9, value=102), reference) == 1.0
    # Flat: the square's inside (rows and columns 4…7, 16 pixels) and the 144 − 8² black pixels
    # not next to it. Off by 3 inside: 16 of the 96 fail.
    assert interior_share(_square(12, 3, 9, value=103), reference) == pytest.approx(80 / 96)
    # A pixel fatter everywhere changes only pixels next to the edge, which do not count.
    assert interior_share(_square(12, 2, 10, value=100), reference) == 1.0


def test_outline_allows_one_pixel_and_no_more() -> None:
    reference = _square(20, 5, 15)
    assert outline_share(_square(20, 4, 16), reference) == 1.0  # a pixel fatter: allowed
    assert outline_share(_square(20, 6, 14), reference) == 1.0  # a pixel thinner: allowed
    fatter_by_two = _square(20, 3, 17)
    # 14² drawn pixels, of which the outer ring (14² − 12²) is two away from the reference.
    assert outline_share(fatter_by_two, reference) == pytest.approx(144 / 196)
    assert outline_share(np.zeros_like(reference), reference) == 0.0
    shifted = np.roll(reference, 3, axis=1)
    assert outline_share(shifted, reference) == pytest.approx(80 / 100)


def test_reference_scripts_take_each_name_once_first_folder_first(tmp_path: Path) -> None:
    first, second, absent = tmp_path / "a", tmp_path / "b", tmp_path / "none"
    first.mkdir()
    second.mkdir()
    for folder, names in ((first, ["one", "two"]), (second, ["two", "three"])):
        for name in names:
            (folder / f"{name}.mdl").write_text("sphere 0 0 0 1\n")
    found = reference_scripts([first, absent, second])
    assert [(p.parent.name, p.stem) for p in found] == [("a", "one"), ("b", "three"), ("a", "two")]


# --- the course's pictures ----------------------------------------------------------------------


def test_every_course_script_is_bundled() -> None:
    # The eight scripts of the course issue ship with the repository, each with its picture.
    bundled = {p.stem for p in reference_scripts([BUNDLED])}
    assert {"arm", "overlap", "rotate_x", "rotate_y", "rotate_z", "sphere_turn", "stack_scale",
            "tori"} <= bundled
    assert all(reference_picture(p).exists() for p in reference_scripts([BUNDLED]))


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_draws_what_the_course_engine_draws(script: Path) -> None:
    picture = reference_picture(script)
    assert picture.exists(), f"{script} has no {picture.name} beside it"
    reference = _load(picture)
    result = moviola.render_file(script)  # no output folder: nothing is written
    assert not [w for w in result.warnings if w.is_error]
    ours = result.image
    assert ours.shape == reference.shape
    interior, outline = interior_share(ours, reference), outline_share(ours, reference)
    assert interior >= PASS_SHARE and outline >= PASS_SHARE, (
        f"{script.stem}: interior {interior:.4f}, outline {outline:.4f} (need {PASS_SHARE})")
