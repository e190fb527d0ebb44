"""Bresenham with z: literal pictures per octant, and the kernel against the notes' twin."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from moviola.render.canvas import Canvas
from moviola.render.primitives import draw_segments, new_counts
from naive import naive_line, naive_line_z
from render.drawing import assert_guards_clean, guarded_canvas, lit, literal, picture

W, H = 23, 17  # not square, so a swapped width/height shows


def draw(canvas: Canvas, *segments: tuple[float, ...]) -> np.ndarray:
    """Draw (x0, y0, x1, y1) or (x0, y0, z0, x1, y1, z1) segments in white, one batch;
    returns the counts (``primitives.COUNTS``)."""
    rows = []
    for s in segments:
        x0, y0, z0, x1, y1, z1 = s if len(s) == 6 else (s[0], s[1], 0.0, s[2], s[3], 0.0)
        rows.append([[x0, y0, z0], [x1, y1, z1]])
    counts = new_counts()
    draw_segments(canvas, np.array(rows, dtype=np.float64), np.array([255, 255, 255]), counts)
    return counts


def seven(*segments: tuple[float, ...]) -> str:
    canvas = Canvas(7, 7)
    draw(canvas, *segments)
    return picture(canvas)


OCTANTS = {
    "octant 1": ((0, 0, 6, 2), """
        .......
        .......
        .......
        .......
        .....##
        ..###..
        ##....."""),
    "octant 2": ((0, 0, 2, 6), """
        ..#....
        ..#....
        .#.....
        .#.....
        .#.....
        #......
        #......"""),
    "octant 3": ((6, 0, 4, 6), """
        ....#..
        ....#..
        .....#.
        .....#.
        .....#.
        ......#
        ......#"""),
    "octant 4": ((6, 0, 0, 2), """
        .......
        .......
        .......
        .......
        ##.....
        ..###..
        .....##"""),
    "octant 5": ((6, 6, 0, 4), """
        .....##
        ..###..
        ##.....
        .......
        .......
        .......
        ......."""),
    "octant 6": ((6, 6, 4, 0), """
        ......#
        ......#
        .....#.
        .....#.
        .....#.
        ....#..
        ....#.."""),
    "octant 7": ((0, 6, 2, 0), """
        #......
        #......
        .#.....
        .#.....
        .#.....
        ..#....
        ..#...."""),
    "octant 8": ((0, 6, 6, 4), """
        ##.....
        ..###..
        .....##
        .......
        .......
        .......
        ......."""),
    # d == 0 at every other step: the minor coordinate stays on a tie, in both directions.
    "tie rising": ((0, 0, 6, 3), """
        .......
        .......
        .......
        ......#
        ....##.
        ..##...
        ##....."""),
    "tie falling": ((0, 3, 6, 0), """
        .......
        .......
        .......
        ##.....
        ..##...
        ....##.
        ......#"""),
    "horizontal": ((1, 3, 5, 3), """
        .......
        .......
        .......
        .#####.
        .......
        .......
        ......."""),
    "vertical": ((2, 6, 2, 1), """
        ..#....
        ..#....
        ..#....
        ..#....
        ..#....
        ..#....
        ......."""),
    "diagonal": ((0, 6, 6, 0), """
        #......
        .#.....
        ..#....
        ...#...
        ....#..
        .....#.
        ......#"""),
    "single pixel, rounded": ((3.4, 2.4, 2.6, 1.6), """
        .......
        .......
        .......
        .......
        ...#...
        .......
        ......."""),
    "clipped at both ends": ((-5, -1, 12, 5), """
        .......
        .......
        .......
        .....##
        ...##..
        ###....
        ......."""),
}


@pytest.mark.parametrize("name", OCTANTS)
def test_literal_picture(name: str) -> None:
    segment, expected = OCTANTS[name]
    assert seven(segment) == literal(expected)
    x0, y0, x1, y1 = segment
    assert seven((x1, y1, x0, y0)) == literal(expected), "reversed segment differs"


def test_clipped_picture_matches_the_naive_line() -> None:
    expected = {p for p in naive_line(-5, -1, 12, 5) if 0 <= p[0] < 7 and 0 <= p[1] < 7}
    canvas = Canvas(7, 7)
    draw(canvas, (-5, -1, 12, 5))
    assert lit(canvas) == expected


coordinate = st.one_of(
    st.integers(-40, 60).map(float),
    st.integers(-80, 120).map(lambda v: v / 2),  # rounding ties: floor(v + 0.5)
    st.floats(-40, 60, allow_nan=False),
)


def check_against_naive(x0: float, y0: float, z0: float, x1: float, y1: float,
                        z1: float) -> None:
    canvas, color_big, zbuf_big = guarded_canvas(W, H)
    counts = draw(canvas, (x0, y0, z0, x1, y1, z1))
    assert_guards_clean(color_big, zbuf_big)
    expected = {(x, y): z for x, y, z in naive_line_z(x0, y0, z0, x1, y1, z1)
                if 0 <= x < W and 0 <= y < H}
    assert lit(canvas) == set(expected)
    # One segment on an empty canvas: each of its on-canvas pixels is written once.
    assert counts.tolist() == [0, 0, 0, len(expected), 1]
    for (x, y), z in expected.items():
        assert canvas.zbuf[H - 1 - y, x] == pytest.approx(z, rel=1e-12, abs=1e-12)
        assert tuple(canvas.color[H - 1 - y, x]) == (255, 255, 255)


@given(coordinate, coordinate, st.floats(-100, 100), coordinate, coordinate,
       st.floats(-100, 100))
def test_kernel_equals_naive_on_and_off_canvas(x0: float, y0: float, z0: float, x1: float,
                                                y1: float, z1: float) -> None:
    check_against_naive(x0, y0, z0, x1, y1, z1)


@given(st.integers(0, 7), st.integers(0, 60), st.integers(0, 60), coordinate, coordinate)
def test_every_octant_against_naive(octant: int, major: int, minor_raw: int, x0: float,
                                    y0: float) -> None:
    """Each octant (and its boundary slopes 0, 1, infinity) from a random start."""
    minor = min(minor_raw, major)
    dx, dy = [(major, minor), (minor, major), (-minor, major), (-major, minor),
              (-major, -minor), (-minor, -major), (minor, -major), (major, -minor)][octant]
    check_against_naive(x0, y0, 1.0, x0 + dx, y0 + dy, -2.0)


@given(st.integers(-3000, 3000), st.integers(-3000, 3000), st.integers(-3000, 3000),
       st.integers(-3000, 3000))
def test_long_off_canvas_segments_are_clipped_exactly(x0: int, y0: int, x1: int,
                                                      y1: int) -> None:
    """Clipping starts mid-line with the closed-form minor offset and decision variable."""
    check_against_naive(x0 / 4, y0 / 4, 0.0, x1 / 4, y1 / 4, 0.0)


@given(st.floats(-30, 50), st.floats(-30, 50), st.floats(-30, 50), st.floats(-30, 50))
def test_direction_does_not_matter(x0: float, y0: float, x1: float, y1: float) -> None:
    forward, backward = Canvas(W, H), Canvas(W, H)
    draw(forward, (x0, y0, 1.0, x1, y1, 5.0))
    draw(backward, (x1, y1, 5.0, x0, y0, 1.0))
    assert np.array_equal(forward.zbuf, backward.zbuf)


def test_both_endpoints_drawn_with_their_z() -> None:
    canvas = Canvas(W, H)
    draw(canvas, (2, 3, -1.0, 12, 7, 4.0))
    assert canvas.zbuf[H - 1 - 3, 2] == -1.0
    assert canvas.zbuf[H - 1 - 7, 12] == 4.0
    assert canvas.zbuf[H - 1 - 5, 7] == pytest.approx(1.5)


def test_z_test_per_pixel_and_ties_go_to_the_later_draw() -> None:
    canvas = Canvas(7, 7)
    edges = np.array([[[0, 3, 1.0], [6, 3, 1.0]], [[3, 0, 2.0], [3, 6, 0.0]],
                      [[0, 3, 1.0], [6, 3, 1.0]]])
    colors = np.array([[10, 0, 0], [0, 20, 0], [0, 0, 30]], dtype=np.uint8)
    draw_segments(canvas, edges, colors)
    row = 7 - 1 - 3
    assert tuple(canvas.color[row, 0]) == (0, 0, 30)  # tie: later horizontal wins
    assert canvas.zbuf[row, 3] == 1.0 and tuple(canvas.color[row, 3]) == (0, 0, 30)
    assert tuple(canvas.color[7 - 1 - 1, 3]) == (0, 20, 0)  # the vertical alone at y = 1
    assert canvas.zbuf[7 - 1 - 1, 3] == pytest.approx(2.0 - 1.0 / 3.0)


BAD = [math.nan, math.inf, -math.inf]


@pytest.mark.parametrize("bad", BAD)
@pytest.mark.parametrize("slot", range(6))
def test_non_finite_segments_are_skipped(bad: float, slot: int) -> None:
    canvas, color_big, zbuf_big = guarded_canvas(W, H)
    coords = [1.0, 1.0, 0.0, 9.0, 5.0, 0.0]
    coords[slot] = bad
    counts = draw(canvas, tuple(coords), (0, 0, 0, 0))
    assert lit(canvas) == {(0, 0)}
    assert counts.tolist() == [0, 0, 0, 1, 1]  # the skipped segment is not drawn
    assert_guards_clean(color_big, zbuf_big)


HUGE = [(-1e300, 8, 1e300, 8), (5, 1e300, 5, -1e300), (1, 1e300, 2, -1e300),
        (-1e300, 1e300, 1e300, -1e300), (-1e300, -1e300, 1e300, 1e300), (1e300, 1e300, 3, 3),
        (-1e300, 3, 2e300, 4), (1e308, 5, -1e308, 5), (3e9, 4e9, -5e9, -6e9),
        (1e300, -1e300, 1e300, 1e300), (-1e300, -5, 1e300, -5)]


@pytest.mark.parametrize("segment", HUGE)
def test_huge_coordinates_stay_on_canvas_and_finish(segment: tuple[float, ...]) -> None:
    canvas, color_big, zbuf_big = guarded_canvas(W, H)
    draw(canvas, segment)
    assert_guards_clean(color_big, zbuf_big)
    assert len(lit(canvas)) <= W + H


def test_huge_axis_aligned_segments_are_exact() -> None:
    canvas = Canvas(W, H)
    draw(canvas, (-1e300, 8, 1e300, 8), (5, 1e300, 5, -1e300), (1, 1e300, 2, -1e300))
    row8 = {(x, 8) for x in range(W)}
    col5 = {(5, y) for y in range(H)}
    # x = 1.5 along the whole canvas height: rounds to column 2
    col2 = {(2, y) for y in range(H)}
    assert lit(canvas) == row8 | col5 | col2


def test_batch_with_per_segment_colours() -> None:
    canvas = Canvas(7, 7)
    edges = np.array([[[0, 0, 0], [6, 0, 0]], [[0, 6, 0], [6, 6, 0]]], dtype=np.float64)
    draw_segments(canvas, edges, np.array([[255, 0, 0], [0, 0, 255]], dtype=np.uint8))
    assert np.all(canvas.color[6] == [255, 0, 0])
    assert np.all(canvas.color[0] == [0, 0, 255])
    assert not canvas.color[1:6].any()


def test_every_small_integer_segment_exhaustively() -> None:
    """All segments with integer ends in [-4, 10]^2 on a 7x7 canvas: every clip start, on and
    off ties (d == 0), in every octant, equals the naive line."""
    canvas = Canvas(7, 7)
    ends = range(-4, 11)
    for x0 in ends:
        for y0 in ends:
            for x1 in ends:
                for y1 in ends:
                    canvas.clear()
                    draw(canvas, (x0, y0, x1, y1))
                    expected = {p for p in naive_line(x0, y0, x1, y1)
                                if 0 <= p[0] < 7 and 0 <= p[1] < 7}
                    assert lit(canvas) == expected, (x0, y0, x1, y1)
