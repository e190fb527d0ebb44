"""The BVH's nearest hit equals a brute-force loop over every triangle (``naive_nearest``),
ray by ray and for packets of rays along one direction (how the tracer casts an orthographic
pixel's samples)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from moviola.raytrace._kernels.bvh import build_bvh
from moviola.raytrace._kernels.trace import nearest_kernel
from naive import naive_nearest, naive_nearest_hit, naive_ray_triangle


def _nearest(tris: np.ndarray, origins: np.ndarray, dirs: np.ndarray, tmin: float = 0.0,
             packet: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t, tri, order = _nearest_ordered(tris, origins, dirs, tmin, packet)
    found = np.full(len(origins), -1)
    found[tri >= 0] = order[tri[tri >= 0]]
    return t, found, order


def _nearest_ordered(tris: np.ndarray, origins: np.ndarray, dirs: np.ndarray,
                     tmin: float = 0.0, packet: int = 1
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """t and triangle (in the BVH's order) of each ray's nearest hit, and that order."""
    bounds, links, order = build_bvh(tris)
    ordered = np.ascontiguousarray(tris[order].reshape(-1, 9))
    t = np.empty(len(origins))
    tri = np.empty(len(origins), dtype=np.int32)
    nearest_kernel(ordered, bounds, links, np.ascontiguousarray(origins),
                   np.ascontiguousarray(dirs), tmin, t, tri, packet)
    return t, tri, order


coords = st.floats(-50, 50, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 300))
def test_the_nearest_hit_is_the_brute_force_one(seed: int, count: int) -> None:
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-40, 40, (count, 1, 3))
    tris = centres + rng.normal(0, rng.uniform(0.5, 15), (count, 3, 3))
    origins = rng.uniform(-60, 60, (40, 3))
    dirs = rng.normal(0, 1, (40, 3))
    dirs[:5] = (0.0, 0.0, -1.0)  # the primary rays' direction, with zero components
    t, tri, _ = _nearest(tris, origins, dirs)
    for i in range(len(origins)):
        expected = naive_nearest(tris.tolist(), origins[i], dirs[i], 0.0)
        assert t[i] == expected
        if math.isfinite(expected):
            assert naive_ray_triangle(tris[tri[i]].tolist(), origins[i], dirs[i], 0.0) == t[i]
        else:
            assert tri[i] == -1


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(coords, coords, coords), min_size=9, max_size=9))
def test_degenerate_and_coincident_triangles(points: list[tuple[float, float, float]]) -> None:
    tris = np.array(points, dtype=np.float64).reshape(3, 3, 3)
    tris = np.concatenate([tris, tris, tris[:, [0, 0, 1]]])  # copies and slivers
    origins = np.array([[0.0, 0.0, 100.0], [10.0, -5.0, 80.0]])
    dirs = np.array([[0.0, 0.0, -1.0], [-0.1, 0.05, -1.0]])
    t, _, order = _nearest(tris, origins, dirs)
    assert sorted(order.tolist()) == list(range(len(tris)))
    for i in range(2):
        assert t[i] == naive_nearest(tris.tolist(), origins[i], dirs[i], 0.0)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(coords, coords, coords), min_size=9, max_size=9))
def test_of_hits_at_one_t_the_lowest_triangle_is_the_nearest(
        points: list[tuple[float, float, float]]) -> None:
    tris = np.array(points, dtype=np.float64).reshape(3, 3, 3)
    tris = np.concatenate([tris, tris[::-1], tris])  # each triangle three times
    origins = np.array([[0.0, 0.0, 100.0], [10.0, -5.0, 80.0]])
    dirs = np.array([[0.0, 0.0, -1.0], [-0.1, 0.05, -1.0]])
    t, tri, order = _nearest_ordered(tris, origins, dirs)
    ordered = tris[order].tolist()
    for i in range(2):
        assert (t[i], tri[i]) == naive_nearest_hit(ordered, origins[i], dirs[i], 0.0)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 300), st.sampled_from([2, 9, 16]),
       st.sampled_from([1e-3, 0.5, 30.0]))
def test_a_packet_finds_each_of_its_rays_nearest_hit(seed: int, count: int, packet: int,
                                                     spread: float) -> None:
    """Runs of parallel rays from origins ``spread`` apart (a pixel's samples, or farther),
    along -z as the tracer casts them or along one random direction: each ray's hit is the
    one it finds alone, and the brute-force loop's."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-40, 40, (count, 1, 3))
    tris = centres + rng.normal(0, rng.uniform(0.5, 15), (count, 3, 3))
    tris[: count // 4] = np.round(tris[: count // 4])  # shared planes and edges: ties
    runs = 6
    starts = np.repeat(rng.uniform(-45, 45, (runs, 3)), packet, axis=0)
    origins = starts + rng.uniform(0, spread, (runs * packet, 3))
    origins[: 3 * packet, 2] = 60.0  # the tracer's: one z above the scene
    dirs = np.repeat(rng.normal(0, 1, (runs, 3)), packet, axis=0)
    dirs[: 3 * packet] = (0.0, 0.0, -1.0)
    t, tri, order = _nearest_ordered(tris, origins, dirs, packet=packet)
    alone_t, alone_tri, _ = _nearest_ordered(tris, origins, dirs)
    assert np.array_equal(t, alone_t) and np.array_equal(tri, alone_tri)
    ordered = tris[order].tolist()
    for i in range(len(origins)):
        assert (t[i], tri[i]) == naive_nearest_hit(ordered, origins[i], dirs[i], 0.0)


def test_a_packet_is_along_one_direction() -> None:
    tris = np.array([[[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]])
    with pytest.raises(ValueError, match="different ways"):
        _nearest(tris, np.zeros((2, 3)), np.array([[0.0, 0, -1], [0, 0, 1]]), packet=2)
    with pytest.raises(ValueError, match="packet must be"):
        _nearest(tris, np.zeros((2, 3)), np.array([[0.0, 0, -1], [0, 0, -1]]), packet=17)


def test_an_empty_scene_is_missed() -> None:
    t, tri, _ = _nearest(np.zeros((0, 3, 3)), np.zeros((2, 3)), np.ones((2, 3)))
    assert np.all(np.isinf(t)) and np.all(tri == -1)
