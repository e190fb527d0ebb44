"""Test helpers for the render tests: guarded canvases, pictures as strings, triangles as meshes.

Input: canvas sizes, canvases, literal pictures, triangles ``(n, 3, 3)``.
Knows: the canvas conventions (row 0 of the arrays is the top row); the fills' culling rule.
Output: canvases whose arrays are windows into larger buffers (so a stray write past the first
or last row lands in a guard band the test can check), ``.``/``#`` pictures, counter-clockwise
one-face-per-triangle meshes, and the z tolerance of a sliver.
"""

from __future__ import annotations

from collections.abc import Sequence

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


def ccw_mesh(tris: np.ndarray, *per_vertex: np.ndarray) -> tuple[np.ndarray, ...]:
    """Triangles ``(n, 3, 3)`` (and per-vertex values ``(n, 3, k)``) as an indexed mesh that
    the culling fills draw: ``points (3n, 3)``, ``faces (n, 3) int32``, values ``(3n, k)``.

    A clockwise triangle (z of (p1 - p0) x (p2 - p0) < 0) has vertices 1 and 2 swapped, which
    negates that z exactly; a degenerate or non-finite one stays as it is.
    """
    tris = np.asarray(tris, dtype=np.float64).reshape(-1, 3, 3)
    with np.errstate(invalid="ignore", over="ignore"):
        a, b = tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]
        clockwise = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0] < 0
    order = np.where(clockwise[:, None], [0, 2, 1], [0, 1, 2])
    rows = np.arange(len(tris))[:, None]
    faces = np.arange(3 * len(tris), dtype=np.int32).reshape(-1, 3)
    values = [np.asarray(v, dtype=np.float64).reshape(len(tris), 3, -1)[rows, order]
              .reshape(3 * len(tris), -1) for v in per_vertex]
    return (tris[rows, order].reshape(-1, 3), faces, *values)


def tolerance(tri: Sequence[Sequence[float]], values: Sequence[float]) -> float:
    """1e-9 relative, where screen-linear interpolation of ``values`` (at the vertices) is
    ill-conditioned for slivers: scaled by extent^2 / |2 area|."""
    xs, ys = [p[0] for p in tri], [p[1] for p in tri]
    extent = max(max(xs) - min(xs), max(ys) - min(ys))
    det = abs((xs[1] - xs[0]) * (ys[2] - ys[0]) - (xs[2] - xs[0]) * (ys[1] - ys[0]))
    spread = max(values) - min(values)
    return 1e-9 * (1.0 + max(map(abs, values)) + spread * extent * extent / det)


def face_normals(tris: np.ndarray) -> np.ndarray:
    """``tris (n, 3, 3)`` -> ``(n, 3)``: (p1 - p0) x (p2 - p0), un-normalised, in ``np.cross``'s
    order of operations (the kernels' flat normal, bit for bit)."""
    tris = np.asarray(tris, dtype=np.float64)
    normals: np.ndarray = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    return normals
