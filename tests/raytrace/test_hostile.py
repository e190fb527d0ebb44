"""Hostile geometry in a traced frame: huge, infinite and NaN coordinates are dropped and
counted (as the rasterizer does), never a crash or a hang; the rest is still traced; texture
coordinates of any value read inside the texels."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import moviola
from moviola.program import ops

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


wild_uv = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from([0.0, 1.0, -1e-300, 1e300, -8e307, 2.0**62, 0.999999999]))


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(wild_uv, wild_uv), min_size=6, max_size=6),
       st.sampled_from([(1, 1), (3, 2), (7, 5)]))
def test_textured_triangles_with_any_coordinates_trace_without_a_stray_read(
        uv: list[tuple[float, float]], size: tuple[int, int]) -> None:
    """Texture coordinates huge, tiny, infinite or NaN, on a face-on and an edge-on quad:
    every sample reads inside the texels (a bounds-checked build raises otherwise)."""
    from moviola.geometry.textures import Paint, Skin, pyramid
    from moviola.raytrace import build as scenes
    from moviola.raytrace.tracer import trace
    from moviola.render import camera, lighting
    from moviola.render.canvas import Canvas

    w, h = size
    texture = pyramid(np.arange(w * h * 3, dtype=np.uint8).reshape(h, w, 3), "t")
    skin = Skin(np.zeros(2, np.int32), (Paint("p", (1.0, 1.0, 1.0), texture),),
                np.array(uv, dtype=np.float64).reshape(2, 3, 2))
    builder = scenes.SceneBuilder()
    for quad in ([[2, 2, 0], [30, 2, 0], [30, 30, 0]], [[2, 2, 5], [30, 2, 5], [30, 2, -5]]):
        vertices = np.array(quad + [[2, 30, 0]], dtype=np.float64)
        builder.add(vertices, np.array([[0, 1, 2], [0, 2, 3]]), ops.DEFAULT_MATERIAL, True, skin)
    canvas = Canvas(32, 32)
    with np.errstate(all="ignore"):
        trace(canvas, camera.orthographic(32, 32), lighting.scene_from([ops.DEFAULT_LIGHT],
              ops.DEFAULT_AMBIENT), builder.build(), aa=2)
    assert canvas.color.dtype == np.uint8
