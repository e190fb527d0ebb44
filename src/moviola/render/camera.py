"""World space → view space → screen space, and clipping against the near plane.

Input: the program's ``ops.Camera`` (or none) and the canvas size; world-space point arrays
``(..., 3)``, indexed meshes (``(V, 3)`` points, ``(F, 3)`` faces) and edges ``(n, 2, 3)``.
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
- Framing: a canvas of another size than the script's ``screen`` (``--size``) shows the same
  picture, scaled by ``s = min(W / w, H / h)`` about its centre and letterboxed (the leftover
  band is background): orthographic screen = ``s * world + offset`` (z scaled too, so angles and
  normals are those of the script's view); perspective uses the focal length ``s * F``.
"""

from __future__ import annotations

import math

import numpy as np

from moviola.program import ops
from moviola.record import IdentityRecord, Record, record

Vec3 = tuple[float, float, float]


@record
class View(Record):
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
    scale: float = 1.0  # orthographic: screen = scale * world + (offset_x, offset_y, 0)
    offset: tuple[float, float] = (0.0, 0.0)

    @property
    def identity(self) -> bool:
        """Orthographic with screen = world (no copy of the points is needed)."""
        return not self.perspective and self.scale == 1.0 and self.offset == (0.0, 0.0)


def framing(script: tuple[int, int], canvas: tuple[int, int]) -> tuple[float, float, float]:
    """Scale and offsets ``(s, ox, oy)`` that fit the script's ``screen`` (w, h) into a canvas
    (W, H): the whole picture, centred, aspect kept; ``(1, 0, 0)`` when the sizes agree."""
    (w, h), (width, height) = script, canvas
    if (w, h) == (width, height):
        return 1.0, 0.0, 0.0
    s = min(width / w, height / h)
    return s, (width - s * w) / 2, (height - s * h) / 2


def orthographic(width: int, height: int, script: tuple[int, int] | None = None) -> View:
    """The default view: screen = world (1 unit = 1 pixel, viewer looking down −z), framed to
    fit when the canvas is not the script's ``screen`` size."""
    s, ox, oy = framing(script or (width, height), (width, height))
    return View(width, height, scale=s, offset=(ox, oy))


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


def perspective(camera: ops.Camera, width: int, height: int,
                script: tuple[int, int] | None = None) -> View:
    """Perspective view from ``camera.eye`` towards ``camera.aim``, up +y, focal ``camera.focal``
    (times the framing scale when the canvas is not the script's ``screen`` size).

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
    scale = framing(script or (width, height), (width, height))[0]
    return View(width, height, True, _vec3(eye), _vec3(right), _vec3(up), _vec3(back),
                float(camera.focal) * scale)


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
    if view.identity:
        return pts_view.copy()
    if not view.perspective:
        with np.errstate(over="ignore", invalid="ignore"):  # hostile points overflow: dropped
            pts_screen_ortho: np.ndarray = pts_view * view.scale
            pts_screen_ortho[..., 0] += view.offset[0]
            pts_screen_ortho[..., 1] += view.offset[1]
        return pts_screen_ortho
    pts_screen = np.empty_like(pts_view)
    # A clipped mesh still holds its vertices behind the plane (no face uses them): 0 * inf.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inv_depth = -1.0 / pts_view[..., 2]
        pts_screen[..., 0] = view.width / 2 + view.focal * pts_view[..., 0] * inv_depth
        pts_screen[..., 1] = view.height / 2 + view.focal * pts_view[..., 1] * inv_depth
    pts_screen[..., 2] = inv_depth
    return pts_screen


def _cross_plane(a: np.ndarray, b: np.ndarray, near: float) -> tuple[np.ndarray, np.ndarray]:
    """Points ``(n, 3)`` where segments a → b meet the plane d = near (one end each side), and
    the fractions ``t (n,)`` of the way from a to b."""
    da, db = -a[:, 2], -b[:, 2]
    # Ends near ±1e308 overflow here, to inf/NaN: the point is then still put on the plane
    # or comes out non-finite, and the rasterizer drops (and counts) non-finite primitives.
    with np.errstate(over="ignore", invalid="ignore"):
        t = (near - da) / (db - da)
        p = a + t[:, None] * (b - a)
    p[:, 2] = -near  # exactly on the plane, so rounding never puts it behind
    return p, t


@record
class NearClip(IdentityRecord):
    """An indexed mesh cut at the near plane (see :func:`clip_near`).

    ``vertices_view (V + k, 3)``: the mesh's V vertices, then k new ones on the plane, new
    vertex i on the edge ``edge_from[i] → edge_to[i]`` (indices of old vertices) at fraction
    ``t[i] (k,)`` of the way; ``faces (F', 3) int32`` index them.
    """

    vertices_view: np.ndarray
    faces: np.ndarray
    edge_from: np.ndarray
    edge_to: np.ndarray
    t: np.ndarray

    def extend(self, per_vertex: np.ndarray) -> np.ndarray:
        """A per-vertex attribute ``(V, c)`` of the mesh → ``(V + k, c)``: the new vertices
        interpolate it linearly along their edge (e.g. normals for Gouraud and Phong)."""
        a, b = per_vertex[self.edge_from], per_vertex[self.edge_to]
        with np.errstate(invalid="ignore", over="ignore"):
            extra = a + self.t[:, None] * (b - a)
        return np.concatenate([per_vertex, extra], axis=0)


def clip_near(vertices_view: np.ndarray, faces: np.ndarray, near: float) -> NearClip:
    """Sutherland–Hodgman clip of the mesh ``vertices_view (V, 3)``, ``faces (F, 3)`` to depth
    d = −z ≥ ``near``, vectorised over the faces.

    A face wholly in front is kept as it is and one wholly behind is dropped (the kept faces
    first, in their order); a face crossing the plane becomes, after them, one triangle (one
    vertex in front) or two (two in front: the clipped quad, fanned), keeping its winding. Its
    vertices are turned cyclically so that vertex 0 is the odd one out, and its two new vertices
    are where the edges 0 → 1 and 2 → 0 meet the plane (computed along those directions, as
    the textbook walk from vertex 0 does); the pieces are (v0, i01, i20), or (i01, v1, v2) and
    (i01, v2, i20). NaN depths count as behind.
    """
    pts = np.asarray(vertices_view, dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(faces, dtype=np.int32).reshape(-1, 3)
    inside = (-pts[:, 2] >= near)[faces]  # (F, 3)
    count = inside.sum(axis=1)
    kept = faces[count == 3]
    crossing = (count == 1) | (count == 2)
    tris, inside, count = faces[crossing], inside[crossing], count[crossing]
    lone = np.where(count == 1, np.argmax(inside, axis=1), np.argmin(inside, axis=1))
    order = (lone[:, None] + np.arange(3)) % 3
    v0, v1, v2 = np.take_along_axis(tris, order, axis=1).T  # (c,) each
    edge_from = np.stack([v0, v2], axis=1).ravel()  # new vertex 2i on 0 → 1, 2i + 1 on 2 → 0
    edge_to = np.stack([v1, v0], axis=1).ravel()
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        new, t = _cross_plane(pts[edge_from], pts[edge_to], near)
    i01 = (len(pts) + 2 * np.arange(len(tris))).astype(np.int32)
    i20 = i01 + 1
    one_in = np.stack([v0, i01, i20], axis=1)
    first = np.where((count == 1)[:, None], one_in, np.stack([i01, v1, v2], axis=1))
    pieces = np.stack([first, np.stack([i01, v2, i20], axis=1)], axis=1)  # (c, 2, 3)
    keep = np.stack([np.ones(len(tris), dtype=bool), count == 2], axis=1)
    return NearClip(np.concatenate([pts, new], axis=0),
                    np.ascontiguousarray(np.concatenate([kept, pieces[keep]], axis=0),
                                         dtype=np.int32),
                    edge_from, edge_to, t)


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
            p, _ = _cross_plane(a, b, near)
        start_out = ~inside[crossing, 0]
        a[start_out], b[~start_out] = p[start_out], p[~start_out]
        edges[crossing, 0], edges[crossing, 1] = a, b
    return edges
