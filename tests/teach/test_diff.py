"""``moviola diff``'s measures on pairs of pictures whose differences are known, against a
pixel-by-pixel twin, and on the course engine's own reference pictures."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from PIL import Image

import moviola
from moviola.teach import diff

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "tests" / "fidelity" / "reference"


def _square(size: int = 100, lo: int = 30, hi: int = 70, rgb: tuple[int, ...] = (200, 90, 40)
            ) -> np.ndarray:
    image = np.zeros((size, size, 3), dtype=np.uint8)
    image[lo:hi, lo:hi] = rgb
    return image


# --- the twin: the README's words, one pixel at a time --------------------------------------


def _naive_shares(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    h, w = b.shape[:2]

    def at(img: np.ndarray, y: int, x: int) -> np.ndarray:  # the border repeated outward
        return img[min(max(y, 0), h - 1), min(max(x, 0), w - 1)]

    flat = close = 0
    for y in range(h):
        for x in range(w):
            if all((at(b, y + dy, x + dx) == b[y, x]).all() for dy in (-1, 0, 1)
                   for dx in (-1, 0, 1)):
                flat += 1
                close += int(all(abs(int(a[y, x, c]) - int(b[y, x, c])) <= 2 for c in range(3)))

    def near(one: np.ndarray, other: np.ndarray) -> float:
        drawn = [(y, x) for y in range(h) for x in range(w) if one[y, x].any()]
        if not drawn:
            return 1.0
        hits = sum(any(other[yy, xx].any() for yy in range(max(y - 1, 0), min(y + 2, h))
                       for xx in range(max(x - 1, 0), min(x + 2, w))) for y, x in drawn)
        return hits / len(drawn)

    return (close / flat if flat else 1.0), min(near(a, b), near(b, a))


pictures = arrays(np.uint8, (6, 7, 3), elements=st.sampled_from([0, 0, 0, 1, 3, 100, 255]))


@settings(max_examples=60)  # the twin is slow: 42 pixels, each with its neighbours, in Python
@given(pictures, pictures)
def test_the_measures_are_the_readmes(a: np.ndarray, b: np.ndarray) -> None:
    found = diff.compare(a, b)
    interior, outline = _naive_shares(a, b)
    assert found.interior == pytest.approx(interior) and found.outline == pytest.approx(outline)
    assert found.differing == sum(
        int((np.abs(a[y, x].astype(int) - b[y, x].astype(int)) > 2).any())
        for y in range(6) for x in range(7))


# --- known differences -----------------------------------------------------------------------


def test_a_picture_is_its_own_match() -> None:
    found = diff.compare(_square(), _square())
    assert (found.interior, found.outline, found.differing, found.passed) == (1.0, 1.0, 0, True)


def test_two_levels_are_no_difference_and_three_are() -> None:
    b = _square()
    a = b.copy()
    a[50, 50] += 2
    assert diff.compare(a, b).differing == 0
    a[50, 50] += 1
    found = diff.compare(a, b)
    flat = 100 * 100 - (40 * 40 - 38 * 38) - (42 * 42 - 40 * 40)  # the square's rim and halo
    assert found.differing == 1 and found.interior == pytest.approx(1 - 1 / flat)
    assert found.passed


def test_a_shape_a_pixel_fatter_passes_and_two_pixels_off_fails() -> None:
    b = _square()
    fatter = _square(lo=29, hi=71)
    found = diff.compare(fatter, b)
    assert found.outline == 1.0 and found.interior == 1.0 and found.passed
    assert found.differing == 42 * 42 - 40 * 40  # the ring, counted but allowed
    shifted = np.roll(b, 2, axis=1)
    off = diff.compare(shifted, b)
    assert off.outline == pytest.approx(1 - 40 / 1600) and not off.passed  # a column off


def test_a_wrong_colour_fails_the_interior() -> None:
    found = diff.compare(_square(rgb=(200, 90, 50)), _square())
    assert found.outline == 1.0 and found.interior < 0.995 and not found.passed
    assert diff.compare(_square(rgb=(200, 90, 50)), _square(), tolerance=0.2).passed


def test_the_difference_picture_is_red_where_they_differ_over_a_faded_a() -> None:
    a, b = _square(lo=29, hi=71), _square()
    picture = diff.difference_picture(a, b)
    ring = a.any(axis=-1) & ~b.any(axis=-1)
    assert (picture[ring] == (255, 0, 0)).all()
    assert (picture[~ring] == a[~ring] // 3).all()


def test_sizes_must_agree() -> None:
    with pytest.raises(diff.SizeError, match="differ in size: 100x100 and 50x50"):
        diff.compare(_square(), _square(size=50, lo=10, hi=20))


def test_pictures_are_read_from_png_and_both_ppms(tmp_path: Path) -> None:
    b = _square()
    Image.fromarray(b).save(tmp_path / "b.png")
    Image.fromarray(b).save(tmp_path / "b6.ppm")  # Pillow writes P6
    plain = "P3\n100 100\n255\n" + "\n".join(" ".join(map(str, px)) for px in b.reshape(-1, 3))
    (tmp_path / "b3.ppm").write_text(plain)
    for name in ("b.png", "b6.ppm", "b3.ppm"):
        assert np.array_equal(diff.read_picture(tmp_path / name), b), name


def test_unreadable_pictures_say_why(tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(diff.PictureError, match="notes.txt: not an image"):
        diff.read_picture(tmp_path / "notes.txt")
    with pytest.raises(diff.PictureError, match="missing.png: no such file"):
        diff.read_picture(tmp_path / "missing.png")
    (tmp_path / "cut.png").write_bytes((ROOT / "docs" / "images" / "04_lighting.png")
                                       .read_bytes()[:500])
    with pytest.raises(diff.PictureError, match="cut.png"):
        diff.read_picture(tmp_path / "cut.png")


@pytest.mark.parametrize("name", ["arm", "overlap", "tori"])
def test_moviola_matches_the_course_engines_references(name: str) -> None:
    ours = moviola.render_file(REFERENCE / f"{name}.mdl").image
    found = diff.compare(ours, diff.read_picture(REFERENCE / f"{name}.course.png"))
    assert found.passed, found.line()


def test_the_line_says_the_measures() -> None:
    found = diff.compare(_square(lo=29, hi=71), _square())
    assert found.line() == "interior 100.00%, outline 100.00%, 164 pixels differ (1.640%)"


def test_a_folder_gives_its_scripts_and_pictures(tmp_path: Path) -> None:
    for rel in ["alice/robot.mdl", "bob/robot.png", "bob/.git/x.png", "carol/notes.txt",
                "carol/a/robot.ppm", "diffs/alice.png"]:
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text("x")
    assert [p.relative_to(tmp_path).as_posix() for p in diff.found(
        [tmp_path], skip=[tmp_path / "diffs"])] == ["alice/robot.mdl", "bob/robot.png",
                                                    "carol/a/robot.ppm"]
