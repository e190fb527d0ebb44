"""World space → view space → screen space, and clipping against the near plane.

Input: the program's ``ops.Camera`` (or none) and the canvas size; world-space point arrays
``(..., 3)``, triangles ``(n, 3, 3)`` and edges ``(n, 2, 3)``.
Knows: the default orthographic 1:1 view and the MDL.md perspective camera.
Output: ``View`` and arrays in view or screen space.

Spaces (x right, y up everywhere; see ``moviola.geometry.transforms`` for world space):

- View space: the eye at the origin looking down −z, +y up, +x right. A point's depth in front
  of the eye is ``d = −z_view``. In the orthographic view, view space is world space.
- Screen space: x, y in pixels with (0, 0) the bottom-left pixel and y up (the canvas turns y into
  rows); z is "larger = nearer". Orthographic: screen = world (z_screen = z_world). Perspective:
  the aim point lands at (width / 2, height / 2); a point at depth d is scaled by F / d (F the
  focal length, default |A − E|: at the aim's depth one world unit is one pixel), and
  ``z_screen = 1 / d``. 1 / d is larger for nearer points and, unlike d, is exactly linear across
  a projected triangle, so interpolating it in screen space gives correct depth tests.
  Perspective screen coordinates are only meaningful for d > 0: clip at the near plane first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from moviola.program import ops

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class View:
    """How world space maps to screen space.

    ``right``, ``up``, ``back`` are the view axes in world coordinates (rows of the world → view
    rotation); ``eye`` is the view origin; ``focal`` is F (perspective only).
    """

    width: int
    height: int
    perspective: bool = False
    eye: Vec3 = (0.0, 0.0, 0.0)
    right: Vec3 = (1.0, 0.0, 0.0)
    up: Vec3 = (0.0, 1.0, 0.0)
    back: Vec3 = (0.0, 0.0, 1.0)
    focal: float = 1.0

    @property
    def world_to_view(self) -> np.ndarray:
        """``(4, 4)`` matrix (column vectors, as in ``transforms``): p_view = M @ [p_world, 1]."""
        m = np.eye(4, dtype=np.float64)
        rotation = np.array([self.right, self.up, self.back], dtype=np.float64)
        m[:3, :3] = rotation
        m[:3, 3] = -rotation @ np.asarray(self.eye, dtype=np.float64)
        return m


def orthographic(width: int, height: int) -> View:
    """The default view: screen = world (1 unit = 1 pixel, viewer looking down −z)."""
    return View(width, height)


def _vec3(v: np.ndarray) -> Vec3:
    return (float(v[0]), float(v[1]), float(v[2]))


def _unit(v: np.ndarray) -> np.ndarray:
    with np.errstate(over="ignore", under="ignore"):
        norm = np.linalg.norm(v)
    if not (0 < norm < math.inf):
        # |v| under- or overflowed (an eye 1e-300 from its aim, or 1e300 away): scale by a
        # power of two first, which is exact, so the direction is still the right one.
        v = np.ldexp(v, -int(np.frexp(np.max(np.abs(v)))[1]))
        norm = np.linalg.norm(v)
    unit: np.ndarray = v / norm
    return unit


def perspective(camera: ops.Camera, width: int, height: int) -> View:
    """Perspective view from ``camera.eye`` towards ``camera.aim``, up +y, focal ``camera.focal``.

    Looking straight up or down (+y has no component across the view), screen up is the world
    direction the viewer faced before tilting their head: −z when looking down, +z when up.
    """
    eye = np.asarray(camera.eye, dtype=np.float64)
    aim = np.asarray(camera.aim, dtype=np.float64)
    forward = aim - eye
    if not np.all(np.isfinite(forward)):
        forward = aim / 2 - eye / 2  # the same direction, without overflow for far-apart points
    if not np.all(np.isfinite(forward)) or not np.any(forward):
        raise ValueError("camera eye and aim must be distinct, finite points")
    if not (math.isfinite(camera.focal) and camera.focal > 0):
        raise ValueError(f"camera focal length must be positive, got {camera.focal}")
    back = -_unit(forward)
    up_hint = np.array([0.0, 1.0, 0.0])
    if np.linalg.norm(np.cross(up_hint, back)) < 1e-12:
        up_hint = np.array([0.0, 0.0, math.copysign(1.0, -back[1])])
    right = _unit(np.cross(up_hint, back))
    up = np.cross(back, right)
    return View(width, height, True, _vec3(eye), _vec3(right), _vec3(up), _vec3(back),
                float(camera.focal))


def to_view(view: View, pts_world: np.ndarray) -> np.ndarray:
    """World → view space, ``(..., 3) → (..., 3)`` (the identity for the orthographic view)."""
    pts_world = np.asarray(pts_world, dtype=np.float64)
    if not view.perspective:
        return pts_world.copy()
    rotation = np.array([view.right, view.up, view.back], dtype=np.float64)
    pts_view: np.ndarray = (pts_world - np.asarray(view.eye)) @ rotation.T
    return pts_view


def view_to_screen(view: View, pts_view: np.ndarray) -> np.ndarray:
    """View → screen space, ``(..., 3) → (..., 3)``: x, y pixels (y up), z = 1 / d (perspective).

    Points with d ≤ 0 come out non-finite or mirrored; clip them first (:func:`clip_near`).
    """
    pts_view = np.asarray(pts_view, dtype=np.float64)
    if not view.perspective:
        return pts_view.copy()
    with np.errstate(divide="ignore", invalid="ignore"):
        inv_depth = -1.0 / pts_view[..., 2]
    pts_screen = np.empty_like(pts_view)
    pts_screen[..., 0] = view.width / 2 + view.focal * pts_view[..., 0] * inv_depth
    pts_screen[..., 1] = view.height / 2 + view.focal * pts_view[..., 1] * inv_depth
    pts_screen[..., 2] = inv_depth
    return pts_screen


def to_screen(view: View, pts_world: np.ndarray) -> np.ndarray:
    """World → screen space, ``(..., 3) → (..., 3)`` (the identity for the orthographic view)."""
    return view_to_screen(view, to_view(view, pts_world))


def _cross_plane(a: np.ndarray, b: np.ndarray, near: float) -> np.ndarray:
    """Points ``(n, 3)`` where segments a → b meet the plane d = near (one end each side)."""
    da, db = -a[:, 2], -b[:, 2]
    # Ends near ±1e308 overflow here, to inf/NaN: the point is then still put on the plane
    # or comes out non-finite, and the rasterizer drops (and counts) non-finite primitives.
    with np.errstate(over="ignore", invalid="ignore"):
        t = (near - da) / (db - da)
        p = a + t[:, None] * (b - a)
    p[:, 2] = -near  # exactly on the plane, so rounding never puts it behind
    return p


def clip_near(tris_view: np.ndarray, near: float) -> np.ndarray:
    """Sutherland–Hodgman clip of ``tris_view: (n, 3, 3)`` to depth d = −z ≥ ``near``.

    Returns ``(m, 3, 3)`` in input order: a triangle wholly in front is kept as is, one wholly
    behind is dropped, one with one vertex in front becomes one triangle, one with two becomes
    two (the clipped quad, fanned). Every piece keeps the original winding.
    """
    tris = np.asarray(tris_view, dtype=np.float64).reshape(-1, 3, 3)
    inside = -tris[..., 2] >= near  # (n, 3); NaN depths count as behind
    count = inside.sum(axis=1)
    # Rotate each triangle's vertices cyclically (winding unchanged) so vertex 0 is the odd one
    # out: the lone vertex in front (count 1) or the lone vertex behind (count 2).
    lone = np.where(count == 1, np.argmax(inside, axis=1), np.argmin(inside, axis=1))
    order = (lone[:, None] + np.arange(3)) % 3
    v = tris[np.arange(len(tris))[:, None], order]  # (n, 3, 3)
    v0, v1, v2 = v[:, 0], v[:, 1], v[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        i01, i20 = _cross_plane(v0, v1, near), _cross_plane(v2, v0, near)
    one_in = np.stack([v0, i01, i20], axis=1)  # lone vertex in front
    quad_a = np.stack([i01, v1, v2], axis=1)  # lone vertex behind: the quad i01, v1, v2, i20
    quad_b = np.stack([i01, v2, i20], axis=1)
    first = np.where((count == 3)[:, None, None], tris,
                     np.where((count == 1)[:, None, None], one_in, quad_a))
    pieces = np.stack([first, quad_b], axis=1)  # (n, 2, 3, 3)
    keep = np.stack([count >= 1, count == 2], axis=1)
    clipped: np.ndarray = pieces[keep]
    return clipped


def clip_segments_near(edges_view: np.ndarray, near: float) -> np.ndarray:
    """Clip ``edges_view: (n, 2, 3)`` to depth ``d ≥ near``; returns ``(m, 2, 3)``, directions kept.

    Segments wholly behind are dropped; a crossing segment has its far-side end moved onto the
    plane.
    """
    edges = np.asarray(edges_view, dtype=np.float64).reshape(-1, 2, 3)
    inside = -edges[..., 2] >= near  # (n, 2)
    keep = inside.any(axis=1)
    edges, inside = edges[keep].copy(), inside[keep]
    crossing = ~inside.all(axis=1)
    if crossing.any():
        a, b = edges[crossing, 0], edges[crossing, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            p = _cross_plane(a, b, near)
        start_out = ~inside[crossing, 0]
        a[start_out], b[~start_out] = p[start_out], p[~start_out]
        edges[crossing, 0], edges[crossing, 1] = a, b
    return edges
