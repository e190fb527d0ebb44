"""Test helpers for textures: images with known contents, the colours a quad must show where,
and a textured OBJ model with its material library.

Input: a folder to write into, sizes, corners.
Knows: MDL.md's Textures section: the image's bottom-left at corner 0, bottom-right at 1,
top-right at 2, top-left at 3; a parallelogram's point at (u, v) is P0 + u (P1 - P0) +
v (P3 - P0).
Output: files, and the pixel where each quadrant's centre lands.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from PIL import Image

# The quadrants of ``quadrants()``, as (u, v) of their centres and their colours.
QUADRANTS = {(0.25, 0.25): (230, 20, 20),   # bottom-left red
             (0.75, 0.25): (20, 200, 40),   # bottom-right green
             (0.75, 0.75): (30, 40, 220),   # top-right blue
             (0.25, 0.75): (240, 220, 30)}  # top-left yellow
# No light but a white ambient one: a pixel of a textured surface is its texel.
UNLIT = "ambient 255 255 255\nlight dark 0 0 1 0 0 0\n"


def quadrants(path: Path, size: int = 64) -> Path:
    """A ``size`` x ``size`` PNG of four coloured quadrants (``QUADRANTS``)."""
    image = np.zeros((size, size, 3), np.uint8)
    half = size // 2
    for (u, v), rgb in QUADRANTS.items():
        rows = slice(0, half) if v > 0.5 else slice(half, size)  # row 0 is the top
        cols = slice(0, half) if u < 0.5 else slice(half, size)
        image[rows, cols] = rgb
    Image.fromarray(image).save(path)
    return path


def checker(path: Path, cells: int = 8, cell: int = 16) -> Path:
    """A black and white checkerboard, ``cells`` a side, white in the bottom-left cell."""
    j, i = np.indices((cells * cell, cells * cell)) // cell
    white = (i + (cells - 1 - j)) % 2 == 0
    Image.fromarray(np.repeat(np.where(white, 255, 0).astype(np.uint8)[..., None], 3,
                              axis=2)).save(path)
    return path


def corners_text(corners: Sequence[Sequence[float]]) -> str:
    return " ".join(f"{c:g}" for p in corners for c in p)


def at(corners: Sequence[Sequence[float]], u: float, v: float) -> np.ndarray:
    """The world point at (u, v) of the parallelogram ``corners`` (P2 = P1 + P3 - P0)."""
    p0, p1, _, p3 = (np.asarray(p, dtype=np.float64) for p in corners)
    point: np.ndarray = p0 + u * (p1 - p0) + v * (p3 - p0)
    return point


def pixel(image: np.ndarray, x: float, y: float) -> tuple[int, int, int]:
    """The colour at world (x, y) of an orthographic picture (y up; pixel centres on
    integers)."""
    row, col = image.shape[0] - 1 - round(y), round(x)
    r, g, b = (int(c) for c in image[row, col])
    return r, g, b


def textured_model(folder: Path, library: str | None = "model.mtl",
                   image: str = "quads.png") -> Path:
    """``model.obj``: a unit square (0..1 in x and y, facing +z) with the ``picture``
    material (``map_Kd`` the quadrants, ``vt`` upright) and beside it, from x = 1.5 to 2.5,
    a square of the ``paint`` material (``Kd`` 0.2 0.4 0.6, no image)."""
    quadrants(folder / "quads.png")
    lines = [f"mtllib {library}"] if library else []
    lines += ["v 0 0 0", "v 1 0 0", "v 1 1 0", "v 0 1 0",
              "v 1.5 0 0", "v 2.5 0 0", "v 2.5 1 0", "v 1.5 1 0",
              "vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1",
              "usemtl picture", "f 1/1 2/2 3/3 4/4", "usemtl paint", "f 5 6 7 8"]
    (folder / "model.obj").write_text("\n".join(lines) + "\n")
    (folder / "model.mtl").write_text(f"newmtl picture\nKd 1 1 1\nmap_Kd {image}\n"
                                      "newmtl paint\nKd 0.2 0.4 0.6\n")
    return folder / "model.obj"
