"""Canvas: a colour image plus a z-buffer, addressed in world (y-up) pixel coordinates.

Input: a width and a height in pixels, and the background colour (black unless given).
Knows: the screen conventions every drawing routine shares —
  * x is the column, y grows UP (world y = 0 is the bottom row), larger z is nearer;
  * pixel centres sit at integer coordinates: pixel (i, j) is column i, world row j, which is
    array row ``H - 1 - j`` (row 0 of the arrays is the TOP row of the image);
  * a pixel is written when ``z >= zbuf`` (a tie goes to the later draw); the z-buffer starts at
    ``-inf`` so the first draw always wins; the colour starts as the background (black by
    default; ``--background``), and a pixel still at ``-inf`` is background (``--transparent``
    makes those alpha 0: ``coverage``).
Output: ``color: (H, W, 3) uint8`` and ``zbuf: (H, W) float64``, written in place by the kernels
in ``_kernels`` (through ``primitives.py``) and by ``plot``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


class Canvas:
    """A ``width`` x ``height`` image with a z-buffer; see the module docstring for conventions."""

    def __init__(self, width: int, height: int,
                 background: tuple[int, int, int] = (0, 0, 0)) -> None:
        if int(width) != width or int(height) != height or width <= 0 or height <= 0:
            raise ValueError(f"canvas size must be positive integers, got {width}x{height}")
        self.width = int(width)
        self.height = int(height)
        self.background: tuple[int, int, int] = (int(background[0]), int(background[1]),
                                                  int(background[2]))
        self.color: np.ndarray = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self.color[...] = self.background
        self.zbuf: np.ndarray = np.full((self.height, self.width), -np.inf, dtype=np.float64)

    def clear(self) -> None:
        """Back to the background and an empty (``-inf``) z-buffer, reusing the arrays."""
        if any(self.background):
            self.color[...] = self.background
        else:
            self.color.fill(0)
        self.zbuf.fill(-np.inf)

    def plot(self, x: int, y: int, z: float, rgb: Sequence[float] | np.ndarray) -> None:
        """Write pixel (x, y) (world coords, y up) if it is on the canvas and ``z >= zbuf``."""
        if not (0 <= x < self.width and 0 <= y < self.height):
            return
        row = self.height - 1 - y
        if z >= self.zbuf[row, x]:
            self.zbuf[row, x] = z
            self.color[row, x] = np.clip(np.asarray(rgb, dtype=np.float64), 0, 255).astype(
                np.uint8)

    def image(self) -> np.ndarray:
        """The colour array ``(H, W, 3) uint8``, row 0 at the top (ready for an image writer)."""
        return self.color
