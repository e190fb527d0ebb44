"""Transforms: literal matrices from the notes, composition order, and properties."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from moviola.geometry.transforms import (
    CoordinateStack,
    StackError,
    apply,
    identity,
    rotate,
    scale,
    translate,
)
from naive import naive_rotate

coord = st.floats(-1e3, 1e3, allow_nan=False)
angle = st.floats(-720, 720, allow_nan=False)
axes = st.sampled_from(["x", "y", "z"])
points = arrays(np.float64, st.tuples(st.integers(1, 6), st.just(3)), elements=coord)


def per_point(m: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Slow reference: M @ [x, y, z, 1] for each point, one at a time."""
    flat = pts.reshape(-1, 3)
    out = np.array([(m @ np.append(p, 1.0))[:3] for p in flat])
    return out.reshape(pts.shape)


def test_rotate_z_90_maps_x_to_y() -> None:
    assert apply(rotate("z", 90), np.array([1.0, 0.0, 0.0])).tolist() == [0.0, 1.0, 0.0]


def test_rotate_x_90_maps_y_to_z() -> None:
    assert apply(rotate("x", 90), np.array([0.0, 1.0, 0.0])).tolist() == [0.0, 0.0, 1.0]


def test_rotate_y_90_turns_z_towards_x() -> None:
    # MDL.md: positive rotate y turns +z towards +x (the course engines' y, not the notes' print).
    m = rotate("y", 90)
    assert apply(m, np.array([0.0, 0.0, 1.0])).tolist() == [1.0, 0.0, 0.0]
    assert apply(m, np.array([1.0, 0.0, 0.0])).tolist() == [0.0, 0.0, -1.0]
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    expected = np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]])
    np.testing.assert_allclose(rotate("Y", 30), expected, rtol=0, atol=1e-15)


def test_rotations_are_right_handed_cyclically() -> None:
    # x turns y to z, y turns z to x, z turns x to y: the same rule for every axis.
    unit = {"x": [1.0, 0.0, 0.0], "y": [0.0, 1.0, 0.0], "z": [0.0, 0.0, 1.0]}
    for axis, a, b in [("x", "y", "z"), ("y", "z", "x"), ("z", "x", "y")]:
        turned = apply(rotate(axis, 90), np.array(unit[a]))  # type: ignore[arg-type]
        assert turned.tolist() == unit[b]


@given(points, axes, angle)
def test_rotate_matches_the_mdl_formulas(pts: np.ndarray, axis: str, deg: float) -> None:
    expected = np.array([naive_rotate(axis, deg, p) for p in pts])
    turned = apply(rotate(axis, deg), pts)  # type: ignore[arg-type]
    np.testing.assert_allclose(turned, expected, rtol=1e-12, atol=1e-9)


def test_rotate_rejects_unknown_axis() -> None:
    with pytest.raises(ValueError):
        rotate("w", 10)  # type: ignore[arg-type]


def test_translate_and_scale_literals() -> None:
    p = np.array([[1.0, 2.0, 3.0]])
    assert apply(translate(10, 20, 30), p).tolist() == [[11.0, 22.0, 33.0]]
    assert apply(scale(2, 3, -1), p).tolist() == [[2.0, 6.0, -3.0]]
    assert translate(1, 2, 3).dtype == np.float64
    assert translate(1, 2, 3).shape == (4, 4)


def test_stack_push_copies_and_pop_restores() -> None:
    stack = CoordinateStack()
    assert stack.depth == 1
    np.testing.assert_array_equal(stack.top, identity())
    stack.push()
    stack.apply(translate(5, 0, 0))
    assert stack.depth == 2
    assert stack.top[0, 3] == 5.0
    stack.pop()
    np.testing.assert_array_equal(stack.top, identity())


def test_stack_pop_last_raises() -> None:
    stack = CoordinateStack()
    with pytest.raises(StackError):
        stack.pop()
    stack.push()
    stack.pop()
    with pytest.raises(StackError):
        stack.pop()


def test_stack_top_cannot_be_mutated_from_outside() -> None:
    stack = CoordinateStack()
    with pytest.raises(ValueError):
        stack.top[0, 0] = 7.0


def test_stack_later_transform_acts_first_literal() -> None:
    # move then scale in the script: the point is scaled first, then moved.
    stack = CoordinateStack()
    stack.apply(translate(10, 0, 0))
    stack.apply(scale(2, 2, 2))
    assert apply(stack.top, np.array([1.0, 1.0, 1.0])).tolist() == [12.0, 2.0, 2.0]


@given(points, coord, coord, coord, axes, angle)
def test_stack_composition_order(
    pts: np.ndarray, tx: float, ty: float, tz: float, axis: str, deg: float
) -> None:
    stack = CoordinateStack()
    t, r = translate(tx, ty, tz), rotate(axis, deg)  # type: ignore[arg-type]
    stack.apply(t)
    stack.apply(r)
    np.testing.assert_allclose(apply(stack.top, pts), apply(t, apply(r, pts)), atol=1e-9)


@given(points, axes, angle)
def test_rotation_preserves_lengths(pts: np.ndarray, axis: str, deg: float) -> None:
    rotated = apply(rotate(axis, deg), pts)  # type: ignore[arg-type]
    np.testing.assert_allclose(
        np.linalg.norm(rotated, axis=-1), np.linalg.norm(pts, axis=-1), rtol=1e-12, atol=1e-9
    )


@given(points, axes, angle)
def test_inverse_rotations_cancel(pts: np.ndarray, axis: str, deg: float) -> None:
    m = rotate(axis, deg) @ rotate(axis, -deg)  # type: ignore[arg-type]
    np.testing.assert_allclose(m, identity(), atol=1e-12)
    np.testing.assert_allclose(apply(m, pts), pts, atol=1e-9)


@given(
    arrays(np.float64, st.tuples(st.integers(1, 4), st.sampled_from([2, 3]), st.just(3)),
           elements=coord),
    coord, coord, axes, angle,
)
def test_apply_on_nested_arrays_matches_per_point(
    tris: np.ndarray, tx: float, sx: float, axis: str, deg: float
) -> None:
    m = translate(tx, -tx, 2 * tx) @ rotate(axis, deg) @ scale(sx, 1.5, -2)  # type: ignore[arg-type]
    out = apply(m, tris)
    assert out.shape == tris.shape
    np.testing.assert_allclose(out, per_point(m, tris), rtol=1e-12, atol=1e-6)


@given(angle, angle)
def test_rotations_about_one_axis_add(a: float, b: float) -> None:
    np.testing.assert_allclose(rotate("z", a) @ rotate("z", b), rotate("z", a + b), atol=1e-9)


def test_a_saved_top_is_a_snapshot() -> None:
    # save_coord_system may keep stack.top; later transforms must not change what it saved.
    stack = CoordinateStack()
    stack.apply(translate(1, 2, 3))
    saved = stack.top
    stack.apply(rotate("x", 45))
    stack.push()
    stack.apply(scale(2, 2, 2))
    np.testing.assert_array_equal(saved, translate(1, 2, 3))
