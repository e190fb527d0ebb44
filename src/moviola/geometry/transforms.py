"""4x4 transformation matrices and the coordinate stack — the conventions are stated once, here.

Input: numbers from ops (offsets, scale factors, an axis and an angle in degrees) and point arrays.
Knows: the course notes' matrices and how they compose on the coordinate stack.
Output: ``(4, 4) float64`` matrices and transformed ``(..., 3) float64`` point arrays.

Conventions (the whole engine relies on them):

- World space: x right, y UP, z toward the viewer; 1 unit = 1 pixel in the default view.
- Matrices are 4x4 float64 acting on COLUMN vectors: ``p' = M @ [x, y, z, 1]``.
- Arrays of points are rows ``(..., 3)``; applying M is ``pts @ M[:3, :3].T + M[:3, 3]``, which
  :func:`apply` does for any leading shape (points ``(N, 3)``, tris ``(n, 3, 3)``, edges
  ``(n, 2, 3)``).
- Rotations, angles in degrees, exactly as the course's engines compute them (MDL.md):
  x: y' = y cosθ − z sinθ, z' = y sinθ + z cosθ;
  y: x' = x cosθ + z sinθ, z' = −x sinθ + z cosθ, so positive ``rotate y`` turns +z towards +x
  (the notes print this matrix with the signs of sinθ swapped, but the course's engines store
  matrices column by column and turn the other way; every reference render was made with them);
  z: x' = x cosθ − y sinθ, y' = x sinθ + y cosθ.
  All three are right-handed: positive x turns +y towards +z, positive z turns +x towards +y.
- The coordinate stack post-multiplies: ``top = top @ M``, so the transform applied LAST in the
  script acts FIRST on the geometry.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from moviola.errors import MoviolaError

Axis = Literal["x", "y", "z"]


class StackError(MoviolaError):
    """Raised when the coordinate stack would become empty (pop on the last matrix)."""


def identity() -> np.ndarray:
    """The ``(4, 4) float64`` identity matrix."""
    return np.eye(4, dtype=np.float64)


def translate(x: float, y: float, z: float) -> np.ndarray:
    """``(4, 4)`` matrix moving a point by (x, y, z)."""
    m = identity()
    m[:3, 3] = (x, y, z)
    return m


def scale(x: float, y: float, z: float) -> np.ndarray:
    """``(4, 4)`` matrix scaling by (x, y, z) about the origin."""
    return np.diag(np.array([x, y, z, 1.0], dtype=np.float64))


def _cos_sin(degrees: float) -> tuple[float, float]:
    # Exact values at multiples of 90° so that rotate("z", 90) maps (1, 0, 0) to exactly (0, 1, 0)
    # instead of (6e-17, 1, 0); scripts rotate by right angles all the time.
    quarter, rest = divmod(float(degrees), 90.0)
    if rest == 0.0:
        return [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][int(quarter) % 4]
    theta = math.radians(degrees)
    return math.cos(theta), math.sin(theta)


def rotate(axis: Axis, degrees: float) -> np.ndarray:
    """``(4, 4)`` rotation about ``axis`` ("x", "y" or "z", any case) by ``degrees``.

    The matrices are exactly the course engines' (see the module docstring).
    """
    c, s = _cos_sin(degrees)
    m = identity()
    key = axis.lower()
    if key == "x":
        m[1:3, 1:3] = [[c, -s], [s, c]]
    elif key == "y":
        m[0, 0], m[0, 2], m[2, 0], m[2, 2] = c, s, -s, c
    elif key == "z":
        m[0:2, 0:2] = [[c, -s], [s, c]]
    else:
        raise ValueError(f"rotation axis must be x, y or z, not {axis!r}")
    return m


def apply(m: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Apply ``m: (4, 4)`` to ``pts: (..., 3)`` row points; returns a new ``(..., 3) float64``."""
    pts = np.asarray(pts, dtype=np.float64)
    m = np.asarray(m, dtype=np.float64)
    out: np.ndarray = pts @ m[:3, :3].T + m[:3, 3]
    return out


class CoordinateStack:
    """The course's stack of coordinate systems; the top transforms every shape drawn.

    Starts with the identity. ``push`` copies the top, ``pop`` removes it (never the last one),
    ``apply(M)`` post-multiplies the top: ``top = top @ M``.
    """

    def __init__(self) -> None:
        self._stack: list[np.ndarray] = [identity()]

    @property
    def top(self) -> np.ndarray:
        """The current ``(4, 4)`` matrix (read-only view; use :meth:`apply` to change it)."""
        view = self._stack[-1].view()
        view.flags.writeable = False
        return view

    @property
    def depth(self) -> int:
        """Number of matrices on the stack (1 when fresh)."""
        return len(self._stack)

    def push(self) -> None:
        """Push a copy (not a reference) of the top."""
        self._stack.append(self._stack[-1].copy())

    def pop(self) -> None:
        """Remove the top; raises :class:`StackError` when only one matrix is left."""
        if len(self._stack) == 1:
            raise StackError("pop on the last matrix of the coordinate stack")
        self._stack.pop()

    def apply(self, m: np.ndarray) -> None:
        """Post-multiply the top by ``m: (4, 4)``, so ``m`` acts first on later geometry."""
        self._stack[-1] = self._stack[-1] @ np.asarray(m, dtype=np.float64)
