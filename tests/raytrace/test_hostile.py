"""Hostile geometry in a traced frame: huge, infinite and NaN coordinates are dropped and
counted (as the rasterizer does), never a crash or a hang; the rest is still traced."""

from __future__ import annotations

import pytest

import moviola

HOSTILE = [
    "push scale 1e300 1e300 1e300 sphere 0 0 0 1 pop",
    "push move 1e308 0 0 move 1e308 0 0 box 0 0 0 10 10 10 pop",
    "push scale 0 0 0 torus 20 20 0 5 10 pop",
    "push rotate x 1e300 sphere 20 20 0 10 pop",
    "push scale 1e-300 1e-300 1e-300 sphere 20 20 0 10 pop",
]


@pytest.mark.parametrize("shape", HOSTILE)
def test_hostile_shapes_beside_a_sane_one(shape: str) -> None:
    source = f"screen 40 40\nshading raytrace\nsphere 20 20 0 10\n{shape}"
    for camera in ("", "camera 20 20 200 20 20 0\n"):
        result = moviola.render_source(camera + source, aa=2)
        image = result.image
        assert image.shape == (40, 40, 3)
        assert image[20, 20].any()  # the sane sphere is there
        if "1e300 1e300" in shape or "1e308" in shape:
            assert result.dropped and sum(result.dropped.values()) > 0
