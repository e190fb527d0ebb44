"""The ray tracer against analytic truth: a sphere's shadow, the law of reflection, Snell's
offset through a slab, total internal reflection past the critical angle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from moviola.geometry import solids
from moviola.program import ops
from raytrace.tracing import glow, near, outline, quad, render

FLOOR = ops.Material("floor", (0.0, 0.0, 0.2), (0.0, 1.0, 0.0), (0.0, 0.0, 0.0))
RED = glow("red", (1.0, 0.0, 0.0))
GREEN = glow("green", (0.0, 1.0, 0.0))
BLUE = glow("blue", (0.0, 0.0, 1.0))


def _pixel_centres(size: int) -> tuple[np.ndarray, np.ndarray]:
    """World x and y of every pixel centre, as (H, W) arrays (row 0 the top row)."""
    cols, rows = np.meshgrid(np.arange(size, dtype=np.float64), np.arange(size))
    return cols, size - 1 - rows


def _within_one_pixel(seen: np.ndarray, predicted: np.ndarray) -> None:
    wrong = seen != predicted
    assert wrong.sum() < predicted.sum()  # the prediction is not vacuous
    assert not np.any(wrong & ~near(outline(predicted) | outline(~predicted))), wrong.sum()


@pytest.mark.parametrize("light", [(0.4, -0.3, 0.866), (-0.6, 0.2, 0.5), (0.0, 0.0, 1.0)])
def test_a_spheres_shadow_on_a_plane_is_the_ellipse_of_its_light(light: tuple) -> None:
    size, centre, radius = 100, np.array([45.0, 55.0, 30.0]), 15.0
    sphere = solids.SOLIDS["sphere"].mesh((*centre, radius), 120)
    floor = quad((-50, -50, 0), (200, 0, 0), (0, 200, 0))
    color, _ = render([(*floor, FLOOR), (sphere.vertices, sphere.faces, RED)], size,
                      lights=[(light, 255.0)])
    x, y = _pixel_centres(size)
    to_centre = centre - np.stack([x, y, np.zeros_like(x)], axis=-1)
    unit = np.asarray(light) / np.linalg.norm(light)
    along = to_centre @ unit
    shadow = (along > 0) & ((to_centre * to_centre).sum(axis=-1) - along ** 2 < radius ** 2)
    floor_seen = color[..., 0] == 0  # the sphere glows red; the floor has no red
    seen = floor_seen & (color[..., 1] == 0)  # no diffuse light reached it
    keep = near(~floor_seen, 1)  # pixels next to the sphere's silhouette are not judged
    _within_one_pixel(np.where(keep, shadow, seen), shadow)


def test_a_mirror_shows_an_object_where_the_law_of_reflection_puts_it() -> None:
    # A mirror at 45 degrees (normal (0, 1, 1) / sqrt 2) turns rays going -z into rays going
    # +y; a red square facing -y above it (edge-on to the viewer) is seen at the pixels whose
    # mirror point m = (x, y, 30 - y) has x in [20.3, 50.3] and m.z in [-20.3, 10.3].
    mirror = quad((0, 0, 30), (100, 0, 0), (0, 60, -60))
    target = quad((20.3, 80, -20.3), (30, 0, 0), (0, 0, 30.6))
    silver = glow("silver", (0.0, 0.0, 0.0), reflect=1.0)
    color, _ = render([(*mirror, silver), (*target, RED)], 100)
    x, y = _pixel_centres(100)
    predicted = (x >= 20.3) & (x <= 50.3) & (30 - y >= -20.3) & (30 - y <= 10.3) & (y <= 60)
    _within_one_pixel(color[..., 0] > 0, predicted)
    assert np.all(color[predicted] == (255, 0, 0))  # a perfect mirror, ambient-lit target


def _slab(theta: float, thickness: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """Two large faces of a slab whose front normal is (sin t, 0, cos t), outward normals."""
    n = np.array([math.sin(theta), 0.0, math.cos(theta)])
    t = np.array([math.cos(theta), 0.0, -math.sin(theta)])
    up = np.array([0.0, 1.0, 0.0])
    front_corner = np.array([50.0, 50.0, 0.0]) - 500 * t - 500 * up
    back_corner = front_corner - thickness * n
    return [quad(front_corner, 1000 * t, 1000 * up), quad(back_corner, 1000 * up, 1000 * t)]


@pytest.mark.parametrize(("theta", "ior"), [(40.0, 1.5), (25.0, 1.33), (55.0, 1.9)])
def test_a_glass_slab_shifts_an_edge_by_snells_offset(theta: float, ior: float) -> None:
    thickness, edge = 20.0, 40.3
    backdrop_left = quad((-100, -100, -200), (100 + edge, 0, 0), (0, 300, 0))
    backdrop_right = quad((edge, -100, -200), (300, 0, 0), (0, 300, 0))
    glass = glow("glass", (0.0, 0.0, 0.0), transmit=1.0, ior=ior)
    t = math.radians(theta)
    refracted = math.asin(math.sin(t) / ior)
    offset = thickness * math.sin(t - refracted) / math.cos(refracted)
    for material, shift in ((glass, offset), (glow("air", (0, 0, 0), transmit=1.0, ior=1.0), 0)):
        scene = [(*f, material) for f in _slab(t, thickness)]
        color, _ = render([*scene, (*backdrop_left, RED), (*backdrop_right, BLUE)], 100)
        first_blue = np.argmax(color[:, :, 2] > 0, axis=1)
        assert np.all(first_blue == math.ceil(edge + shift)), (theta, ior, shift)


def _prism() -> list[tuple[np.ndarray, np.ndarray]]:
    """A right-angled glass prism along x: the top face z = 0 (y 0..100), the face y = 0
    (z -100..0) and the hypotenuse between them, normal (0, 1, -1) / sqrt 2."""
    return [quad((-1000, 0, 0), (2000, 0, 0), (0, 100, 0)),
            quad((-1000, 0, 0), (0, 0, -100), (2000, 0, 0)),
            quad((-1000, 100, 0), (2000, 0, 0), (0, -100, -100))]


@pytest.mark.parametrize(("ior", "reflected"), [(1.5, True), (1.42, True), (1.40, False),
                                                (1.3, False)])
def test_total_internal_reflection_past_the_critical_angle(ior: float, reflected: bool) -> None:
    # A ray down -z meets the hypotenuse at 45 degrees from inside: reflected whole when
    # ior > sqrt 2 (critical angle below 45 degrees) towards a green wall at y = -50, which
    # faces the prism edge-on to the viewer; otherwise refracted down to a blue floor.
    glass = glow("glass", (0.0, 0.0, 0.0), transmit=1.0, ior=ior)
    wall = quad((-1000, -50, -100), (2000, 0, 0), (0, 0, 100))
    floor = quad((-1000, -1000, -300), (2000, 0, 0), (0, 2000, 0))
    color, _ = render([*((*f, glass) for f in _prism()), (*wall, GREEN), (*floor, BLUE)], 100)
    x, y = _pixel_centres(100)
    inside = (y > 2) & (y < 98) & (x > 2) & (x < 98)
    green, blue = color[..., 1] > 0, color[..., 2] > 0
    if reflected:
        assert np.all(green[inside] & ~blue[inside])
    else:
        assert np.all(blue[inside] & ~green[inside])


def test_max_depth_bounds_the_bounces() -> None:
    # Two mirrors at 45 degrees send a ray down -z, then +y, then +z... Depth 0: no mirror
    # ray at all (a pure mirror is black); depth 1: the first reflection shows the target.
    mirror = quad((0, 0, 30), (100, 0, 0), (0, 60, -60))
    target = quad((20.3, 80, -20.3), (30, 0, 0), (0, 0, 30.6))
    silver = glow("silver", (0.0, 0.0, 0.0), reflect=1.0)
    for depth, seen in ((0, False), (1, True), (5, True)):
        color, _ = render([(*mirror, silver), (*target, RED)], 100, max_depth=depth)
        assert bool((color[..., 0] > 0).any()) == seen, depth


SKY = (40, 80, 160)


@pytest.mark.parametrize("reflect", [1.0, 0.5])
def test_a_mirror_ball_reflects_the_background_its_rays_go_off_to(reflect: float) -> None:
    """Orthographic rays down -z reflect off a lone (convex) ball away from it: each of its
    pixels, up to those of its rim, is its local shading (ambient only: A * ka) times
    1 - reflect plus the background times reflect, exactly (on the silhouette a ray grazing a
    facet's edge may meet the next facet); the rays that miss it see the background."""
    size, ambient, ka = 60, 200.0, 0.2
    ball = solids.SOLIDS["sphere"].mesh((30.0, 30.0, 0.0, 20.0), 80)
    mirror = glow("mirror", (ka, ka, ka), reflect=reflect)
    color, zbuf = render([(ball.vertices, ball.faces, mirror)], size, ambient=ambient,
                         background=SKY)
    hit = np.isfinite(zbuf)
    inside = hit & ~outline(hit)
    assert inside.sum() > 1000 and (~hit).sum() > 1000
    want = np.floor([(1.0 - reflect) * (ambient * ka) + reflect * c for c in SKY])
    assert np.array_equal(np.unique(color[inside], axis=0), [want]), np.unique(
        color[inside], axis=0)
    assert np.all(color[~hit] == SKY)


def test_a_glass_pane_and_an_empty_scene_show_the_background_through_and_around() -> None:
    pane = quad((10, 10, 0), (40, 0, 0), (0, 40, 0))
    glass = glow("glass", (0.0, 0.0, 0.0), transmit=1.0, ior=1.5)
    color, zbuf = render([(*pane, glass)], 60, background=SKY)
    assert np.isfinite(zbuf).sum() > 1500  # the pane: 41 x 41 pixel centres
    assert np.all(color == SKY)
    empty, depth = render([], 20, background=SKY)
    assert np.all(empty == SKY) and np.all(np.isneginf(depth))
