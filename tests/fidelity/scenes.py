"""Scenes for the convention tests: a tree of coordinate systems, its MDL text and its geometry.

Input: a tree of :class:`Frame` (transforms, shapes, child frames), as a script nests
``push … pop``.
Knows: MDL.md's rules, written again without Moviola's code: the transforms of a shape are its
frames' ops in script order and the last one acts first on the geometry; rotations are
``naive.naive_rotate`` (MDL.md's formulas); a box's corners and faces; flat Phong shading with
the default light from (0.5, 0.75, 1), ambient 50 and the default material.
Output: MDL text (``script``), every shape with its chain of ops (``placed``), world-space
points (``to_world``), the linear part of a chain (``linear``), expected flat colours (``flat``)
and where a world point lands on the canvas (``pixel``).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np

from naive import naive_rotate

Op = tuple[str, ...]  # ("move", x, y, z) | ("scale", x, y, z) | ("rotate", axis, degrees)
Vec = tuple[float, float, float]

SIZE = 500  # the default canvas, world units = pixels
LIGHT = np.array([0.5, 0.75, 1.0]) / np.linalg.norm([0.5, 0.75, 1.0])
VIEW = np.array([0.0, 0.0, 1.0])
AMBIENT = 50.0
DEFAULT_MATERIAL = ((0.2, 0.5, 0.5),) * 3  # per channel r, g, b: ka, kd, ks


@dataclass(frozen=True)
class Box:
    corner: Vec  # left-top-front: the box goes +x by w, −y by h, −z by d
    size: Vec
    material: str = ""


@dataclass(frozen=True)
class Sphere:
    centre: Vec
    radius: float
    material: str = ""


@dataclass(frozen=True)
class Torus:
    centre: Vec
    tube: float
    ring: float
    material: str = ""


Shape = Box | Sphere | Torus


@dataclass(frozen=True)
class Frame:
    """``push``, the ops, the shapes, the child frames, ``pop``."""

    ops: tuple[Op, ...]
    shapes: tuple[Shape, ...] = ()
    children: tuple[Frame, ...] = ()


@dataclass(frozen=True)
class Scene:
    name: str
    comment: str
    frames: tuple[Frame, ...]
    # name -> per channel (ka, kd, ks), in r, g, b order
    materials: dict[str, tuple[Vec, Vec, Vec]] = field(default_factory=dict)
    shading: str = "flat"


def _num(v: object) -> str:
    return f"{v:g}" if isinstance(v, float | int) else str(v)


def _shape_line(shape: Shape) -> str:
    name = f"{shape.material} " if shape.material else ""
    if isinstance(shape, Box):
        numbers: Sequence[float] = (*shape.corner, *shape.size)
        return f"box {name}" + " ".join(map(_num, numbers))
    if isinstance(shape, Sphere):
        return f"sphere {name}" + " ".join(map(_num, (*shape.centre, shape.radius)))
    return f"torus {name}" + " ".join(map(_num, (*shape.centre, shape.tube, shape.ring)))


def _frame_lines(frame: Frame, depth: int) -> Iterator[str]:
    pad = "  " * depth
    yield pad + "push"
    for op in frame.ops:
        yield pad + "  " + " ".join(map(_num, op))
    for shape in frame.shapes:
        yield pad + "  " + _shape_line(shape)
    for child in frame.children:
        yield from _frame_lines(child, depth + 1)
    yield pad + "pop"


def script(scene: Scene) -> str:
    """The scene as an MDL script (saving ``NAME.png``)."""
    lines = [f"// {scene.comment}"]
    for name, ((kar, kdr, ksr), (kag, kdg, ksg), (kab, kdb, ksb)) in scene.materials.items():
        lines.append(f"constants {name} " + " ".join(
            map(_num, (kar, kdr, ksr, kag, kdg, ksg, kab, kdb, ksb))))
    if scene.shading != "flat":
        lines.append(f"shading {scene.shading}")
    for frame in scene.frames:
        lines.extend(_frame_lines(frame, 0))
    lines.append(f"save {scene.name}.png")
    return "\n".join(lines) + "\n"


def placed(scene: Scene) -> list[tuple[Shape, tuple[Op, ...]]]:
    """Every shape with the ops of all its frames, outermost first (script order)."""
    found: list[tuple[Shape, tuple[Op, ...]]] = []

    def walk(frame: Frame, chain: tuple[Op, ...]) -> None:
        chain = chain + frame.ops
        found.extend((shape, chain) for shape in frame.shapes)
        for child in frame.children:
            walk(child, chain)

    for frame in scene.frames:
        walk(frame, ())
    return found


def _apply_op(op: Op, p: np.ndarray) -> np.ndarray:
    if op[0] == "move":
        return p + np.array(op[1:], dtype=float)
    if op[0] == "scale":
        return p * np.array(op[1:], dtype=float)
    return np.array(naive_rotate(str(op[1]), float(op[2]), p))


def to_world(chain: Sequence[Op], points: np.ndarray) -> np.ndarray:
    """``points: (N, 3)`` in object space → world space: the last op of the chain acts first."""
    out = []
    for p in np.asarray(points, dtype=float).reshape(-1, 3):
        for op in reversed(chain):
            p = _apply_op(op, p)
        out.append(p)
    return np.array(out)


def linear(chain: Sequence[Op]) -> np.ndarray:
    """``(3, 3)``: the chain's linear part (its columns are where the unit axes go)."""
    origin = to_world(chain, np.zeros((1, 3)))[0]
    return (to_world(chain, np.eye(3)) - origin).T


# The box's faces as corner indices into box_corners, counter-clockwise seen from outside.
BOX_FACES = {
    "front": (4, 5, 7, 6), "back": (0, 2, 3, 1), "right": (5, 1, 3, 7),
    "left": (0, 4, 6, 2), "top": (6, 7, 3, 2), "bottom": (0, 1, 5, 4),
}


def box_corners(box: Box) -> np.ndarray:
    """``(8, 3)``: corner k has bit 0 → +w (x), bit 1 → top (y), bit 2 → front (z)."""
    (x, y, z), (w, h, d) = box.corner, box.size
    return np.array([[x + w * (k & 1), y - h + h * (k >> 1 & 1), z - d + d * (k >> 2 & 1)]
                     for k in range(8)], dtype=float)


def flat(normal: np.ndarray, material: tuple[Vec, Vec, Vec] = DEFAULT_MATERIAL) -> np.ndarray:
    """``(..., 3)``: MDL.md's Phong colour of faces with ``normal (..., 3)`` in the default light.

    I = ambient·ka + 255·kd·max(N·L, 0) + 255·ks·max(R·V, 0)^4, R = 2(N·L)N − L, per channel.
    """
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    n_dot_l = n @ LIGHT
    r_dot_v = (2 * n_dot_l[..., None] * n - LIGHT) @ VIEW
    ka, kd, ks = np.array(material, dtype=float).T  # each (3,): one per channel
    colour = (AMBIENT * ka + 255 * kd * np.maximum(n_dot_l, 0)[..., None]
              + 255 * ks * (np.maximum(r_dot_v, 0) ** 4)[..., None])
    return np.clip(colour, 0, 255)


def pixel(point: np.ndarray) -> tuple[int, int]:
    """(row, column) of the pixel holding world point (x, y, ·): row 0 is the top (y = 499)."""
    return SIZE - 1 - int(round(float(point[1]))), int(round(float(point[0])))
