"""Sampling on a floor seen in perspective, against the exact answer of each pixel's ray:
which texel (perspective-correct interpolation: a checkerboard's lines stay straight, where
affine interpolation bends them), and which mip level (the footprint of the pixel), in the
rasterizer and the ray tracer alike."""

from __future__ import annotations

import numpy as np
import pytest

from moviola.geometry.textures import QUAD_FACES, Texture, pyramid, quad_skin
from moviola.program import ops
from moviola.raytrace.tracer import RayTracer
from moviola.render import camera, lighting, primitives
from moviola.render.canvas import Canvas
from moviola.render.rasterizer import Rasterizer

W, H = 240, 180
# A floor (y = 0) from x = -200 to 200, z = 100 (v = 0, near) to z = -700 (v = 1, far).
FLOOR = np.array([[-200.0, 0.0, 100.0], [200.0, 0.0, 100.0], [200.0, 0.0, -700.0],
                  [-200.0, 0.0, -700.0]])
CAMERA = ops.Camera((0.0, 120.0, 250.0), (0.0, 0.0, -200.0), 300.0)
VIEW = camera.perspective(CAMERA, W, H)
AMBIENT = lighting.scene_of([255.0, 255.0, 255.0], [], [])  # a pixel is its texel
CELLS = 8


def checkerboard(cell: int = 32) -> Texture:
    j, i = np.indices((CELLS * cell, CELLS * cell)) // cell
    white = (i + (CELLS - 1 - j)) % 2 == 0  # white in the bottom-left cell
    image = np.repeat(np.where(white, 255, 0).astype(np.uint8)[..., None], 3, axis=2)
    return pyramid(image, "checker")


def exact_uv(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(u, v) where the ray through screen (x, y) meets the floor: the answer."""
    d = np.stack([(x - W / 2) / VIEW.focal, (y - H / 2) / VIEW.focal, -np.ones_like(x)], -1)
    world = d @ np.array([VIEW.right, VIEW.up, VIEW.back])
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -VIEW.eye[1] / world[..., 1]
    t = np.where(t > 0, t, np.nan)  # rays above the horizon meet no floor
    point = np.asarray(VIEW.eye) + t[..., None] * world
    return (point[..., 0] + 200.0) / 400.0, (100.0 - point[..., 2]) / 800.0


def draw(renderer: str, texture: Texture) -> np.ndarray:
    canvas = Canvas(W, H)
    target = (Rasterizer(canvas, VIEW, AMBIENT) if renderer == "rasterizer"
              else RayTracer(canvas, VIEW, AMBIENT))
    target.draw_mesh(FLOOR, QUAD_FACES, ops.DEFAULT_MATERIAL, "flat", quad_skin(texture))
    target.finish()
    return canvas.color[..., 0].astype(float)


def affine(texture: Texture) -> np.ndarray:
    """What interpolating (u, v) across the screen would draw: q = 1 at every corner."""
    canvas = Canvas(W, H)
    screen = camera.view_to_screen(VIEW, camera.to_view(VIEW, FLOOR))
    corners = np.arange(6)
    tris = screen[QUAD_FACES.ravel()]
    uv = quad_skin(texture).uv.reshape(-1, 2)
    uvq = np.concatenate([uv, np.ones((6, 1))], axis=1)
    shade = np.tile([255.0, 255.0, 255.0, 0.0, 0.0, 0.0], (6, 1))
    primitives.fill_textured(canvas, tris, corners.reshape(2, 3).astype(np.int32), uvq, shade,
                             AMBIENT, np.array([0.0, 0.0, 0.0, 4.0]), texture)
    return canvas.color[..., 0].astype(float)


def pixel_grid() -> tuple[np.ndarray, np.ndarray]:
    """Screen x, y of every pixel centre, as arrays (H, W) in the canvas's row order."""
    cols, rows = np.meshgrid(np.arange(W, dtype=float), np.arange(H, dtype=float))
    return cols, (H - 1) - rows


def crossings(image: np.ndarray, rows: range, near: np.ndarray) -> np.ndarray:
    """For each row, the x (sub-pixel) where the brightness crosses 128 nearest ``near``."""
    out = []
    for row, guess in zip(rows, near, strict=True):
        line = image[row]
        xs = np.flatnonzero((line[:-1] < 128) != (line[1:] < 128))
        found = xs + (128 - line[xs]) / (line[xs + 1] - line[xs])
        out.append(found[np.argmin(np.abs(found - guess))] if len(found) else np.nan)
    return np.array(out)


@pytest.mark.parametrize("renderer", ["rasterizer", "ray tracer"])
def test_each_pixel_shows_the_cell_its_ray_meets(renderer: str) -> None:
    image = draw(renderer, checkerboard())
    x, y = pixel_grid()
    u, v = exact_uv(x, y)
    inside = (u > 0) & (u < 1) & (v > 0) & (v < 0.45)  # near half: cells many pixels wide
    # Away from a cell's edges (a pixel's footprint, and bilinear's half texel), the colour
    # is the cell's.
    du = np.abs(np.gradient(u, axis=1)) + np.abs(np.gradient(u, axis=0))
    dv = np.abs(np.gradient(v, axis=1)) + np.abs(np.gradient(v, axis=0))
    fu, fv = (u * CELLS) % 1, (v * CELLS) % 1
    clear = (np.minimum(fu, 1 - fu) > 1.5 * CELLS * du + 0.02) & (
        np.minimum(fv, 1 - fv) > 1.5 * CELLS * dv + 0.02)
    white = (np.floor(u * CELLS) + np.floor(v * CELLS)) % 2 == 0
    judged = inside & clear
    assert judged.sum() > 5000
    assert np.all(np.where(white, image > 250, image < 5)[judged])


def test_checker_lines_stay_straight_and_affine_interpolation_bends_them() -> None:
    """A line of the board (u = 5/8, x = 50 on the floor) is straight in space, so straight
    on the screen: its crossings row by row fit a line within a fraction of a pixel. Drawn
    with (u, v) interpolated across the screen, it bends where the quad's two triangles meet."""
    x, y = pixel_grid()
    u, v = exact_uv(x, y)
    rows = range(100, 172)  # the floor's near part, both triangles
    guess = np.array([x[r][np.nanargmin(np.abs(u[r] - 0.625))] for r in rows])
    right = crossings(draw("rasterizer", checkerboard()), rows, guess)
    bent = crossings(affine(checkerboard()), rows, guess)

    def worst(xs: np.ndarray) -> float:
        ys = np.array(rows, dtype=float)
        assert np.isfinite(xs).sum() > 0.9 * len(xs)
        ok = np.isfinite(xs)
        fit = np.polyval(np.polyfit(ys[ok], xs[ok], 1), ys[ok])
        return float(np.max(np.abs(xs[ok] - fit)))

    assert worst(right) < 0.5
    assert np.max(np.abs(right - guess)) < 1.0  # and it is where the exact line is
    assert worst(bent) > 3.0


def level_coded(size: int = 256) -> Texture:
    """A texture whose level k is all grey 30 k: a pixel's grey over 30 is the level it read
    (between two: trilinear's blend, so its lambda)."""
    base = pyramid(np.zeros((size, size, 3), np.uint8), "levels")
    texels = base.texels.copy()
    for k, (offset, w, h) in enumerate(base.levels.tolist()):
        texels[offset:offset + w * h * 3] = 30 * k
    return Texture("levels", texels, base.levels)


@pytest.mark.parametrize("renderer", ["rasterizer", "ray tracer"])
def test_the_mip_level_follows_the_footprint_on_a_receding_plane(renderer: str) -> None:
    """lambda = log2 of a pixel's footprint in texels (the larger of its two sides), from the
    exact mapping's derivatives: 0 near the camera where the image is magnified, growing with
    the distance (the far end's footprint is many texels)."""
    texture = level_coded()
    measured = draw(renderer, texture) / 30.0
    x, y = pixel_grid()
    h = 1e-3
    u, v = exact_uv(x, y)
    dux, dvx = [(a - b) / (2 * h) for a, b in zip(exact_uv(x + h, y), exact_uv(x - h, y),
                                                   strict=True)]
    duy, dvy = [(a - b) / (2 * h) for a, b in zip(exact_uv(x, y + h), exact_uv(x, y - h),
                                                   strict=True)]
    size = texture.width
    rho2 = np.maximum((dux * size) ** 2 + (dvx * size) ** 2, (duy * size) ** 2 + (dvy * size) ** 2)
    expected = np.clip(0.5 * np.log2(rho2), 0.0, len(texture.levels) - 1)
    inside = (u > 0.01) & (u < 0.99) & (v > 0.01) & (v < 0.99)
    assert inside.sum() > 10000
    assert expected[inside].min() == 0.0 and expected[inside].max() > 3.0  # a real range
    # grey is truncated to a whole number: up to 1/30 of a level below the blend
    error = (measured - expected)[inside]
    assert error.max() <= 0.01 and error.min() >= -1 / 30 - 0.01
