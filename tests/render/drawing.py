"""Test helpers for the render tests: guarded canvases and pictures as strings.

Input: canvas sizes, canvases, literal pictures.
Knows: the canvas conventions (row 0 of the arrays is the top row).
Output: canvases whose arrays are windows into larger buffers (so a stray write past the first
or last row lands in a guard band the test can check), and ``.``/``#`` pictures.
"""

from __future__ import annotations

import numpy as np

from moviola.render.canvas import Canvas

GUARD_ROWS = 6


def guarded_canvas(width: int, height: int) -> tuple[Canvas, np.ndarray, np.ndarray]:
    """A canvas whose arrays are C-contiguous row windows of (height + 2 * GUARD_ROWS) buffers.

    Stray writes above or below the canvas land in the guard rows (checked by
    ``assert_guards_clean``); stray columns would wrap into neighbouring rows and show up as
    wrong pixels in comparisons with the naive twins.
    """
    canvas = Canvas(width, height)
    color_big = np.zeros((height + 2 * GUARD_ROWS, width, 3), dtype=np.uint8)
    zbuf_big = np.full((height + 2 * GUARD_ROWS, width), -np.inf)
    canvas.color = color_big[GUARD_ROWS:GUARD_ROWS + height]
    canvas.zbuf = zbuf_big[GUARD_ROWS:GUARD_ROWS + height]
    assert canvas.color.flags.c_contiguous and canvas.zbuf.flags.c_contiguous
    return canvas, color_big, zbuf_big


def assert_guards_clean(color_big: np.ndarray, zbuf_big: np.ndarray) -> None:
    for band in (slice(0, GUARD_ROWS), slice(-GUARD_ROWS, None)):
        assert not color_big[band].any(), "a write landed outside the canvas"
        assert np.all(zbuf_big[band] == -np.inf), "a z write landed outside the canvas"


def lit(canvas: Canvas) -> set[tuple[int, int]]:
    """World (x, y) of every pixel that was written (z-buffer no longer -inf)."""
    rows, cols = np.nonzero(canvas.zbuf != -np.inf)
    return {(int(c), int(canvas.height - 1 - r)) for r, c in zip(rows, cols, strict=True)}


def picture(canvas: Canvas) -> str:
    """The written pixels as lines of ``#`` and ``.``, top row first."""
    return "\n".join("".join("#" if z != -np.inf else "." for z in row) for row in canvas.zbuf)


def literal(text: str) -> str:
    """A picture literal, indentation and blank edge lines stripped."""
    return "\n".join(line.strip() for line in text.strip().splitlines())
