"""A shadow ray's answer, whether anything lies towards the light, equals a loop over every
triangle (``naive_blocked``): searched from the triangle it leaves up the BVH, and for
packets of rays along one direction (an orthographic pixel's shadow rays)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from moviola.raytrace._kernels.bvh import build_bvh
from moviola.raytrace._kernels.trace import blocked_kernel
from naive import naive_blocked


def _blocked(tris: np.ndarray, origins: np.ndarray, dirs: np.ndarray, starts: np.ndarray,
             packet: int = 1) -> np.ndarray:
    """Each ray's answer; ``starts`` index ``tris`` (put in the BVH's order here)."""
    bounds, links, order = build_bvh(tris)
    ordered = np.ascontiguousarray(tris[order].reshape(-1, 9))
    where = np.argsort(order).astype(np.int32)  # a triangle's place in the BVH's order
    out = np.empty(len(origins), dtype=np.uint8)
    blocked_kernel(ordered, bounds, links, np.ascontiguousarray(origins),
                   np.ascontiguousarray(dirs), np.ascontiguousarray(where[starts]), out,
                   packet)
    return out.astype(bool)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 300), st.sampled_from([1, 2, 9, 16]))
def test_a_shadow_ray_is_blocked_when_a_triangle_lies_ahead(seed: int, count: int,
                                                            packet: int) -> None:
    """Rays from points just off their start triangles (as shadow rays leave a hit) or from
    anywhere, in runs of ``packet`` along one direction (-z, an axis, or any)."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-40, 40, (count, 1, 3))
    tris = centres + rng.normal(0, rng.uniform(0.5, 15), (count, 3, 3))
    tris[: count // 4] = np.round(tris[: count // 4])
    runs = 5
    rays = runs * packet
    starts = rng.integers(0, count, rays)
    w = rng.dirichlet((1.0, 1.0, 1.0), rays)
    on = np.einsum("rk,rkc->rc", w, tris[starts])
    normal = np.cross(tris[starts, 1] - tris[starts, 0], tris[starts, 2] - tris[starts, 0])
    origins = on + 1e-7 * normal
    origins[rays // 2:] = rng.uniform(-50, 50, (rays - rays // 2, 3))
    dirs = np.repeat(rng.normal(0, 1, (runs, 3)), packet, axis=0)
    dirs[:packet] = (0.0, 0.0, -1.0)
    dirs[packet:2 * packet] = (1.0, 0.0, 0.0)
    got = _blocked(tris, origins, dirs, starts, packet)
    listed = tris.tolist()
    for i in range(rays):
        assert got[i] == naive_blocked(listed, origins[i], dirs[i]), i


def test_a_shadow_ray_starts_on_a_triangle_of_the_scene() -> None:
    tris = np.array([[[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]])
    bounds, links, _ = build_bvh(tris)
    with pytest.raises(ValueError, match="starts on no triangle"):
        blocked_kernel(tris.reshape(-1, 9), bounds, links, np.zeros((1, 3)),
                       np.array([[0.0, 0, 1]]), np.array([1], dtype=np.int32),
                       np.empty(1, dtype=np.uint8))
