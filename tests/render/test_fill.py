"""Scanline fill with a z-buffer: pictures, and the fills against the naive half-open twin.

Triangles go in as one-face meshes turned counter-clockwise (``ccw_mesh``): the fills cull.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from moviola.render.canvas import Canvas
from moviola.render.lighting import scene_of, shade
from moviola.render.primitives import fill_flat, fill_gouraud, fill_phong
from naive import interpolate, is_degenerate, naive_fill, naive_pixels
from render.drawing import (
    assert_guards_clean,
    ccw_mesh,
    guarded_canvas,
    lit,
    literal,
    picture,
    tolerance,
)

W, H = 23, 17

Tri = tuple[tuple[float, float, float], ...]
SCENE = scene_of([50.0, 40.0, 30.0], [[0.0, 0.0, 1.0], [0.6, 0.0, 0.8]],
                 [[200.0, 180.0, 160.0], [0.0, 90.0, 255.0]])
MATERIAL = np.array([[0.2, 0.3, 0.4], [0.5, 0.6, 0.7], [0.8, 0.5, 0.2]])


UNLIT = np.array([[1.0, 1.0, 1.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])  # colour = ambient


def flat(canvas: Canvas, *tris: Tri, rgb: tuple[float, float, float] = (200, 100, 50)) -> int:
    """Fill ``tris`` in the colour ``rgb`` (the ambient light of a scene without lights, on a
    material with ka = 1); returns the faces dropped for non-finite coordinates."""
    points, faces = ccw_mesh(np.array(tris, dtype=np.float64))
    return fill_flat(canvas, points, points, faces, scene_of(rgb, [], []), UNLIT)


def gouraud(canvas: Canvas, tri: Tri, colors: np.ndarray) -> None:
    points, faces, vertex_colors = ccw_mesh(np.array([tri]), np.asarray(colors))
    fill_gouraud(canvas, points, faces, vertex_colors)


def phong(canvas: Canvas, tri: Tri, normals: np.ndarray) -> None:
    points, faces, vertex_normals = ccw_mesh(np.array([tri]), np.asarray(normals))
    fill_phong(canvas, points, faces, vertex_normals, SCENE, MATERIAL)


def xy(*points: tuple[float, float]) -> Tri:
    return tuple((x, y, 0.0) for x, y in points)


PICTURES = {
    "right triangle": (xy((0, 0), (6, 0), (0, 6)), """
        .......
        #......
        ##.....
        ###....
        ####...
        #####..
        ######."""),
    "fractional vertices": (xy((0.5, 0.5), (6.2, 2.5), (2.5, 6)), """
        .......
        ...#...
        ..###..
        ..####.
        ..###..
        .#.....
        ......."""),
    "vertices on pixel centres": (xy((3, 0), (6, 6), (0, 3)), """
        .......
        ....##.
        ..###..
        #####..
        .###...
        ..##...
        ......."""),
    "straddling the canvas": (xy((-10, -2), (30, -1), (3, 40)), """
        #######
        #######
        #######
        #######
        #######
        #######
        #######"""),
    "degenerate": (xy((0, 0), (3, 3), (6, 6)), """
        .......
        .......
        .......
        .......
        .......
        .......
        ......."""),
}


@pytest.mark.parametrize("name", PICTURES)
def test_literal_picture(name: str) -> None:
    tri, expected = PICTURES[name]
    for order in [(0, 1, 2), (2, 0, 1), (1, 0, 2)]:  # vertex order does not matter
        canvas = Canvas(7, 7)
        flat(canvas, tuple(tri[i] for i in order))
        assert picture(canvas) == literal(expected)


def test_clockwise_faces_are_culled() -> None:
    canvas = Canvas(7, 7)
    points = np.array(xy((0, 0), (0, 6), (6, 0)))  # clockwise seen from +z
    faces = np.array([[0, 1, 2]], dtype=np.int32)
    fill_flat(canvas, points, points, faces, scene_of((9, 9, 9), [], []), UNLIT)
    assert not lit(canvas)
    fill_flat(canvas, points, points, faces[:, ::-1], scene_of((9, 9, 9), [], []), UNLIT)
    assert lit(canvas) == set(naive_pixels(points))


def test_a_square_split_on_its_diagonal_is_covered_once() -> None:
    canvas = Canvas(7, 7)
    lower, upper = xy((1, 1), (6, 1), (6, 6)), xy((1, 1), (6, 6), (1, 6))
    flat(canvas, lower, rgb=(255, 0, 0))
    flat(canvas, upper, rgb=(0, 255, 0))
    red = "\n".join("".join("r" if px[0] else ("g" if px[1] else ".") for px in row)
                    for row in canvas.color)
    assert red == literal("""
        .......
        .ggggr.
        .gggrr.
        .ggrrr.
        .grrrr.
        .rrrrr.
        .......""")


# --- Property tests against the twin -------------------------------------------------------

def screen(v: float) -> float:
    """Screen coordinates on a 2**-20 grid: arbitrary-looking floats, but no subnormal-sized
    slivers whose plane gradients overflow (there no two float formulas agree)."""
    return round(v * 2**20) / 2**20


coordinate = st.one_of(
    st.integers(-12, 34).map(float),  # vertices on pixel centres, horizontal/vertical edges
    st.integers(-24, 68).map(lambda v: v / 2),
    st.floats(-12, 34).map(screen),
)
depth = st.floats(-100, 100)
point = st.tuples(coordinate, coordinate, depth)


@st.composite
def sliver(draw: st.DrawFn) -> Tri:
    """A thin triangle: the third vertex close to the segment between the first two."""
    a, b = draw(point), draw(point)
    t = draw(st.floats(-0.5, 1.5))
    off = draw(st.floats(-0.05, 0.05))
    return (a, b, (screen(a[0] + t * (b[0] - a[0]) + off), screen(a[1] + t * (b[1] - a[1]) - off),
                   draw(depth)))


@st.composite
def axis_edge(draw: st.DrawFn) -> Tri:
    """A triangle with a horizontal or a vertical edge."""
    a, c = draw(point), draw(point)
    b = (draw(coordinate), a[1], draw(depth)) if draw(st.booleans()) else (
        a[0], draw(coordinate), draw(depth))
    return (a, b, c)


triangle = st.one_of(st.tuples(point, point, point), sliver(), axis_edge())


def on_canvas(pixels: dict[tuple[int, int], float]) -> dict[tuple[int, int], float]:
    return {p: v for p, v in pixels.items() if 0 <= p[0] < W and 0 <= p[1] < H}


@given(triangle)
def test_flat_equals_naive(tri: Tri) -> None:
    canvas, color_big, zbuf_big = guarded_canvas(W, H)
    flat(canvas, tri, rgb=(300.7, -5.0, 127.9))
    assert_guards_clean(color_big, zbuf_big)
    expected = on_canvas(naive_fill(tri))
    assert lit(canvas) == set(expected)
    if expected:
        tol = tolerance(tri, [p[2] for p in tri])
        for (x, y), z in expected.items():
            assert abs(canvas.zbuf[H - 1 - y, x] - z) <= tol
            assert tuple(canvas.color[H - 1 - y, x]) == (255, 0, 127)  # truncated, clamped


channel = st.floats(-40, 300)
vertex_rgb = st.tuples(channel, channel, channel)


@given(triangle, st.tuples(vertex_rgb, vertex_rgb, vertex_rgb))
def test_gouraud_equals_naive(tri: Tri, colors: tuple[tuple[float, ...], ...]) -> None:
    canvas = Canvas(W, H)
    gouraud(canvas, tri, np.array(colors))
    expected = on_canvas(naive_fill(tri))
    assert lit(canvas) == set(expected)
    if not expected:
        return
    # Truncation makes a colour a step function: a float error may flip it by one.
    tol = 1.0 + tolerance(tri, [v for rgb in colors for v in rgb])
    for x, y in expected:
        want = [min(max(v, 0.0), 255.0) for v in interpolate(tri, colors, x, y)]
        got = canvas.color[H - 1 - y, x].astype(float)
        assert np.all(np.abs(got - np.floor(want)) <= tol), (got, want)


def test_gouraud_constant_colour_is_exact() -> None:
    canvas = Canvas(W, H)
    tri = ((1.3, 0.2, 0.0), (20.7, 5.5, 3.0), (7.1, 16.2, -2.0))
    gouraud(canvas, tri, np.full((3, 3), 99.99))
    assert np.all(canvas.color[canvas.zbuf != -np.inf] == 99)
    assert lit(canvas) == set(naive_pixels(tri))


unit_component = st.floats(-1, 1)
normal = st.tuples(unit_component, unit_component, unit_component).filter(
    lambda n: sum(v * v for v in n) > 1e-6)


@given(triangle, st.tuples(normal, normal, normal))
def test_phong_equals_shade_of_the_interpolated_normal(
        tri: Tri, normals: tuple[tuple[float, ...], ...]) -> None:
    canvas = Canvas(W, H)
    phong(canvas, tri, np.array(normals))
    expected = on_canvas(naive_fill(tri))
    assert lit(canvas) == set(expected)
    if not expected:
        return
    pixels = sorted(expected)
    interpolated = np.array([interpolate(tri, normals, x, y) for x, y in pixels])
    # Where the interpolated normal nearly vanishes its direction is ill-defined; skip those.
    keep = np.linalg.norm(interpolated, axis=1) > 1e-3
    want = np.floor(shade(interpolated, SCENE, MATERIAL))
    got = np.array([canvas.color[H - 1 - y, x] for x, y in pixels], dtype=float)
    assert np.all(np.abs(got - want)[keep] <= 1.0)


def test_phong_with_equal_vertex_normals_is_exactly_shade() -> None:
    canvas = Canvas(W, H)
    tri = ((1.3, 0.2, 0.0), (20.7, 5.5, 3.0), (7.1, 16.2, -2.0))
    n = np.array([0.3, -0.4, 0.8])
    phong(canvas, tri, np.tile(n, (3, 1)))
    want = np.floor(shade(n[None], SCENE, MATERIAL))[0]
    written = canvas.color[canvas.zbuf != -np.inf]
    assert len(written) == len(naive_pixels(tri)) > 0
    assert np.all(written == want)


# --- Shared edges: no gaps, no double coverage ---------------------------------------------

grid = st.integers(-8, 120).map(lambda v: v / 4)  # exact in binary, so exact tests are fair
grid_point = st.tuples(grid, grid)


# Exact in float64: grid coordinates have 2 fractional bits and small magnitudes.
CENTRES_X, CENTRES_Y = np.meshgrid(np.arange(W, dtype=float), np.arange(H - 1, -1, -1.0))


def orient(a: tuple[float, float], b: tuple[float, float],
           c: tuple[float, float] | tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Twice the signed area of (a, b, c); c may be arrays of points."""
    return np.asarray((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))


def strictly_inside(tri: tuple[tuple[float, float], ...]) -> np.ndarray:
    """(H, W) mask (array rows, top first) of pixel centres strictly inside the triangle."""
    signs = [orient(tri[i], tri[(i + 1) % 3], (CENTRES_X, CENTRES_Y)) for i in range(3)]
    return ((signs[0] > 0) & (signs[1] > 0) & (signs[2] > 0)) | (
        (signs[0] < 0) & (signs[1] < 0) & (signs[2] < 0))


def on_open_segment(a: tuple[float, float], c: tuple[float, float]) -> np.ndarray:
    """(H, W) mask of pixel centres on the segment a-c, strictly between its ends."""
    along = (CENTRES_X - a[0]) * (c[0] - a[0]) + (CENTRES_Y - a[1]) * (c[1] - a[1])
    length2 = (c[0] - a[0]) ** 2 + (c[1] - a[1]) ** 2
    return (orient(a, c, (CENTRES_X, CENTRES_Y)) == 0) & (along > 0) & (along < length2)


def coverage(tris: list[Tri]) -> np.ndarray:
    """How many of the triangles wrote each pixel (each drawn on its own canvas)."""
    count = np.zeros((H, W), dtype=int)
    for tri in tris:
        canvas = Canvas(W, H)
        flat(canvas, tri)
        count += canvas.zbuf != -np.inf
    return count


@given(grid_point, grid_point, grid_point, grid_point)
def test_quad_split_on_a_diagonal(a: tuple[float, float], b: tuple[float, float],
                                  c: tuple[float, float], d: tuple[float, float]) -> None:
    # b and d strictly on opposite sides of the diagonal a-c: the halves only share a-c.
    assume(orient(a, c, b) * orient(a, c, d) < 0)
    count = coverage([xy(a, b, c), xy(a, c, d)])
    assert count.max() <= 1, "double coverage"
    interior = strictly_inside((a, b, c)) | strictly_inside((a, c, d)) | on_open_segment(a, c)
    assert np.all(count[interior] == 1), "gap"


@given(grid_point, st.lists(st.floats(0, 2 * math.pi), min_size=3, max_size=9, unique=True),
       st.lists(st.integers(8, 60), min_size=9, max_size=9))
def test_fan_around_a_point(centre: tuple[float, float], angles: list[float],
                            radii: list[int]) -> None:
    angles = sorted(angles)
    gaps = [(angles[(i + 1) % len(angles)] - angles[i]) % (2 * math.pi)
            for i in range(len(angles))]
    assume(max(gaps) < math.pi - 0.05)  # a star-shaped fan closes around the centre
    ring = [(round(4 * (centre[0] + r / 4 * math.cos(t))) / 4,
             round(4 * (centre[1] + r / 4 * math.sin(t))) / 4)
            for t, r in zip(angles, radii, strict=False)]
    pieces = [(centre, ring[i], ring[(i + 1) % len(ring)]) for i in range(len(ring))]
    assume(all(orient(*piece) > 0 for piece in pieces))
    count = coverage([xy(*piece) for piece in pieces])
    assert count.max() <= 1, "double coverage"
    # Pixel centres strictly inside a piece, or on an open spoke (the pieces on its two
    # sides both have positive orientation, so the spoke is inside the fan).
    interior = np.zeros((H, W), dtype=bool)
    for piece in pieces:
        interior |= strictly_inside(piece) | on_open_segment(centre, piece[1])
    assert np.all(count[interior] == 1), "gap"


@given(st.tuples(point, point, point), st.tuples(point, point, point), st.booleans())
def test_z_buffer_order_independence(a: Tri, b: Tri, a_in_front: bool) -> None:
    # Separate the depths: a's z in [200, 300], b's in [-300, -200] (or the other way round).
    shift = 250.0 if a_in_front else -250.0
    a = tuple((x, y, shift + z / 2) for x, y, z in a)
    b = tuple((x, y, -shift + z / 2) for x, y, z in b)
    forward, backward = Canvas(W, H), Canvas(W, H)
    flat(forward, a, rgb=(255, 0, 0))
    flat(forward, b, rgb=(0, 0, 255))
    flat(backward, b, rgb=(0, 0, 255))
    flat(backward, a, rgb=(255, 0, 0))
    assert np.array_equal(forward.color, backward.color)
    assert np.array_equal(forward.zbuf, backward.zbuf)


def test_equal_depth_goes_to_the_later_draw() -> None:
    canvas = Canvas(7, 7)
    tri = xy((0, 0), (7, 0), (0, 7))
    flat(canvas, tri, rgb=(255, 0, 0))
    flat(canvas, tri, rgb=(0, 255, 0))
    assert np.all(canvas.color[canvas.zbuf != -np.inf] == [0, 255, 0])


def test_a_mesh_draws_every_face() -> None:
    canvas = Canvas(W, H)
    tris = [xy((0, 0), (5, 0), (0, 5)), xy((10, 10), (15, 10), (10, 15))]
    flat(canvas, *tris)
    assert lit(canvas) == set(naive_pixels(tris[0])) | set(naive_pixels(tris[1]))


@pytest.mark.parametrize("tri", [xy((0, 0), (3, 3), (6, 6)), xy((2, 2), (2, 2), (2, 2)),
                                 xy((0, 3), (9, 3), (4, 3)), xy((4, 0), (4, 9), (4, 5))])
def test_degenerate_triangles_draw_nothing(tri: Tri) -> None:
    assert is_degenerate(tri)
    canvas = Canvas(W, H)
    flat(canvas, tri)
    assert not lit(canvas)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("slot", range(9))
def test_non_finite_triangles_are_skipped(bad: float, slot: int) -> None:
    coords = [1.0, 1.0, 0.0, 15.0, 2.0, 0.0, 5.0, 12.0, 0.0]
    coords[slot] = bad
    canvas, color_big, zbuf_big = guarded_canvas(W, H)
    points = np.array(coords).reshape(3, 3)
    faces = np.array([[0, 1, 2]], dtype=np.int32)
    assert fill_flat(canvas, points, points, faces, SCENE, MATERIAL) == 1
    assert not lit(canvas)
    assert_guards_clean(color_big, zbuf_big)


HUGE = [xy((-1e300, -1e300), (1e300, -1e300), (0, 1e300)),
        xy((-1e300, 8.5), (1e300, 8.5), (3, 1e300)),
        xy((-1e300, 8.5), (1e300, 8.5), (3, -1e300)),
        xy((5.5, -1e300), (5.5, 1e300), (1e300, 0)),
        xy((1e308, 1e308), (-1e308, 1e308), (0, -1e308)),
        xy((1e300, 1e300), (1e300 + 1e290, 1e300), (1e300, 1e300 + 1e290)),
        xy((-3e9, -4e9), (5e9, 1.0), (2.0, 7e9))]


@pytest.mark.parametrize("tri", HUGE)
def test_huge_coordinates_stay_on_canvas_and_finish(tri: Tri) -> None:
    canvas, color_big, zbuf_big = guarded_canvas(W, H)
    flat(canvas, tri, rgb=(1.0, 2.0, 3.0))
    gouraud(canvas, tri, np.full((3, 3), 7.0))
    phong(canvas, tri, np.tile([0.0, 0.0, 1.0], (3, 1)))
    assert_guards_clean(color_big, zbuf_big)


def test_huge_triangle_covering_the_canvas_fills_it() -> None:
    canvas = Canvas(W, H)
    tri = ((-1e300, -1e300, 5.0), (1e300, -1e300, 5.0), (0.0, 1e300, 5.0))
    flat(canvas, tri, rgb=(9.0, 9.0, 9.0))
    assert np.all(canvas.zbuf == 5.0)
    half = xy((-1e300, 8.5), (1e300, 8.5), (3, 1e300))
    canvas = Canvas(W, H)
    flat(canvas, half)
    assert lit(canvas) == {(x, y) for x in range(W) for y in range(9, H)}
