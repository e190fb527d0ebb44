"""The public wrappers: shape and dtype checks, empty batches, colour broadcasting."""

from __future__ import annotations

import numpy as np
import pytest

from moviola.render.canvas import Canvas
from moviola.render.lighting import LightingScene, scene_of
from moviola.render.primitives import (
    draw_segments,
    draw_wireframe,
    fill_flat,
    fill_gouraud,
    fill_phong,
)

SCENE = scene_of([50.0, 50, 50], [[0.0, 0, 1]], [[255.0, 255, 255]])
MATERIAL = np.array([[0.2] * 3, [0.5] * 3, [0.5] * 3])
POINTS = np.array([[0, 0, 0], [6, 0, 0], [0, 6, 0]], dtype=np.float64)
FACES = np.array([[0, 1, 2]], dtype=np.int32)
NO_FACES = np.zeros((0, 3), dtype=np.int32)


def test_empty_batches_draw_nothing() -> None:
    canvas = Canvas(4, 4)
    draw_segments(canvas, np.zeros((0, 2, 3)), np.zeros((0, 3), dtype=np.uint8))
    draw_segments(canvas, np.zeros((0, 2, 3)), np.array([1, 2, 3]))
    empty = np.zeros((0, 3))
    assert fill_flat(canvas, empty, empty, NO_FACES, SCENE, MATERIAL) == 0
    assert fill_gouraud(canvas, POINTS, NO_FACES, POINTS) == 0
    assert fill_phong(canvas, empty, [], empty, SCENE, MATERIAL) == 0  # type: ignore[arg-type]
    assert draw_wireframe(canvas, POINTS, NO_FACES, np.array([1, 2, 3])) == 0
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


def test_integer_meshes_are_converted() -> None:
    canvas = Canvas(7, 7)
    points, faces = POINTS.astype(np.int64), FACES.astype(np.int64)
    fill_gouraud(canvas, points, faces, np.tile([1, 2, 3], (3, 1)))
    assert canvas.color[6, 0].tolist() == [1, 2, 3]
    wire = Canvas(7, 7)
    draw_wireframe(wire, points.tolist(), faces.tolist(), [4, 5, 6])  # type: ignore[arg-type]
    assert wire.color[6, 0].tolist() == [4, 5, 6]


@pytest.mark.parametrize("edges, colors", [
    (np.zeros((2, 3, 3)), np.zeros((2, 3))),
    (np.zeros((2, 2)), np.zeros((2, 3))),
    (np.zeros((2, 2, 3)), np.zeros((3, 3))),
    (np.zeros((2, 2, 3)), np.zeros((2, 4))),
])
def test_segment_shapes_are_checked(edges: np.ndarray, colors: np.ndarray) -> None:
    with pytest.raises(ValueError):
        draw_segments(Canvas(4, 4), edges, colors)


@pytest.mark.parametrize("call", [
    lambda c: fill_flat(c, np.zeros((3, 2)), np.zeros((3, 2)), FACES, SCENE, MATERIAL),
    lambda c: fill_flat(c, POINTS, np.zeros((4, 3)), FACES, SCENE, MATERIAL),
    lambda c: fill_flat(c, POINTS, POINTS, FACES, SCENE, np.zeros((3, 2))),
    lambda c: fill_flat(c, POINTS, POINTS, FACES,
                        LightingScene(SCENE.ambient, np.zeros((1, 3))), MATERIAL),
    lambda c: fill_gouraud(c, POINTS, FACES, np.zeros((2, 3))),
    lambda c: fill_gouraud(c, POINTS, np.zeros((1, 2), int), POINTS),
    lambda c: fill_phong(c, POINTS, FACES, np.zeros((3, 2)), SCENE, MATERIAL),
    lambda c: fill_phong(c, POINTS, np.zeros(3, int), POINTS, SCENE, MATERIAL),
    lambda c: draw_wireframe(c, np.zeros(3), FACES, np.zeros(3)),
    lambda c: draw_wireframe(c, POINTS, FACES, np.zeros(4)),
])
def test_mesh_shapes_are_checked(call: object) -> None:
    with pytest.raises(ValueError):
        call(Canvas(4, 4))  # type: ignore[operator]


def test_scene_shapes_are_checked() -> None:
    with pytest.raises(ValueError):
        scene_of([1, 2, 3], [[0, 0, 1]], [[1, 2, 3], [4, 5, 6]])
    with pytest.raises(ValueError):
        scene_of([1, 2], [], [])


def test_phong_without_lights_is_ambient_only() -> None:
    canvas = Canvas(7, 7)
    scene = scene_of([100.0, 50, 10], [], [])
    fill_phong(canvas, POINTS, FACES, np.tile([0.0, 0, 1], (3, 1)), scene, MATERIAL)
    assert canvas.color[6, 0].tolist() == [20, 10, 2]
