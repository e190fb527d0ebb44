"""Hostile geometry through the real API: no crash, no write outside the canvas, nothing drawn
from what cannot be drawn.

Input: scripts whose transforms send points to ±1e300, inf or NaN, collapse them (zero scale),
make degenerate or sliver triangles, put shapes off the canvas or across its edges, or put the
camera inside a shape. Rendered with ``moviola.render_source`` at a small size, steps 8.
In a build with ``MOVIOLA_BOUNDSCHECK=1`` (CI's checked step) any out-of-bounds index in a
kernel raises ``IndexError`` before it writes (reported as unraisable, which fails the test),
so a passing run is also the proof that no write left the canvas.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import moviola
from moviola import CompileError
from reliability.subprocesses import run_cli

SMALL = (32, 24)
MODES = ("wireframe", "flat", "gouraud", "phong")
# A small lit scene that the hostile parts must leave exactly as it is.
REFERENCE = ("constants c 0.2 0.6 0.4 0.2 0.5 0.4 0.3 0.7 0.5 light key 0.5 0.75 1 255 200 150 "
             "shading phong sphere c 16 12 -5 7 shading flat box c 2 22 0 6 6 6 "
             "line 0 0 0 31 23 0 circle 16 12 0 10")
SHAPES = ("sphere 10 10 0 5 torus 8 8 0 2 5 box 0 10 0 5 5 5 cylinder 5 5 0 3 6 "
          "cone 5 5 0 3 6 pyramid 5 5 0 4 4 line 0 0 0 10 10 10 circle 5 5 0 3 "
          "hermite 0 0 10 10 5 0 0 5 bezier 0 0 2 8 8 2 10 10 qbezier 0 0 5 9 10 0")


def image(script: str, size: tuple[int, int] = SMALL) -> np.ndarray:
    """``script`` on a small canvas of its own (``screen``: 1 world unit = 1 pixel)."""
    result = moviola.render_source(f"screen {size[0]} {size[1]}\n{script}", steps=8)
    img = result.image
    assert img.shape == (size[1], size[0], 3) and img.dtype == np.uint8
    return img


def every_mode(shapes: str) -> str:
    return " ".join(f"shading {mode} {shapes}" for mode in MODES)


NOT_DRAWABLE = {
    "scale 1e300 twice (inf, and 0 * inf = NaN)": "scale 1e300 1e300 1e300 scale 1e300 1e300 1e300",
    "scale 1e308 then 10 (inf)": "scale 1e308 1e308 1e308 scale 10 10 10",
    "move to inf": "move 1e308 1e308 0 move 1e308 1e308 0",
    "rotate after inf (inf - inf = NaN)": "scale 1e308 1e308 1e308 scale 4 4 4 rotate z 30",
    "entirely off the canvas": "move -10000 -10000 0",
    "off the canvas, far": "move 1e200 1e200 0",
}


@pytest.mark.parametrize("transform", NOT_DRAWABLE.values(), ids=list(NOT_DRAWABLE))
def test_undrawable_geometry_leaves_the_picture_alone(transform: str) -> None:
    hostile = f"push {transform} {every_mode(SHAPES)} pop"
    want = image(REFERENCE)
    assert want.any()
    assert np.array_equal(image(hostile + " " + REFERENCE), want)
    assert np.array_equal(image(REFERENCE + " " + hostile), want)


DEGENERATE_TRIANGLES = {
    "zero scale": "scale 0 0 0",
    "flattened to a line": "scale 1 0 1",
    "flat, then seen edge-on": "rotate x 90 scale 1 1 0",
    "sliver": "scale 1 1e-300 1",
}


@pytest.mark.parametrize("transform", DEGENERATE_TRIANGLES.values(),
                         ids=list(DEGENERATE_TRIANGLES))
def test_degenerate_triangles_draw_nothing(transform: str) -> None:
    solids = "sphere 16 12 0 8 box 4 20 0 10 10 10 torus 16 12 0 2 6 cone 16 4 0 6 10"
    for mode in ("flat", "gouraud", "phong"):
        assert not image(f"{transform} shading {mode} {solids}").any(), mode


def test_huge_but_finite_geometry_renders_something_sane() -> None:
    # One factor of 1e300 keeps every coordinate finite: huge triangles cover the canvas.
    for mode in MODES:
        img = image(f"scale 1e300 1e300 1e300 shading {mode} {SHAPES}")
        assert img.shape == (24, 32, 3)
    lit = image("shading flat sphere 16 12 0 1e300 box -1e300 1e300 0 2e300 2e300 1")
    assert lit.all(axis=2).any()  # the box faces the viewer and covers every pixel


def test_a_sliver_covering_no_pixel_centre_draws_nothing() -> None:
    thin = image("shading flat box 10.25 20 0 1e-9 16 4 box 20 20 0 2 16 4")
    assert not thin[:, :20].any()  # covers no pixel centre: nothing
    assert thin[4:20, 20:22].all(axis=2).all()


@settings(max_examples=25, deadline=None)
@given(x=st.floats(-40, 80), y=st.floats(-40, 60), r=st.floats(1, 60),
       mode=st.sampled_from(MODES), corner=st.booleans())
def test_shapes_across_the_edge_match_the_same_pixels_of_a_bigger_canvas(
        x: float, y: float, r: float, mode: str, corner: bool) -> None:
    """Clipping is exact: the small canvas is the bottom-left corner of a bigger one."""
    if corner:  # straddle the top-right corner of the small canvas instead
        x, y = x % 10 + 27, y % 10 + 19
    script = (f"shading {mode} sphere {x} {y} 0 {r} box {x - r} {y} {r} {r} {r / 2} 3 "
              f"line {x - r} {y - r} 0 {x + r} {y + r} 0 circle {x} {y} 0 {r / 2}")
    small, big = image(script, SMALL), image(script, (96, 72))
    assert np.array_equal(small, big[72 - 24:, :32])


def test_camera_inside_geometry_sees_only_what_is_in_front() -> None:
    ahead = "shading phong sphere 0 0 -60 20"
    camera = "camera 0 0 0 0 0 -10 "
    want = image(camera + ahead)
    assert want.any()
    # A closed box and a sphere around the eye face away from it: culled, clipped, never drawn.
    around = "box -30 30 30 60 60 60 sphere 0 0 0 40 cylinder 0 -20 0 45 40"
    for mode in ("flat", "gouraud", "phong"):
        assert np.array_equal(image(f"{camera}shading {mode} {around} {ahead}"), want)
    # Lines through the eye are clipped at the near plane; wireframe edges too.
    image(camera + "line 0 0 10 0 0 -10 line -5 -5 5 5 5 -500 shading wireframe " + around)


@pytest.mark.parametrize("view", [
    "camera 0 0 1e-300 0 0 0",  # eye a denormal away from the aim
    "camera 1e300 0 0 -1e300 0 0",  # 2e300 apart
    "camera 0 0 100 0 0 0 focal 1e300",
    "camera 0 0 100 0 0 0 focal 1e-300",
    "camera 0 100 0 0 0 0",  # straight down
    "camera 0 -100 0 0 0 0",  # straight up
])
def test_extreme_cameras(view: str) -> None:
    for mode in MODES:
        image(f"{view} shading {mode} {SHAPES} scale 1e300 1e300 1e300 {SHAPES}")


def test_camera_direction_survives_underflow() -> None:
    """An eye 1e-300 in front of the aim looks the same way as one 100 units in front."""
    near = image("camera 0 0 1e-300 0 0 0 focal 100 sphere 0 0 -100 30")
    far = image("camera 0 0 100 0 0 0 focal 100 sphere 0 0 -100 30", )
    assert near.any() and far.any()
    assert np.array_equal(near.any(axis=2), near.any(axis=2)[:, ::-1])  # centred, not skewed


def test_camera_too_far_apart_is_a_diagnostic() -> None:
    with pytest.raises(CompileError, match=r"<string>:1:1: error: camera eye and aim"):
        moviola.render_source("camera 1e308 0 0 -1e308 0 0 sphere 0 0 0 1")


def test_light_direction_with_huge_or_tiny_numbers_is_still_a_direction() -> None:
    scene = "shading phong sphere 16 12 0 10"
    want = image("light l 1 1 1 255 255 255 " + scene)
    for scale in (1e300, 1e-300, 1e-320):
        v = f"{scale!r} " * 3
        assert np.array_equal(image(f"light l {v}255 255 255 " + scene), want), scale
    assert math.isfinite(1e-320)  # a denormal literal, still a number the lexer accepts


def test_the_cli_says_how_much_geometry_it_dropped(tmp_path: Path) -> None:
    """Non-finite primitives are counted and reported once, with no NumPy warning noise."""
    script = tmp_path / "inf.mdl"
    script.write_text("screen 32 24 " + REFERENCE + " scale 1e300 1e300 1e300 "
                      "scale 1e300 1e300 1e300 sphere 10 10 0 5 line 0 0 0 9 9 9 save out.png")
    out = run_cli("render", script, "-o", tmp_path, "--steps", "8")
    assert out.returncode == 0, out.stderr
    assert "were not drawn" in out.stderr and "Warning" not in out.stderr, out.stderr
    fine = tmp_path / "fine.mdl"
    fine.write_text("screen 32 24 " + REFERENCE + " save fine.png")
    out = run_cli("render", fine, "-o", tmp_path, "--steps", "8")
    assert "were not drawn" not in out.stderr
    assert (tmp_path / "out.png").read_bytes() == (tmp_path / "fine.png").read_bytes()


finite = st.floats(allow_nan=False, allow_infinity=False)
transform = st.one_of(
    st.tuples(st.sampled_from(["move", "scale"]), finite, finite, finite).map(
        lambda t: f"{t[0]} {t[1]!r} {t[2]!r} {t[3]!r}"),
    st.tuples(st.sampled_from("xyz"), finite).map(lambda t: f"rotate {t[0]} {t[1]!r}"),
    st.sampled_from(["push", "pop", "push scale 1e300 1e300 1e300", "scale 0 0 0"]),
)


@settings(max_examples=60, deadline=None)
@given(transforms=st.lists(transform, max_size=6), mode=st.sampled_from(MODES),
       view=st.sampled_from(["", "camera 16 12 60 16 12 0 "]))
def test_any_finite_transforms_render_without_error(transforms: list[str], mode: str,
                                                    view: str) -> None:
    """Whatever the numbers, a script compiles (or is diagnosed) and renders on the canvas."""
    script = f"{view}shading {mode} " + " ".join(transforms) + " " + SHAPES
    try:
        image(script)
    except CompileError as err:  # e.g. pop on the last matrix
        assert all(d.span is not None for d in err.diagnostics if d.is_error)
