"""The public wrappers: shape and dtype checks, empty batches, colour broadcasting."""

from __future__ import annotations

import numpy as np
import pytest

from moviola.render.canvas import Canvas
from moviola.render.lighting import LightingScene
from moviola.render.raster import draw_segments, fill_flat, fill_gouraud, fill_phong

SCENE = LightingScene(np.array([50.0, 50, 50]), np.array([[0.0, 0, 1]]),
                      np.array([[255.0, 255, 255]]))
MATERIAL = np.array([[0.2] * 3, [0.5] * 3, [0.5] * 3])
TRI = np.array([[[0, 0, 0], [6, 0, 0], [0, 6, 0]]], dtype=np.float64)


def test_empty_batches_draw_nothing() -> None:
    canvas = Canvas(4, 4)
    draw_segments(canvas, np.zeros((0, 2, 3)), np.zeros((0, 3), dtype=np.uint8))
    draw_segments(canvas, np.zeros((0, 2, 3)), np.array([1, 2, 3]))
    fill_flat(canvas, np.zeros((0, 3, 3)), np.zeros((0, 3)))
    fill_gouraud(canvas, np.zeros((0, 3, 3)), np.zeros((0, 3, 3)))
    fill_phong(canvas, [], [], SCENE, MATERIAL)  # type: ignore[arg-type]
    assert np.all(canvas.zbuf == -np.inf)


def test_one_colour_broadcasts_to_every_segment_and_lists_are_accepted() -> None:
    canvas = Canvas(4, 4)
    draw_segments(canvas, [[[0, 0, 0], [3, 0, 0]], [[0, 3, 0], [3, 3, 0]]],  # type: ignore[arg-type]
                  np.array([7, 8, 9], dtype=np.uint8))
    assert canvas.color[3].tolist() == [[7, 8, 9]] * 4
    assert canvas.color[0].tolist() == [[7, 8, 9]] * 4


def test_float_segment_colours_are_clipped_and_truncated() -> None:
    canvas = Canvas(4, 1)
    draw_segments(canvas, np.array([[[0, 0, 0], [3, 0, 0]]]), np.array([[300.0, -2.0, 99.9]]))
    assert canvas.color[0, 0].tolist() == [255, 0, 99]


def test_integer_triangles_are_converted() -> None:
    canvas = Canvas(7, 7)
    fill_flat(canvas, TRI.astype(np.int64), np.array([[1, 2, 3]]))
    assert canvas.color[6, 0].tolist() == [1, 2, 3]


@pytest.mark.parametrize("edges, colors", [
    (np.zeros((2, 3, 3)), np.zeros((2, 3))),
    (np.zeros((2, 2)), np.zeros((2, 3))),
    (np.zeros((2, 2, 3)), np.zeros((3, 3))),
    (np.zeros((2, 2, 3)), np.zeros((2, 4))),
])
def test_segment_shapes_are_checked(edges: np.ndarray, colors: np.ndarray) -> None:
    with pytest.raises(ValueError):
        draw_segments(Canvas(4, 4), edges, colors)


def test_fill_shapes_are_checked() -> None:
    canvas = Canvas(4, 4)
    with pytest.raises(ValueError):
        fill_flat(canvas, np.zeros((1, 2, 3)), np.zeros((1, 3)))
    with pytest.raises(ValueError):
        fill_flat(canvas, TRI, np.zeros((2, 3)))
    with pytest.raises(ValueError):
        fill_gouraud(canvas, TRI, np.zeros((1, 3)))
    with pytest.raises(ValueError):
        fill_phong(canvas, TRI, np.zeros((1, 3, 3)), SCENE, np.zeros((3, 2)))
    with pytest.raises(ValueError):
        fill_phong(canvas, TRI, np.zeros((1, 2, 3)), SCENE, MATERIAL)
    bad_scene = LightingScene(SCENE.ambient, SCENE.light_dirs, np.zeros((2, 3)))
    with pytest.raises(ValueError):
        fill_phong(canvas, TRI, np.zeros((1, 3, 3)), bad_scene, MATERIAL)


def test_phong_without_lights_is_ambient_only() -> None:
    canvas = Canvas(7, 7)
    scene = LightingScene(np.array([100.0, 50, 10]), np.zeros((0, 3)), np.zeros((0, 3)))
    fill_phong(canvas, TRI, np.tile([0.0, 0, 1], (1, 3, 1)), scene, MATERIAL)
    assert canvas.color[6, 0].tolist() == [20, 10, 2]
