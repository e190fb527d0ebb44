"""``finish``: the material it makes, and ``shine`` in the rasterizer's flat and Gouraud modes."""

from __future__ import annotations

import numpy as np

import moviola
from moviola.compiler import compile_source
from moviola.program import ops

GLASS = "constants glass 0.1 0.2 0.3 0.1 0.2 0.3 0.1 0.2 0.3\n"


def _material(source: str) -> ops.Material:
    solid = next(op for op in compile_source(source).ops if isinstance(op, ops.Solid))
    return solid.material


def test_finish_before_or_after_the_constants_and_later_lines_add_up() -> None:
    after = _material(GLASS + "finish glass transmit 0.9\nsphere glass 0 0 0 1\n"
                      "finish glass ior 1.33 shine 20")
    before = _material("finish glass transmit 0.9 ior 1.33 shine 20\n" + GLASS
                       + "sphere glass 0 0 0 1")
    assert after == before
    assert (after.reflect, after.transmit, after.ior, after.shine) == (0.0, 0.9, 1.33, 20.0)


def test_no_finish_is_the_course_material() -> None:
    m = _material(GLASS + "sphere glass 0 0 0 1")
    assert (m.reflect, m.transmit, m.ior, m.shine) == (0.0, 0.0, ops.DEFAULT_IOR, 4.0)


def _one_colour(source: str) -> np.ndarray:
    image = moviola.render_source("screen 40 40\nlight 0 0 1 255 255 255\n" + source).image
    return np.unique(image.reshape(-1, 3), axis=0)


def test_shine_changes_the_highlight_of_a_flat_face_by_its_exponent() -> None:
    # A square facing a light at 60 degrees from the view: N.L = 0.5, R.V = 2(0.5)(1)... the
    # face normal is (0, 0, 1), L = (sin 60, 0, cos 60): R.V = 2 N.L N.z - L.z = 0.5.
    tilt = "light 0.8660254037844386 0 0.5 255 255 255\n"
    box = "box 5 35 0 30 30 10"
    colours = {}
    for shine in (4, 1, 10):
        src = (f"constants c 0 0.5 0.5 0 0.5 0.5 0 0.5 0.5\nfinish c shine {shine}\n"
               f"{tilt}{box.replace('box', 'box c')}")
        image = moviola.render_source("screen 40 40\n" + src).image
        colours[shine] = image[20, 20]
    for shine, rgb in colours.items():
        expected = 255 * 0.5 * 0.5 + 255 * 0.5 * 0.5 ** shine
        assert np.all(rgb == int(expected)), (shine, rgb, expected)


def test_shine_in_gouraud_is_the_exponent_of_every_vertex() -> None:
    src = ("constants c 0 0 1 0 0 1 0 0 1\nfinish c shine 40\nshading gouraud\n"
           "sphere c 20 20 0 15")
    sharp = moviola.render_source("screen 40 40\nlight 0 0 1 255 255 255\n" + src).image
    soft = moviola.render_source("screen 40 40\nlight 0 0 1 255 255 255\n"
                                 + src.replace("shine 40", "shine 4")).image
    # A narrower highlight: fewer bright pixels.
    assert (sharp > 128).sum() < (soft > 128).sum()


def test_shine_in_phong_is_the_exponent_of_every_pixel() -> None:
    # Per pixel, the fill lights the interpolated normal as lighting.shade does, with the
    # finish's exponent: a narrower highlight, the same peak.
    base = ("screen 40 40\nlight 0 0 1 255 255 255\nconstants c 0 0 1 0 0 1 0 0 1\n"
            "shading phong\nsphere c 20 20 0 15\n")
    sharp = moviola.render_source(base + "finish c shine 40").image
    soft = moviola.render_source(base).image
    assert (sharp > 128).sum() < (soft > 128).sum()
    assert sharp.max() == soft.max() == 255
