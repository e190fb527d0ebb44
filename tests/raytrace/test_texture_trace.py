"""The ray tracer samples textures as the rasterizer does: a textured scene's interior pixels
agree within 2 per channel on at least 99% of them (orthographic under the default light,
where both use the same view vector; in perspective lit by the ambient light alone, where
the rasterizer's view vector is (0, 0, 1) and the tracer's the ray's), magnified and
minified, with and without --aa; and it samples them at every bounce of a mirror."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import moviola
from raytrace.tracing import near
from textured import UNLIT, checker, quadrants

SCENE = """screen 200 160
{lights}
{camera}
shading {mode}
push move 100 80 0 rotate x -25 rotate y 30
texture q.png -70 -60 0 10 -60 0 10 40 0 -70 40 0
texture c.png 15 -70 -60 90 -70 -60 90 60 20 15 60 20
pop
texture c.png 5 100 -200 55 100 -200 55 150 -300 5 150 -300
"""
CASES = {
    "orthographic, lit": dict(lights="", camera=""),
    "perspective, ambient": dict(lights=UNLIT, camera="camera 100 90 420 100 80 0"),
}


def _both(folder: Path, case: str, aa: int) -> tuple[np.ndarray, np.ndarray]:
    quadrants(folder / "q.png")
    checker(folder / "c.png", cells=16, cell=8)
    source = SCENE.format(mode="{}", **CASES[case])
    raster = moviola.render_source(source.format("phong"), mesh_path=[folder], aa=aa).image
    traced = moviola.render_source(source.format("raytrace"), mesh_path=[folder],
                                   aa=aa).image
    return raster, traced


@pytest.mark.parametrize("aa", [1, 2])
@pytest.mark.parametrize("case", list(CASES))
def test_interior_pixels_agree_within_two(tmp_path: Path, case: str, aa: int) -> None:
    raster, traced = _both(tmp_path, case, aa)
    drawn = raster.any(axis=2) & traced.any(axis=2)
    edge = near(drawn & ~_eroded(drawn), 1)
    interior = drawn & ~edge
    assert interior.sum() > 5000
    diff = np.abs(raster.astype(int) - traced.astype(int)).max(axis=2)
    share = float((diff[interior] <= 2).mean())
    assert share >= 0.99, share


def _eroded(mask: np.ndarray) -> np.ndarray:
    padded = np.pad(mask, 1, constant_values=False)
    return (padded[:-2, 1:-1] & padded[2:, 1:-1] & padded[1:-1, :-2] & padded[1:-1, 2:]
            & mask)


def test_a_mirror_shows_the_picture_through_its_bounce(tmp_path: Path) -> None:
    """A mirror turned 30 degrees behind a picture: the rays it turns back meet the
    picture's back, so the mirror shows the image as if from behind, mirrored twice: upright,
    yellow left of blue at the top, red left of green below (reflected rays sample the same
    texels, their footprint from the cone the pixel's ray widens into)."""
    quadrants(tmp_path / "q.png")
    source = ("screen 240 120\n" + UNLIT + "constants glass 0 0 0 0 0 0 0 0 0\n"
              "finish glass reflect 1\nshading raytrace\n"
              "texture q.png 10 20 0 110 20 0 110 100 0 10 100 0\n"
              "push move 175 60 -60 rotate y -30\nbox glass -50 50 0 100 100 1\npop\n")
    image = moviola.render_source(source, mesh_path=[tmp_path]).image
    names = {(240, 220, 30): "yellow", (30, 40, 220): "blue", (230, 20, 20): "red",
             (20, 200, 40): "green"}

    def seen(row: int) -> list[str]:
        out: list[str] = []
        for col in range(130, 240):
            rgb = tuple(int(c) for c in image[row, col])
            name = next((n for c, n in names.items()
                         if max(abs(a - b) for a, b in zip(rgb, c, strict=True)) <= 2), None)
            if name is not None and (not out or out[-1] != name):
                out.append(name)
        return out

    assert seen(40) == ["yellow", "blue"]
    assert seen(80) == ["red", "green"]
