"""Canvas: arrays and their conventions (y up, row 0 on top, z-test with ties to the later)."""

from __future__ import annotations

import numpy as np
import pytest

from moviola.render.canvas import Canvas


def test_fresh_canvas_is_black_with_an_empty_z_buffer() -> None:
    canvas = Canvas(5, 3)
    assert (canvas.width, canvas.height) == (5, 3)
    assert canvas.color.shape == (3, 5, 3) and canvas.color.dtype == np.uint8
    assert canvas.zbuf.shape == (3, 5) and canvas.zbuf.dtype == np.float64
    assert not canvas.color.any() and np.all(canvas.zbuf == -np.inf)
    assert canvas.image() is canvas.color


def test_plot_uses_world_y_up() -> None:
    canvas = Canvas(4, 3)
    canvas.plot(0, 0, 0.0, (255, 0, 0))  # bottom-left: last array row
    canvas.plot(3, 2, 0.0, (0, 0, 255))  # top-right: first array row
    assert canvas.image()[2, 0].tolist() == [255, 0, 0]
    assert canvas.image()[0, 3].tolist() == [0, 0, 255]
    assert np.count_nonzero(canvas.zbuf != -np.inf) == 2


def test_plot_z_test_and_ties_go_to_the_later_draw() -> None:
    canvas = Canvas(2, 2)
    canvas.plot(1, 1, 5.0, (10, 10, 10))
    canvas.plot(1, 1, 4.0, (20, 20, 20))  # farther: rejected
    assert canvas.color[0, 1].tolist() == [10, 10, 10]
    canvas.plot(1, 1, 5.0, (30, 30, 30))  # tie: written
    assert canvas.color[0, 1].tolist() == [30, 30, 30] and canvas.zbuf[0, 1] == 5.0
    canvas.plot(1, 1, 6.0, (300, -4, 12.9))  # nearer; colour clamped and truncated
    assert canvas.color[0, 1].tolist() == [255, 0, 12]


@pytest.mark.parametrize("x, y", [(-1, 0), (0, -1), (4, 0), (0, 3), (-100, 50)])
def test_plot_off_canvas_is_ignored(x: int, y: int) -> None:
    canvas = Canvas(4, 3)
    canvas.plot(x, y, 0.0, (255, 255, 255))
    assert not canvas.color.any() and np.all(canvas.zbuf == -np.inf)


def test_clear_resets_in_place() -> None:
    canvas = Canvas(3, 3)
    color, zbuf = canvas.color, canvas.zbuf
    canvas.plot(1, 1, 2.0, (1, 2, 3))
    canvas.clear()
    assert canvas.color is color and canvas.zbuf is zbuf
    assert not color.any() and np.all(zbuf == -np.inf)


@pytest.mark.parametrize("size", [(0, 3), (3, 0), (-1, 2), (2.5, 2)])
def test_bad_sizes_are_rejected(size: tuple[float, float]) -> None:
    with pytest.raises(ValueError):
        Canvas(*size)  # type: ignore[arg-type]
