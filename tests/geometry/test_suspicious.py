"""Negative and zero sizes are warnings that say what is drawn instead, and the pictures bear
the words out (project issue "Experience, round 2", item 4)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import moviola
from moviola.compiler import compile_source
from moviola.geometry.solids import SOLIDS


def image(script: str) -> np.ndarray:
    return moviola.render_source("screen 80 80\nrotate x 25\nrotate y 20\n" + script,
                                 steps=12).image


def warnings(script: str) -> list[str]:
    return [d.message for d in compile_source(script).warnings]


size = st.integers(3, 30).map(float)


@pytest.mark.parametrize(("kind", "numbers", "index"), [
    ("sphere", "40 40 0 {}", 3), ("cylinder", "40 10 0 {} 30", 3), ("cone", "40 10 0 {} 30", 3),
    ("torus", "40 40 0 {} 25", 3), ("torus", "40 40 0 6 {}", 4), ("pyramid", "40 10 0 {} 30", 3),
])
@settings(max_examples=10)
@given(v=size)
def test_a_negative_radius_is_drawn_as_its_size(kind: str, numbers: str, index: int,
                                                v: float) -> None:
    negative = f"{kind} {numbers.format(-v)}"
    label = SOLIDS[kind].params[index - 2][0]  # center:3 takes numbers 0-2
    assert f"negative {kind} {label} {-v:g}: drawn as {label} {v:g}" in warnings(negative)
    assert np.array_equal(image(negative), image(f"{kind} {numbers.format(v)}"))


@settings(max_examples=20)
@given(w=size, h=size, d=size, axis=st.integers(0, 2))
def test_a_negative_box_size_extends_the_other_way(w: float, h: float, d: float,
                                                   axis: int) -> None:
    corner, sizes = [20.0, 60.0, 0.0], [w, h, d]
    moved = list(corner)
    moved[axis] += (-w, h, d)[axis]  # the box spans +x by w, -y by h, -z by d from its corner
    flipped = list(sizes)
    flipped[axis] = -sizes[axis]
    negative = "box " + " ".join(f"{v:g}" for v in corner + flipped)
    assert any("extends the other way" in m for m in warnings(negative))
    same = "box " + " ".join(f"{v:g}" for v in moved + sizes)
    assert np.array_equal(image(negative), image(same))


def test_a_negative_height_points_down() -> None:
    for kind in ("cone", "cylinder", "pyramid"):
        assert any("extends down" in m for m in warnings(f"{kind} 40 40 0 10 -20"))
        drawn = moviola.render_source(f"screen 80 80\n{kind} 40 40 0 10 -20").image
        rows = np.nonzero(drawn.any(axis=(1, 2)))[0]
        assert rows.min() >= 80 - 1 - 40  # every lit row is at or below the base (y <= 40)


@pytest.mark.parametrize("script", ["sphere 1 1 1 0", "box 0 0 0 5 0 5", "torus 0 0 0 0 4",
                                    "cone 0 0 0 0 3", "cylinder 0 0 0 2 0", "pyramid 0 0 0 0 4"])
def test_a_zero_size_is_a_warning(script: str) -> None:
    assert any("is 0" in m for m in warnings(script))


def test_ordinary_sizes_and_negative_points_say_nothing() -> None:
    script = ("sphere -250 -250 -9 10 box -5 -5 -5 1 2 3 torus -1 -1 -1 2 8 cone -3 -3 -3 1 2 "
              "cylinder -1 0 0 1 1 pyramid 0 -9 0 3 3")
    assert warnings(script) == []
