"""The textured fill against its naive twin, and tiny literal textures.

Triangles go in as one-face meshes turned counter-clockwise (``ccw_mesh``): the fill culls.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from moviola.geometry.textures import Texture, pyramid
from moviola.render.canvas import Canvas
from moviola.render.lighting import light_terms, scene_of
from moviola.render.primitives import fill_textured
from naive import naive_light_terms, naive_pixels, naive_textured
from render.drawing import assert_guards_clean, ccw_mesh, guarded_canvas, lit

W, H = 23, 17
SCENE = scene_of([50.0, 40.0, 30.0], [[0.0, 0.0, 1.0], [0.6, 0.0, 0.8]],
                 [[200.0, 180.0, 160.0], [0.0, 90.0, 255.0]])
SPECULAR = np.array([0.5, 0.4, 0.3, 4.0])
UNLIT = scene_of([0.0, 0.0, 0.0], [], [])

# On a 2**-20 grid (as test_fill's): naive_pixels' edge formula divides by differences of
# heights, and a difference near the smallest normal double overflows the slope, where the
# kernels clamp and the twin does not.
coordinate = st.floats(-4, W + 4).map(lambda v: round(v * 2**20) / 2**20)
height = st.floats(-4, H + 4).map(lambda v: round(v * 2**20) / 2**20)
point = st.tuples(coordinate, height, st.floats(-5, 5))
uv = st.floats(-3, 3)
weight = st.floats(0.25, 4)
corner = st.tuples(uv, uv, weight)  # u, v and q (as 1 / depth)
unit = st.floats(-1, 1)
normal = st.tuples(unit, unit, unit).filter(lambda n: sum(v * v for v in n) > 1e-2)


def area2(tri: tuple[tuple[float, float, float], ...]) -> float:
    (x0, y0, _), (x1, y1, _), (x2, y2, _) = tri
    return abs((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0))


@st.composite
def textures(draw: st.DrawFn) -> Texture:
    """A random image, 1 to 9 texels a side, as its pyramid."""
    w, h = draw(st.integers(1, 9)), draw(st.integers(1, 9))
    data = draw(st.binary(min_size=w * h * 3, max_size=w * h * 3))
    return pyramid(np.frombuffer(data, dtype=np.uint8).reshape(h, w, 3), "test")


def levels_of(texture: Texture) -> list[list[list[list[int]]]]:
    return [texture.level(k).tolist() for k in range(len(texture.levels))]


def fill(canvas: Canvas, tri: tuple, corners: tuple, shading: np.ndarray,
         texture: Texture, scene: object = SCENE) -> int:
    """One triangle, turned counter-clockwise, with (u q, v q, q) from ``corners``."""
    uvq = np.array([[u * q, v * q, q] for u, v, q in corners])
    points, faces, coords, shades = ccw_mesh(np.array([tri]), uvq[None], shading[None])
    return fill_textured(canvas, points, faces, coords, shades, scene, SPECULAR,  # type: ignore[arg-type]
                         texture)


def on_canvas(pixels: dict[tuple[int, int], list[float]]) -> dict[tuple[int, int], list[float]]:
    return {p: v for p, v in pixels.items() if 0 <= p[0] < W and 0 <= p[1] < H}


@given(st.tuples(point, point, point), st.tuples(corner, corner, corner), textures(),
       st.tuples(normal, normal, normal))
def test_lit_per_pixel_equals_naive(tri: tuple, corners: tuple, texture: Texture,
                                    normals: tuple) -> None:
    assume(area2(tri) > 4.0)
    canvas, color_big, zbuf_big = guarded_canvas(W, H)
    fill(canvas, tri, corners, np.array(normals), texture)
    assert_guards_clean(color_big, zbuf_big)
    uvq = [[u * q, v * q, q] for u, v, q in corners]
    expected = on_canvas(naive_textured(
        [list(p) for p in tri], uvq, levels_of(texture),
        lambda n: naive_light_terms(n, SCENE.ambient, SCENE.lights, SPECULAR[:3], 4.0),
        [list(n) for n in normals]))
    assert lit(canvas) == set(expected)
    _agree(canvas, expected)


@given(st.tuples(point, point, point), st.tuples(corner, corner, corner), textures(),
       st.lists(st.floats(0, 300), min_size=18, max_size=18))
def test_interpolated_light_equals_naive(tri: tuple, corners: tuple, texture: Texture,
                                         light: list[float]) -> None:
    assume(area2(tri) > 4.0)
    canvas = Canvas(W, H)
    shading = np.array(light).reshape(3, 6)
    fill(canvas, tri, corners, shading, texture)
    uvq = [[u * q, v * q, q] for u, v, q in corners]
    expected = on_canvas(naive_textured([list(p) for p in tri], uvq, levels_of(texture),
                                        lambda a: a, shading.tolist()))
    assert lit(canvas) == set(expected)
    _agree(canvas, expected)


def _agree(canvas: Canvas, expected: dict[tuple[int, int], list[float]]) -> None:
    """Each pixel is its naive colour, clamped and truncated, give or take one (the two sum
    the same terms in another order)."""
    for (x, y), want in expected.items():
        got = canvas.color[H - 1 - y, x].astype(float)
        wanted = np.floor(np.clip(want, 0, 255))
        assert np.all(np.abs(got - wanted) <= 1.0), ((x, y), got, want)


def test_light_terms_are_the_naive_ones() -> None:
    rng = np.random.default_rng(7)
    normals = rng.normal(size=(50, 3))
    got = light_terms(normals, SCENE, SPECULAR[:3])
    for n, row in zip(normals, got, strict=True):
        want = naive_light_terms(n, SCENE.ambient, SCENE.lights, SPECULAR[:3], 4.0)
        np.testing.assert_allclose(row, want, rtol=1e-12, atol=1e-9)


# --- literal textures ---------------------------------------------------------------------

# 2 x 2 texels, top row first: red, green over blue, white.
TEXELS = np.array([[[255, 0, 0], [0, 255, 0]], [[0, 0, 255], [255, 255, 255]]], np.uint8)
AMBIENT_ONLY = np.tile([255.0, 255.0, 255.0, 0.0, 0.0, 0.0], (3, 1))  # colour = texel


def square(canvas: Canvas, x0: float, y0: float, size: float, texture: Texture,
           q: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)) -> None:
    """A square from (x0, y0), ``size`` a side, as two triangles, the image upright on it."""
    corners = [(x0, y0, 0.0), (x0 + size, y0, 0.0), (x0 + size, y0 + size, 0.0),
               (x0, y0 + size, 0.0)]
    uv = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    for a, b, c in ((0, 1, 2), (0, 2, 3)):
        fill(canvas, (corners[a], corners[b], corners[c]),
             tuple((*uv[k], q[k]) for k in (a, b, c)), AMBIENT_ONLY, texture, UNLIT)


def test_texel_centres_show_their_texels_exactly() -> None:
    """Magnified three times (no mip level): the pixels on texel centres are those texels,
    the image's top row at the top, v = 0 at the bottom."""
    canvas = Canvas(6, 6)
    square(canvas, -0.5, -0.5, 6.0, pyramid(TEXELS, "t"))
    top, bottom = 6 - 1 - 4, 6 - 1 - 1  # world rows 4 and 1 as array rows
    assert canvas.color[top, 1].tolist() == [255, 0, 0]
    assert canvas.color[top, 4].tolist() == [0, 255, 0]
    assert canvas.color[bottom, 1].tolist() == [0, 0, 255]
    assert canvas.color[bottom, 4].tolist() == [255, 255, 255]
    # Between two texel centres: x = 2 is a third of the way from red to green (truncated).
    assert np.all(np.abs(canvas.color[top, 2].astype(int) - [170, 85, 0]) <= 1)


def test_two_triangles_cover_the_square_once_with_no_seam() -> None:
    canvas = Canvas(12, 12)
    image = np.zeros((8, 8, 3), np.uint8)
    image[..., 0] = np.arange(8)[None, :] * 30  # red grows to the right, green upwards
    image[..., 1] = np.arange(8)[::-1, None] * 30
    square(canvas, 0.3, 0.2, 11.0, pyramid(image, "g"))
    assert lit(canvas) == set(naive_pixels([(0.3, 0.2), (11.3, 0.2), (11.3, 11.2)])) | set(
        naive_pixels([(0.3, 0.2), (11.3, 11.2), (0.3, 11.2)]))
    red = canvas.color[1:-1, 1:-1, 0].astype(int)
    steps = np.diff(red, axis=1)
    assert steps.min() >= 0 and steps.max() <= 25  # smooth across the diagonal too


def test_a_far_square_is_the_mean_of_its_image() -> None:
    """A 64 x 64 image on 4 x 4 pixels: a footprint of 16 texels, level 4 (4 x 4); a 1 x 1
    footprint reaches the last level, the image's mean colour."""
    rng = np.random.default_rng(3)
    image = rng.integers(0, 256, size=(64, 64, 3), dtype=np.uint8)
    texture = pyramid(image, "r")
    canvas = Canvas(4, 4)
    square(canvas, -0.5, -0.5, 1.0, texture)  # the whole image on one pixel
    mean = texture.level(len(texture.levels) - 1)[0, 0]
    assert np.all(np.abs(canvas.color[3, 0].astype(int) - mean) <= 1)


def test_perspective_weights_bend_u_as_a_projection_does() -> None:
    """q (1 / depth) four times larger on the left: u = s / (4 - 3 s) at the fraction s of
    the way across (what a plane receding to the left gives), not s (affine)."""
    canvas = Canvas(128, 3)
    image = np.zeros((1, 64, 3), np.uint8)
    image[0, :, 0] = 4 * np.arange(64)  # red tells u: 4 (64 u - 1/2)
    square(canvas, -0.5, -0.5, 128.0, pyramid(image, "p"), q=(4.0, 1.0, 1.0, 4.0))
    s = (np.arange(128) + 0.5) / 128
    u = (canvas.color[1, :, 0] / 4 + 0.5) / 64
    inside = slice(8, 120)  # away from the ends, where repeat wrap blends both edges
    assert np.max(np.abs(u - s / (4 - 3 * s))[inside]) < 0.01
    assert np.max(np.abs(u - s)[inside]) > 0.2


def test_bad_textures_are_refused() -> None:
    texture = pyramid(TEXELS, "t")
    canvas = Canvas(4, 4)
    pts = np.zeros((3, 3))
    faces = np.array([[0, 1, 2]], np.int32)
    uvq = np.ones((3, 3))
    shade = np.zeros((3, 6))
    broken = Texture("x", texture.texels, np.array([[0, 3, 3]], dtype=np.int64))
    with pytest.raises(ValueError, match="not inside the texels"):
        fill_textured(canvas, pts, faces, uvq, shade, SCENE, SPECULAR, broken)
    with pytest.raises(ValueError, match="shading"):
        fill_textured(canvas, pts, faces, uvq, np.zeros((3, 4)), SCENE, SPECULAR, texture)
    with pytest.raises(ValueError, match="rows"):
        fill_textured(canvas, pts, faces, uvq[:2], shade, SCENE, SPECULAR, texture)


wild = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from(
    [0.0, -0.0, 1e-300, -1e300, 1e300, 8e307, 2.0**53 + 1]))


@given(st.lists(st.tuples(wild, wild, wild), min_size=3, max_size=3),
       st.lists(st.tuples(wild, wild, wild), min_size=3, max_size=3), textures())
def test_hostile_input_never_writes_outside_or_fails(tri: list, uvq: list,
                                                      texture: Texture) -> None:
    """Huge, tiny, infinite or NaN positions and coordinates: every write stays on the
    canvas, nothing raises (a sample at a non-finite coordinate is texel (0, 0)'s)."""
    canvas, color_big, zbuf_big = guarded_canvas(W, H)
    points = np.array(tri, dtype=np.float64)
    faces = np.array([[0, 1, 2], [0, 2, 1]], np.int32)
    with np.errstate(all="ignore"):
        fill_textured(canvas, points, faces, np.array(uvq, dtype=np.float64),
                      np.tile(np.abs(np.nan_to_num(points)), (1, 2)), UNLIT, SPECULAR, texture)
        fill_textured(canvas, points, faces, np.array(uvq, dtype=np.float64),
                      np.nan_to_num(points), SCENE, SPECULAR, texture)
    assert_guards_clean(color_big, zbuf_big)
